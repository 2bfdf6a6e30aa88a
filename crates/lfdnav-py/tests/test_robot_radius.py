"""A robot with a size on a real map_server map, from Python: MapSet.load(robot_radius=, unknown=)."""
import pathlib
import shutil

import numpy as np
import pytest

import lfdnav

DEPOT = pathlib.Path(__file__).resolve().parents[3] / "crates" / "lfdnav-core" / "tests" / "data" / "ros" / "depot"


@pytest.fixture()
def depot(tmp_path):
    for f in ("depot.yaml", "depot.pgm"):
        shutil.copy(DEPOT / f, tmp_path / f)
    (tmp_path / "routes.csv").write_text("map,sx_m,sy_m,gx_m,gy_m\ndepot.yaml,2,2,27,12\ndepot.yaml,3,13,25,3\n")
    return tmp_path


def clearance(blocked, cells):
    """The smallest centre-to-centre distance from any of `cells` to a blocked cell (brute force)."""
    ys, xs = np.nonzero(blocked)
    return min(np.sqrt(((xs - x) ** 2 + (ys - y) ** 2).min()) for x, y in cells)


def test_the_expert_keeps_the_radius_and_the_point_robot_does_not(depot):
    fat = lfdnav.MapSet.load(depot, robot_radius="0.2m")  # 4 cells at 0.05 m
    thin = lfdnav.MapSet.load(depot)
    blocked = fat.map("depot.yaml").to_numpy()
    fat_runs = lfdnav.rollouts("expert", fat)
    thin_runs = lfdnav.rollouts("expert", thin)
    for f, t in zip(fat_runs, thin_runs):
        assert f["outcome"] == t["outcome"] == "success"
        assert clearance(blocked, f["poses"][:, :2]) > 4.0
        assert len(f["acts"]) >= len(t["acts"])
    assert min(clearance(blocked, t["poses"][:, :2]) for t in thin_runs) <= 4.0
    env = lfdnav.NavEnv(fat, detect_loops=True)
    ref = env.expert_episode(1)
    assert ref["outcome"] == "success" and clearance(blocked, [p[:2] for p in ref["trajectory"]]) > 4.0


def test_bad_radius_and_routes_are_clear_errors(depot):
    with pytest.raises(ValueError, match="robot_radius"):
        lfdnav.MapSet.load(depot, robot_radius="wide")
    with pytest.raises(TypeError, match="robot_radius"):
        lfdnav.MapSet.load(depot, robot_radius=[1])
    with pytest.raises(ValueError, match="unknown"):
        lfdnav.MapSet.load(depot, unknown="maybe")
    (depot / "routes.csv").write_text("map,sx_m,sy_m,gx_m,gy_m\ndepot.yaml,0.2,2,27,12\n")
    with pytest.raises(ValueError, match=r"routes.csv:2: .*within the robot radius"):
        lfdnav.MapSet.load(depot, robot_radius="0.2m")
    (depot / "routes.csv").write_text("map,sx_m,sy_m,gx_m,gy_m\ndepot.yaml,2,2,27,12\n")
    fat = lfdnav.MapSet.load(depot, robot_radius=4)
    with pytest.raises(ValueError, match="loaded for a robot with a radius"):
        lfdnav.NavEnv(fat, routes=[("depot.yaml", (40, 266), (540, 66))])


def test_dagger_trains_a_sized_robot_on_a_map_folder(depot, tmp_path):
    maps = tmp_path / "maps"
    for split in ("train", "validation"):
        (maps / split).mkdir(parents=True)
        for f in ("depot.yaml", "depot.pgm", "routes.csv"):
            shutil.copy(depot / f, maps / split / f)
    common = dict(maps=maps, iterations=0, fresh_maps=0, set=["rf.n_estimators=4"])
    sized = lfdnav.dagger(robot_radius="0.2m", **common)
    assert sized.report["robot_radius"] == 4.0
    same = lfdnav.dagger(robot_radius=4, **common).report["rounds"][0]
    assert (same["rows"], same["validation"]) == (sized.report["rounds"][0]["rows"], sized.report["rounds"][0]["validation"])
    point = lfdnav.dagger(**common)
    assert point.report["robot_radius"] == 0.0
    assert point.report["rounds"][0]["rows"] != sized.report["rounds"][0]["rows"]
    with pytest.raises(ValueError, match="set `fresh_maps` to 0"):
        lfdnav.dagger(maps=maps, robot_radius=4, iterations=1)
    with pytest.raises(ValueError, match="the shipped maps are the paper's"):
        lfdnav.reproduce(robot_radius=1, dagger_rounds=0)

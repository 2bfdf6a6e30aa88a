"""examples/ray_sweep.py on a local Ray (2 CPUs): the summary of 2 seeds as Ray tasks equals what
`lfdnav reproduce --seeds 2` writes, and a grid of settings writes one summary per setting."""
import json
import pathlib
import subprocess
import sys

import pytest

from conftest import MAPS, copy_subset, lfdnav_binary

pytest.importorskip("ray", reason="the ray extra: pip install 'lfdnav[ray]'")
BIN = lfdnav_binary()
SWEEP = pathlib.Path(__file__).resolve().parents[1] / "examples" / "ray_sweep.py"


def untimed(v):
    """`v` without its timings (wall times differ run to run)."""
    if isinstance(v, dict):
        return {k: untimed(x) for k, x in v.items() if k not in ("te_s", "total_s")}
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    root = tmp_path_factory.mktemp("maps")
    copy_subset(MAPS / "train", root / "train", [f"{c}_{i:03d}.png" for c in ("easy", "hard") for i in (1, 2)], 4)
    copy_subset(MAPS / "validation", root / "validation", ["easy_01.png", "hard_01.png"], 2)
    return root


def sweep(out, maps, *extra):
    args = [sys.executable, str(SWEEP), "--seeds", "2", "--dagger-rounds", "0", "--num-cpus", "2",
            "--option", f"maps={json.dumps(str(maps))}", "--option", "selection_maps=1", "--out", str(out), *extra]
    return subprocess.run(args, capture_output=True, text=True, timeout=600)


@pytest.mark.skipif(BIN is None, reason="no lfdnav binary (set LFDNAV_BIN or cargo build -p lfdnav-cli)")
def test_two_seeds_on_ray_equal_the_command(maps, tmp_path):
    r = sweep(tmp_path / "ray", maps, "--set", "n_estimators=3")
    assert r.returncode == 0, r.stderr[-3000:]
    assert "selected TR" in r.stdout
    cli = subprocess.run([str(BIN), "reproduce", "--seeds", "2", "--maps", str(maps), "--dagger-rounds", "0",
                          "--set", "n_estimators=3", "--selection-maps", "1", "--out", str(tmp_path / "cli"), "--quiet"],
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    ours = json.loads((tmp_path / "ray" / "summary.json").read_text())
    theirs = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert ours["seeds"] == [0, 1] and len(ours["models"]) == 26
    assert untimed(ours) == untimed(theirs)
    assert (tmp_path / "ray" / "summary.csv").read_text().splitlines()[0] == (tmp_path / "cli" / "summary.csv").read_text().splitlines()[0]


def test_a_grid_writes_one_summary_per_setting_and_bad_options_fail_before_ray(maps, tmp_path):
    r = sweep(tmp_path / "grid", maps, "--set", "n_estimators=2,3")
    assert r.returncode == 0, r.stderr[-3000:]
    for label in ("n_estimators-2", "n_estimators-3"):
        assert json.loads((tmp_path / "grid" / label / "summary.json").read_text())["seeds"] == [0, 1]
    r = sweep(tmp_path / "bad", maps, "--option", "trees=4")
    assert r.returncode != 0 and "trees" in r.stderr

"""lfdnav.reproduce / dagger / robustness / unseen: the command's protocols with its settings as
keyword arguments; the same records as its --json for the same seed."""
import inspect
import json
import shutil
import subprocess

import pytest

import lfdnav
from conftest import lfdnav_binary

BIN = lfdnav_binary()
needs_bin = pytest.mark.skipif(BIN is None, reason="no lfdnav binary (set LFDNAV_BIN or cargo build -p lfdnav-cli)")

# Small DAgger settings: few trees, one round.
SMALL = {"iterations": 1, "set": ["n_estimators=10"]}
SMALL_FLAGS = ["--iterations", "1", "--set", "n_estimators=10"]


def cli_json(*args):
    out = subprocess.run([str(BIN), *map(str, args), "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def small_dagger(small_maps):
    return lfdnav.dagger(maps=small_maps, **SMALL)


@pytest.fixture(scope="module")
def models_dir(small_dagger, tmp_path_factory):
    """A folder as `lfdnav dagger --out` writes it (bc.json, model.json), from Python."""
    d = tmp_path_factory.mktemp("models")
    small_dagger.bc.save(d / "bc.json")
    small_dagger.model.save(d / "model.json")
    return d


def untimed(v):
    """`v` without its timings (µs/step and wall times differ run to run)."""
    if isinstance(v, dict):
        return {k: untimed(x) for k, x in v.items() if not (k.endswith("us_per_step") or k.endswith("_s") or k == "te")}
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


def without_times(rounds):
    return [{k: v for k, v in r.items() if not k.endswith("_s") and k not in ("validation", "rollouts")}
            | {"validation": {k: v for k, v in r["validation"].items() if k != "te"}} for r in rounds]


def test_signatures_are_the_flags_with_their_defaults():
    p = inspect.signature(lfdnav.reproduce).parameters
    assert (p["seed"].default, p["dagger_rounds"].default, p["test_fraction"].default) == (0, 2, 0.05)
    assert p["maps"].default is None and p["class_weight"].default == "none"
    assert p["dagger_models"].default == ["xgb", "vote"]
    assert all(q.kind is inspect.Parameter.KEYWORD_ONLY for q in p.values())
    d = inspect.signature(lfdnav.dagger).parameters
    assert (d["model"].default, d["iterations"].default, d["beta_schedule"].default) == ("rf", 2, "constant:0.5")
    assert (d["fresh_maps"].default, d["fresh_routes"].default) == (20, 20)
    r = inspect.signature(lfdnav.robustness).parameters
    assert r["sigmas"].default == [0.0, 0.05, 0.1, 0.2] and r["iterations"].default == 2 and "train" not in r
    u = inspect.signature(lfdnav.unseen).parameters
    assert (u["maps_per_family"].default, u["queries_per_map"].default, u["seed"].default) == (10, 12, 0)


def test_bad_keywords_and_values_name_the_argument(small_maps, models_dir):
    with pytest.raises(TypeError, match="sed"):
        lfdnav.reproduce(sed=1)
    with pytest.raises(TypeError, match="positional"):
        lfdnav.reproduce(0)
    with pytest.raises(TypeError, match="iterations"):
        lfdnav.dagger(iterations="one")
    with pytest.raises(ValueError, match="iterations"):
        lfdnav.dagger(iterations=-1)
    with pytest.raises(TypeError, match="sigmas"):
        lfdnav.robustness(sigmas=0.1)
    with pytest.raises(TypeError, match="train"):
        lfdnav.robustness(train={"iterations": 1})
    with pytest.raises(TypeError, match="maps_per_famly"):
        lfdnav.unseen(maps_per_famly=1)
    # Values the protocol refuses name the keyword, not the command's flag.
    with pytest.raises(ValueError, match="^test_fraction 2"):
        lfdnav.reproduce(test_fraction=2.0)
    with pytest.raises(ValueError, match="dagger_models `mlp`"):
        lfdnav.reproduce(dagger_models=["xgb", "mlp"])
    with pytest.raises(TypeError, match="dagger_models"):
        lfdnav.reproduce(dagger_models="xgb")
    with pytest.raises(ValueError, match="repeats"):
        lfdnav.robustness(models=models_dir, maps=small_maps, repeats=0)
    with pytest.raises(ValueError, match=r'^dagger\(\): argument beta_schedule: beta schedule "sometimes": '
                                         r'expected constant:P, linear or exp:P'):
        lfdnav.dagger(maps=small_maps, beta_schedule="sometimes", **SMALL)
    with pytest.raises(ValueError, match=r"^dagger\(\): argument beta_schedule: beta schedule parameter must lie in 0\.\.=1, got 2"):
        lfdnav.dagger(maps=small_maps, beta_schedule="constant:2", **SMALL)
    with pytest.raises(FileNotFoundError, match="no-such-folder"):
        lfdnav.dagger(maps=small_maps / "no-such-folder", **SMALL)


def test_dagger_returns_the_report_and_both_models(small_maps, small_dagger):
    report, bc, model = small_dagger
    assert (report["model"], report["iterations"], report["seed"]) == ("rf", 1, 0)
    assert [r["round"] for r in report["rounds"]] == [0, 1]
    assert report["rounds"][1]["rows"] > report["rounds"][0]["rows"]
    # The defaults: the replanner teaches, the full features (the paper's 11 and every memory column).
    assert (report["teacher"], report["features"]) == ("replan", "full")
    assert isinstance(bc, lfdnav.LoadedModel) and model.n_features_in_ == 38
    # The models are the rounds': evaluated again on the validation routes, the same TR.
    for m, r in ((bc, report["rounds"][0]), (model, report["rounds"][1])):
        assert lfdnav.evaluate(m, str(small_maps / "validation"))["tr"] == r["validation"]["tr"]


def test_robustness_sweeps_both_models(small_maps, models_dir, small_dagger):
    rep = lfdnav.robustness(models=models_dir, maps=small_maps, sigmas=[0, 0.1], slips=[0.2], dropouts=[1.0])
    assert (rep["seed"], rep["routes"], rep["teacher"], rep["features"]) == (0, 8, "replan", "full")
    assert [(p["model"], p["sweep"], p["sigma"], p["slip"], p["dropout"]) for p in rep["points"]] == [
        (m, s, sigma, slip, dropout) for m in ("bc", "dagger", "bug2", "replan", "belief") for s, sigma, slip, dropout in
        (("sigma", 0.0, 0.0, 0.0), ("sigma", 0.1, 0.0, 0.0), ("slip", 0.0, 0.2, 0.0), ("dropout", 0.0, 0.0, 1.0))]
    # Without noise, slip and dropout, the episodes are the plain validation ones.
    for p, r in ((rep["points"][0], small_dagger.report["rounds"][0]), (rep["points"][4], small_dagger.report["rounds"][1])):
        assert (p["episodes"], p["tr"]) == (8, r["validation"]["tr"])
    # Every reading lost: the sonars show open space everywhere; the replanner, which trusts them,
    # drives into the walls it cannot see.
    replan = [p for p in rep["points"] if p["model"] == "replan"]
    assert replan[0]["tr"] == 100.0 and replan[3]["dropout"] == 1.0 and replan[3]["collisions"] > 0


def test_robustness_seeds_summarise_each_seed_s_sweep(small_maps, models_dir):
    kw = dict(models=models_dir, maps=small_maps, sigmas=[0.1], slips=[0.0], dropouts=[0.1])
    out = lfdnav.robustness_seeds(2, **kw)
    assert out["summary"]["seeds"] == [0, 1] and len(out["runs"]) == 2
    assert all(r["tr"]["n"] == 2 for r in out["summary"]["rows"])
    # Seed 1's sweep is robustness(seed=1)'s (timings aside), and the summary its mean with seed 0's.
    one = lfdnav.robustness(seed=1, **kw)
    strip = lambda points: [{k: v for k, v in p.items() if k != "us_per_step"} for p in points]
    assert strip(out["runs"][1]["points"]) == strip(one["points"])
    first = out["summary"]["rows"][0]
    assert first["tr"]["mean"] == pytest.approx((out["runs"][0]["points"][0]["tr"] + one["points"][0]["tr"]) / 2)
    assert list(inspect.signature(lfdnav.robustness_seeds).parameters)[0] == "seeds"
    with pytest.raises(TypeError, match="robustness_seeds"):
        lfdnav.robustness_seeds(True, **kw)


def test_regimes_seeds_summarise_each_seed_s_table():
    kw = dict(sizes=[32], sigmas=[0.1], maps_per_family=1, routes_per_map=1, queries_per_map=1)
    out = lfdnav.regimes_seeds("0..2", **kw)
    assert out["summary"]["seeds"] == [0, 1] and len(out["runs"]) == 2
    belief = [r for r in out["summary"]["rows"] if r["policy"] == "belief"]
    assert belief and all(r["tr"]["n"] == 2 for r in belief)
    with pytest.raises(ValueError, match="seeds"):
        lfdnav.regimes_seeds([], **kw)


def test_unseen_runs_every_family(small_maps, models_dir, small_dagger):
    rep = lfdnav.unseen(models=models_dir, maps=small_maps, maps_per_family=1, routes_per_map=1, queries_per_map=1)
    assert rep["families"] == ["validation", "rooms", "maze", "movingai"]
    assert [(r["family"], r["model"]) for r in rep["rows"]] == [
        (f, m) for f in rep["families"] for m in ("expert", "bug2", "replan", "belief", "bc", "dagger")]
    assert rep["rows"][4]["summary"]["tr"] == small_dagger.report["rounds"][0]["validation"]["tr"]
    gaps = {(g["family"], g["model"]): g for g in rep["gaps"]}
    replan = {r["family"]: r["summary"]["tr"] for r in rep["rows"] if r["model"] == "replan"}
    for (family, model), g in gaps.items():
        assert g["gap"] == replan[family] - g["tr"] and model in ("bc", "dagger")
    assert len(gaps) == 8
    assert all(r["summary"]["episodes"] == 1 for r in rep["maps"] if r["family"] in ("rooms", "maze"))


@needs_bin
def test_dagger_robustness_unseen_equal_the_cli(small_maps, small_dagger, tmp_path):
    out = tmp_path / "dagger"
    cli = cli_json("dagger", "--maps", small_maps, *SMALL_FLAGS, "--out", out)
    assert without_times(cli["rounds"]) == without_times(small_dagger.report["rounds"])
    assert untimed({k: v for k, v in cli.items() if k != "rounds"}) == untimed(
        {k: v for k, v in small_dagger.report.items() if k != "rounds"})
    # The CLI's models folder, read by both.
    grid = {"sigmas": [0, 0.1], "slips": [0.2]}
    py = lfdnav.robustness(models=out, maps=small_maps, **grid)
    cli = cli_json("robustness", "--models", out, "--maps", small_maps, "--sigmas", "0,0.1", "--slips", "0.2",
                   "--out", tmp_path / "rob")
    # The command prints the library's report itself: the same record, grid values unwidened.
    assert untimed(cli) == untimed(py)
    small = {"maps_per_family": 1, "routes_per_map": 1, "queries_per_map": 1}
    py = lfdnav.unseen(models=out, maps=small_maps, **small)
    cli = cli_json("unseen", "--models", out, "--maps", small_maps, "--maps-per-family", "1", "--routes-per-map", "1",
                   "--queries-per-map", "1", "--out", tmp_path / "unseen")

    def outcomes(rows):
        return [{k: v for k, v in r.items() if k != "summary"}
                | {k: v for k, v in r["summary"].items() if k != "te"} for r in rows]

    assert outcomes(cli["rows"]) == outcomes(py["rows"]) and outcomes(cli["maps"]) == outcomes(py["maps"])


@needs_bin
def test_reproduce_equals_the_cli(tmp_path, small_maps):
    """The paper's pipeline twice (Python, then the command) on the small maps: the same 26
    records. (Both front ends call one library function; its full-size run is the committed
    `docs/reproduce/`, re-made by `lfdnav reproduce`.)"""
    results, models = lfdnav.reproduce(seed=0, dagger_rounds=0, maps=small_maps)
    cli = cli_json("reproduce", "--seed", "0", "--dagger-rounds", "0", "--maps", small_maps,
                   "--out", tmp_path / "results")
    assert len(results["models"]) == len(cli["models"]) == len(models) == 26
    keys = ("name", "kind", "members", "tr", "tp", "outcomes", "accuracy", "precision", "recall", "f1")
    for ours, theirs in zip(results["models"], cli["models"]):
        assert {k: ours[k] for k in keys} == {k: theirs[k] for k in keys}, ours["name"]
    assert (results["seed"], results["episodes"], results["test_fraction"]) == (0, 8, 0.05)
    assert results["expert"]["tr"] == cli["expert"]["tr"] and "dagger" not in results
    # The returned models are the records': spec keys in the paper's order, the same TR again.
    assert list(models)[:4] == ["rf", "xgb", "ada", "bag"]
    rf = results["models"][0]
    assert (rf["name"], rf["kind"]) == ("RF", "base")
    assert lfdnav.evaluate(models["rf"], small_maps / "validation")["tr"] == rf["tr"]


def test_summarize_refuses_what_is_not_a_list_of_results():
    with pytest.raises(TypeError, match="list of reproduce"):
        lfdnav.summarize("results.json")
    with pytest.raises(ValueError, match="no runs"):
        lfdnav.summarize([])
    with pytest.raises(ValueError, match="not a list of reproduce results"):
        lfdnav.summarize([{"seed": 0}])


def test_parse_seeds_is_public_and_names_the_setting():
    assert lfdnav.parse_seeds("3") == [0, 1, 2]
    assert lfdnav.parse_seeds("5..8") == [5, 6, 7] and lfdnav.parse_seeds("5..=6") == [5, 6]
    for bad in ["0", "8..5", "x", "99999999"]:
        with pytest.raises(ValueError, match="^seeds "):
            lfdnav.parse_seeds(bad)


def test_regimes_tables_the_planners_and_a_folder_s_policies(models_dir, small_dagger):
    rep = lfdnav.regimes(models=[f"small={models_dir}"], sizes=[32], sigmas=[0.0], maps_per_family=1,
                         routes_per_map=1, queries_per_map=1)
    policies = [r["policy"] for r in rep["rows"] if r["family"] == "validation"]
    assert policies == ["expert", "belief", "replan", "bug2", "small bc", "small dagger"]
    bc = next(r for r in rep["rows"] if r["family"] == "paper" and r["policy"] == "small bc")
    assert (bc["size"], bc["episodes"], bc["teacher"], bc["features"]) == (32, 6, "replan", "full")
    assert all(r["us_per_step"] > 0 for r in rep["rows"])
    with pytest.raises(ValueError, match="^sizes "):
        lfdnav.regimes(sizes=[8])
    with pytest.raises(ValueError, match="models `x`: give NAME=DIR"):
        lfdnav.regimes(models=["x"])


def test_dagger_with_the_replan_teacher_records_it_and_its_features(small_maps, tmp_path):
    report, bc, model = lfdnav.dagger(maps=small_maps, teacher="replan", features="sensed", **SMALL)
    assert (report["teacher"], report["features"], model.n_features_in_) == ("replan", "sensed", 19)
    path = tmp_path / "m.json"
    model.save(str(path))
    assert json.loads(path.read_text())["trained_on"]["teacher"] == "replan"
    # Driven on the set its file records (19 features could be sensed or frontier).
    again = lfdnav.evaluate(lfdnav.load_model(str(path)), str(small_maps / "validation"))
    assert again["tr"] == report["rounds"][-1]["validation"]["tr"]
    assert 0 < report["distilled"]["leaves"] and report["distilled"]["max_depth"] == 12
    with pytest.raises(ValueError, match=r"^dagger\(\): argument teacher: unknown variant `oracle`, expected `expert` or `replan`"):
        lfdnav.dagger(maps=small_maps, teacher="oracle", **SMALL)

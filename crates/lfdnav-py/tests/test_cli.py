"""Results equal the `lfdnav` command line's for the same inputs and seed."""
import json
import subprocess

import numpy as np
import pytest

import lfdnav
from conftest import MAPS, lfdnav_binary

BIN = lfdnav_binary()
pytestmark = pytest.mark.skipif(BIN is None, reason="no lfdnav binary (set LFDNAV_BIN or cargo build -p lfdnav-cli)")


def run(*args):
    subprocess.run([str(BIN), *map(str, args)], check=True, capture_output=True, text=True)


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    cols = {n: i for i, n in enumerate(header)}
    table = np.loadtxt(path, delimiter=",", skiprows=1, dtype=str, ndmin=2)
    return cols, table


@pytest.fixture(scope="module")
def cli_train_demos(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "demos.csv"
    run("demos", "--maps", MAPS / "train", "--out", out)
    cols, t = read_csv(out)
    X = t[:, [cols[n] for n in lfdnav.FEATURE_NAMES]].astype(np.float32)
    y = t[:, cols["action"]].astype(np.int64)
    return out, X, y


def test_demos_equal_the_cli(cli_train_demos):
    _, X_cli, y_cli = cli_train_demos
    for maps in (lfdnav.training_maps(), str(MAPS / "train")):
        X, y = lfdnav.demos(maps)
        np.testing.assert_array_equal(X, X_cli)  # bit-identical: the CSV holds round-trip floats
        np.testing.assert_array_equal(y, y_cli)


def test_demos_with_options_equal_the_cli(tmp_path):
    out = tmp_path / "demos.csv"
    options = dict(restarts=2, seed=5, sonar_range=6)
    run("demos", "--maps", MAPS / "validation", "--out", out, *[
        a for k, v in options.items() for a in (f"--{k.replace('_', '-')}", v)])
    cols, t = read_csv(out)
    X, y, meta = lfdnav.demos(str(MAPS / "validation"), features="memory", return_meta=True, **options)
    names = lfdnav._lfdnav.MEMORY_FEATURE_NAMES
    assert len(y) == len(t) > 0
    np.testing.assert_array_equal(X, t[:, [cols[n] for n in names]].astype(np.float32))
    np.testing.assert_array_equal(y, t[:, cols["action"]].astype(np.int64))
    np.testing.assert_array_equal(np.array(meta["map_names"])[meta["map"]], t[:, cols["map"]])
    np.testing.assert_array_equal(meta["route"], t[:, cols["route"]].astype(np.int64))
    np.testing.assert_array_equal(meta["step"], t[:, cols["step"]].astype(np.int64))
    assert X[:, :8].max() == 6.0


def test_models_equal_the_cli(cli_train_demos, tmp_path):
    path, X, y = cli_train_demos
    assert len(np.unique(y)) == 8, "all 8 actions occur, so class indices are actions"
    seed = 7
    model = tmp_path / "rf.json"
    run("train", "--data", path, "--test", path, "--model", "rf", "--seed", seed, "--set", "n_estimators=10",
        "--out", model)
    pred = tmp_path / "pred.csv"
    run("predict", "--model", model, "--data", path, "--out", pred)
    cols, t = read_csv(pred)
    cli_actions = t[:, cols["action"]].astype(np.int64)

    loaded = lfdnav.load_model(str(model))
    np.testing.assert_array_equal(loaded.predict(X), cli_actions)
    # The CLI seeds base learner rf (index 0) with derive_seed(seed, 0 + 1).
    ours = lfdnav.RandomForestClassifier(n_estimators=10, random_state=lfdnav._lfdnav.derive_seed(seed, 1))
    ours.fit(X, y)
    assert json.loads(ours.to_json()) == json.loads(model.read_text())
    np.testing.assert_array_equal(ours.predict(X), cli_actions)


def test_evaluate_equals_cli_eval(cli_train_demos, tmp_path):
    path, X, y = cli_train_demos
    model = tmp_path / "tree.json"
    tree = lfdnav.DecisionTreeClassifier(max_depth=8, random_state=0).fit(X, y)
    tree.save(str(model))
    out = subprocess.run([str(BIN), "eval", "--model", str(model), "--maps", str(MAPS / "validation"), "--json"],
                         check=True, capture_output=True, text=True).stdout
    cli = json.loads(out)["models"][0]
    ours = lfdnav.evaluate(tree)
    assert cli["tr"] == pytest.approx(ours["tr"])
    # One record for both: the same keys, the same episodes (times aside); the command's rows also
    # name the file each model came from and the feature set it reads.
    assert set(ours) == set(cli) - {"file", "features"}
    assert (cli["file"], cli["features"]) == (str(model), "paper")
    untimed = lambda es: [{k: v for k, v in e.items() if k != "time_s"} for e in es]
    assert untimed(ours["episodes"]) == untimed(cli["episodes"])
    assert ours["outcomes"] == cli["outcomes"]
    assert (ours["name"], cli["name"]) == ("model", "tree"), "a file is named by its stem"

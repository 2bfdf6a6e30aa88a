"""Hostile input against the installed wheel: every class gets an exception of the documented
kind (a ``ValueError`` subclass, ``TypeError`` or ``OSError``), never a Rust panic
(``PanicException`` is not an ``Exception``, so a panic fails these tests), an abort, a hang or
unbounded memory.

The classes, and where each is covered:

* sizes taken from a file or an argument, checked before anything is allocated: here
  (``Map``, MovingAI headers, model ``n_classes`` and XGBoost ``num_class``, estimator counts);
* reads bounded and of regular files only (devices, links to them, FIFOs): here;
* outputs never half-written: here (a save that fails leaves nothing);
* flags validated like their siblings: here (the protocols' settings) and
  ``test_env.py::test_bad_arguments_name_the_argument`` (the environment's);
* Python edge cases: a policy's labels (``test_evaluate.py::test_policy_errors_propagate``),
  actions (``test_vec_env.py``, ``NavEnv.step(2.5)``), one estimator fitted from two threads
  (``test_estimators.py::test_fits_from_two_threads_leave_one_consistent_model``);
* model files that contradict themselves (leaves not finite or not summing to 1): here.
"""
import json
import os
import threading

import numpy as np
import pytest

import lfdnav


@pytest.fixture(scope="module")
def tiny_model_json():
    rng = np.random.default_rng(0)
    X = rng.random((200, 11)).astype(np.float32)
    y = (X[:, 0] * 3).astype(np.int64)
    model = lfdnav.RandomForestClassifier(n_estimators=2, max_depth=3, random_state=0).fit(X, y)
    return json.loads(model._native.to_json())


def _write(tmp_path, name, value):
    path = tmp_path / name
    path.write_text(value if isinstance(value, str) else json.dumps(value))
    return path


def _first_tree(doc):
    return doc["model"]["estimators"][0]


# --- sizes ---------------------------------------------------------------------------------

@pytest.mark.parametrize("w,h", [(2**40, 2**40), (10**6, 10**6), (0, 3), (2**64, 1)])
def test_a_map_size_is_checked_before_anything_is_allocated(w, h):
    with pytest.raises((ValueError, OverflowError), match="too large|at least one cell|too big|overflow"):
        lfdnav.Map(w, h)


def test_a_movingai_header_is_checked_before_the_grid_is_allocated(tmp_path):
    path = _write(tmp_path, "huge.map", "type octile\nheight 1000000000\nwidth 1000000000\nmap\n")
    with pytest.raises(lfdnav.MapFormatError, match=r"huge\.map:4: a 1000000000x1000000000 map is too large"):
        lfdnav.Map.from_movingai(path)


@pytest.mark.parametrize("n_classes", [2**62, 10**12, 10**6])
def test_a_model_claiming_a_huge_class_count_is_refused(tmp_path, tiny_model_json, n_classes):
    doc = json.loads(json.dumps(tiny_model_json))
    for tree in doc["model"]["estimators"]:
        tree["n_classes"] = n_classes
    path = _write(tmp_path, "huge.json", doc)
    with pytest.raises(lfdnav.ModelFormatError, match="huge.json"):
        lfdnav.load_model(str(path))


def test_an_xgboost_model_claiming_a_huge_class_count_is_refused(tmp_path):
    doc = {"learner": {"learner_model_param": {"num_class": str(2**62), "num_feature": "11",
                                               "base_score": "5E-1"},
                       "objective": {"name": "multi:softprob"},
                       "gradient_booster": {"model": {"trees": [], "tree_info": []}}},
           "version": [2, 1, 4]}
    path = _write(tmp_path, "xgb.json", doc)
    with pytest.raises(lfdnav.ModelFormatError, match="xgb.json"):
        lfdnav.load_model(str(path))


def test_counts_are_bounded_where_they_enter():
    X = np.zeros((4, 11), dtype=np.float32)
    y = np.array([0, 1, 0, 1])
    with pytest.raises(ValueError, match="n_estimators"):
        lfdnav.RandomForestClassifier(n_estimators=4_000_000_000).fit(X, y)
    with pytest.raises(lfdnav.InvalidDataError, match="n_classes must be in 1..=4096"):
        lfdnav.NativeModel.fit("rf", {}, 0, X, y, 10**12)
    with pytest.raises(ValueError, match="restarts"):
        lfdnav.demos(lfdnav.validation_maps(), restarts=10**9)
    with pytest.raises(ValueError, match="num_envs"):
        lfdnav.VecNavEnv(10**9)


# --- reads ---------------------------------------------------------------------------------

def _not_regular_paths(tmp_path):
    fifo = tmp_path / "fifo.png"
    os.mkfifo(fifo)
    link = tmp_path / "zero.png"
    link.symlink_to("/dev/zero")
    return ["/dev/zero", str(link), str(fifo)]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_devices_links_to_them_and_fifos_are_refused_before_any_read(tmp_path):
    loaders = [lfdnav.Map.load, lfdnav.Map.from_png, lfdnav.Map.from_movingai, lfdnav.load_model]
    for path in _not_regular_paths(tmp_path):
        for load in loaders:
            # A FIFO nobody writes to would block a reader for ever: the refusal must come first.
            outcome = []
            worker = threading.Thread(target=lambda: outcome.append(_raised(load, path)), daemon=True)
            worker.start()
            worker.join(timeout=30)
            assert outcome, f"{load.__name__}({path}) hung"
            error = outcome[0]
            assert isinstance(error, (ValueError, OSError)), (load.__name__, path, error)
            # `Map.load` picks the reader by extension: `/dev/zero` has none.
            told = "unknown map format" if load is lfdnav.Map.load and path == "/dev/zero" else "not a regular file"
            assert told in str(error), (load.__name__, path, error)


def _raised(load, path):
    try:
        load(path)
    except BaseException as e:  # noqa: B902 - a PanicException must be seen, not escape
        return e
    return None


def test_a_routes_file_that_is_a_fifo_is_refused(tmp_path):
    maps = tmp_path / "maps"
    maps.mkdir()
    lfdnav.Map(8, 8).save(maps / "open.png")
    os.mkfifo(maps / "routes.csv")
    with pytest.raises((ValueError, OSError), match="not a regular file"):
        lfdnav.MapSet.load(maps)


# --- outputs -------------------------------------------------------------------------------

def test_a_save_that_fails_leaves_nothing(tmp_path, tiny_model_json):
    model = lfdnav.NativeModel.from_json(json.dumps(tiny_model_json))
    (tmp_path / "file").write_text("kept")
    with pytest.raises((OSError, ValueError)):
        model.save(tmp_path / "file" / "m.json")
    with pytest.raises((OSError, ValueError)):
        lfdnav.Map(8, 8).save(tmp_path / "file" / "m.png")
    with pytest.raises((OSError, ValueError)):
        model.save(tmp_path)  # a folder, not a file
    assert [p.name for p in tmp_path.iterdir()] == ["file"]
    assert (tmp_path / "file").read_text() == "kept"


def test_a_save_replaces_the_old_file_whole(tmp_path, tiny_model_json):
    model = lfdnav.NativeModel.from_json(json.dumps(tiny_model_json))
    path = tmp_path / "m.json"
    path.write_text("old")
    model.save(path)
    assert json.loads(path.read_text())["format"] == "lfdnav-model"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json"]


# --- flags ---------------------------------------------------------------------------------

@pytest.mark.parametrize("settings, name", [
    ({"rollout_sigma": float("nan")}, "rollout-sigma|rollout_sigma"),
    ({"rollout_sigma": -0.5}, "rollout-sigma|rollout_sigma"),
    ({"rollout_slip": float("inf")}, "rollout-slip|rollout_slip"),
    ({"iterations": 10**9}, "iterations"),
    ({"fresh_maps": 10**12}, "fresh"),
])
def test_dagger_settings_are_checked_before_any_work(settings, name):
    with pytest.raises(ValueError, match=name):
        lfdnav.dagger(**settings)


@pytest.mark.parametrize("settings, name", [
    ({"validation_maps": 10**12}, "validation"),
    ({"selection_maps": 10**12}, "selection"),
    ({"test_fraction": float("nan")}, "test-fraction|test_fraction"),
    ({"set": ["rf.n_estimators=4000000000"]}, "n_estimators"),
])
def test_reproduce_settings_are_checked_before_any_work(settings, name):
    with pytest.raises(ValueError, match=name):
        lfdnav.reproduce(**settings)


# --- model files ---------------------------------------------------------------------------

@pytest.mark.parametrize("bad", ["1e999", "-0.5", "3.0"])
def test_leaves_must_be_a_distribution(tmp_path, tiny_model_json, bad):
    doc = json.loads(json.dumps(tiny_model_json))
    tree = _first_tree(doc)
    assert tree["mixed"], "the fixture has a mixed leaf"
    tree["mixed"][0] = "BAD"
    path = _write(tmp_path, "leaf.json", json.dumps(doc).replace('"BAD"', bad))
    with pytest.raises(lfdnav.ModelFormatError, match="leaf.json"):
        lfdnav.load_model(str(path))

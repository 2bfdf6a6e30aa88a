"""Expert demonstrations as numpy arrays."""
import numpy as np
import pytest

import lfdnav


def test_shapes_dtypes_and_names(val_demos):
    X, y = val_demos
    assert X.dtype == np.float32 and y.dtype == np.int64
    assert X.ndim == 2 and X.shape[1] == 11 and X.shape[0] == y.shape[0] > 1000
    assert lfdnav.FEATURE_NAMES == ("d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr")
    assert set(np.unique(y)) <= set(range(8))
    assert np.all(X[:, :8] >= 0) and np.all(X[:, :8] <= 10.0), "sonars are capped at the range R = 10"
    assert np.all((X[:, 8] >= 0) & (X[:, 8] <= 7)) and np.all((X[:, 9] >= 0) & (X[:, 9] <= 8))


def test_rows_follow_the_optimal_paths(validation):
    X, y, meta = lfdnav.demos(validation, return_meta=True)
    assert meta["feature_names"] == list(lfdnav.FEATURE_NAMES)
    # One row per step of each route's optimal path: the step counts match A*.
    for i, (name, start, goal) in enumerate(validation.routes[:6]):
        m = validation.map_names.index(name)
        rows = (meta["map"] == m) & (meta["route"] == i % 2)
        cells, _ = lfdnav.astar(validation.map(name), start, goal)
        assert rows.sum() == len(cells) - 1
        np.testing.assert_array_equal(meta["step"][rows], np.arange(len(cells) - 1))


def test_straight_open_route_is_all_forward():
    X, y = lfdnav.demos(lfdnav.Map(12, 12), [((1, 5), (9, 5))])
    assert len(y) == 8 and np.all(y == 0)
    np.testing.assert_allclose(X[:, 10], np.arange(8, 0, -1), rtol=0, atol=1e-6)  # DR counts down


def test_bad_arguments():
    with pytest.raises(TypeError):
        lfdnav.demos(42)
    with pytest.raises(ValueError):
        lfdnav.demos(lfdnav.Map(5, 5))  # a single map needs routes


def test_option_defaults_are_the_core_s():
    import inspect

    defaults = lfdnav._lfdnav.demo_option_defaults()  # lfdnav_core::demos::DemoOptions::default()
    params = inspect.signature(lfdnav.demos).parameters
    assert set(defaults) <= set(params), "every DemoOptions field is a keyword of demos()"
    for name, value in defaults.items():
        assert params[name].default == value, name


def test_restarts_and_seed(validation):
    X0, y0, m0 = lfdnav.demos(validation, return_meta=True)
    X, y, meta = lfdnav.demos(validation, restarts=2, seed=4, return_meta=True)
    assert len(y) > len(y0)
    # Each route's clean run comes first, then its extra runs (each starting again at step 0).
    assert np.sum(meta["step"] == 0) > np.sum(m0["step"] == 0)
    X2, y2 = lfdnav.demos(validation, restarts=2, seed=4)
    np.testing.assert_array_equal(X, X2)
    np.testing.assert_array_equal(y, y2)
    X3, _ = lfdnav.demos(validation, restarts=2, seed=5)
    assert X3.shape != X.shape or not np.array_equal(X3, X)
    # The options that measured no gain are gone, as from the command.
    with pytest.raises(TypeError, match="perturb"):
        lfdnav.demos(validation, perturb=0.3)


def test_memory_features_and_sonar_range(validation):
    X, y = lfdnav.demos(validation)
    Xm, ym, meta = lfdnav.demos(validation, features="memory", return_meta=True)
    assert Xm.shape == (X.shape[0], 13) and meta["feature_names"][11:] == ["prev", "visits"]
    np.testing.assert_array_equal(Xm[:, :11], X)
    np.testing.assert_array_equal(ym, y)
    first = meta["step"] == 0
    assert np.all(Xm[first, 11] == 8) and np.all(Xm[:, 12] == 0)  # an optimal path never revisits
    np.testing.assert_array_equal(Xm[~first, 11], y[np.flatnonzero(~first) - 1])  # prev = last action
    Xr, yr = lfdnav.demos(validation, sonar_range=5)
    np.testing.assert_array_equal(yr, y)  # the expert does not look at the sonars
    assert Xr[:, :8].max() == 5.0 and X[:, :8].max() == 10.0


@pytest.mark.parametrize("kwargs, name", [
    ({"restarts": -2}, "restarts"),
    ({"seed": -1}, "seed"),
    ({"sonar_range": 0.0}, "sonar_range"),
    ({"features": "both"}, "features"),
    ({"teacher": "oracle"}, "teacher"),
])
def test_bad_options_name_the_option(kwargs, name):
    with pytest.raises(ValueError, match=name):
        lfdnav.demos(lfdnav.Map(12, 12), [((1, 5), (9, 5))], **kwargs)
    with pytest.raises(ValueError, match="unknown demonstration option"):
        lfdnav._lfdnav.demos_arrays(lfdnav.validation_maps(), {"no_such_option": 1})


def test_the_replan_teacher_labels_by_what_the_sonars_showed():
    """A wall with a gap at the bottom, beyond sonar range from the start: the expert goes round
    it at once, the replanner heads for the goal until it sees the wall."""
    grid = np.zeros((30, 30), dtype=bool)
    grid[:26, 15] = True
    m = lfdnav.Map.from_numpy(grid)
    route = [((2, 3), (27, 3))]
    Xe, ye = lfdnav.demos(m, route)
    Xr, yr, meta = lfdnav.demos(m, route, teacher="replan", features="sensed", return_meta=True)
    assert len(yr) > len(ye) and ye[0] != yr[0]
    np.testing.assert_array_equal(Xe[0], Xr[0, :11])
    assert meta["feature_names"][11:] == [f"r{k}" for k in range(1, 9)]
    assert lfdnav._lfdnav.demo_option_defaults()["teacher"] == "expert"

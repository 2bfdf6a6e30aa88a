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

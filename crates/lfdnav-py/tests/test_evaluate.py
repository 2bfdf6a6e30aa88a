"""The validation protocol: native models in Rust, Python predict objects, the same episodes."""
import numpy as np
import pytest

import lfdnav


@pytest.fixture(scope="module")
def small_rf(val_demos):
    X, y = val_demos
    return lfdnav.RandomForestClassifier(n_estimators=10, random_state=0).fit(X, y)


class PythonSide:
    """Drives the robot with a model's predict from Python (what a scikit-learn model does)."""

    def __init__(self, model):
        self.model, self.calls = model, 0

    def predict(self, X):
        assert X.shape == (1, 11) and X.dtype == np.float32
        self.calls += 1
        return self.model.predict(X)


def test_native_and_python_loops_agree(small_rf, validation):
    native = lfdnav.evaluate(small_rf, validation)
    wrapper = PythonSide(small_rf)
    python = lfdnav.evaluate(wrapper, validation)
    assert native["episodes"] == python["episodes"] == 80
    assert wrapper.calls == sum(o["steps"] + (o["outcome"] == "collision") for o in python["outcomes"])
    for a, b in zip(native["outcomes"], python["outcomes"]):
        assert (a["map"], a["outcome"], a["steps"], a["path_length"]) == (b["map"], b["outcome"], b["steps"],
                                                                           b["path_length"])
    assert native["tr"] == python["tr"] and native["tp"] == pytest.approx(python["tp"])


def test_summary_is_consistent(small_rf):
    r = lfdnav.evaluate(small_rf)  # default: the embedded validation set
    outs = [o["outcome"] for o in r["outcomes"]]
    assert r["successes"] == outs.count("success")
    assert r["successes"] + r["collisions"] + r["loops"] + r["step_limits"] == r["episodes"] == 80
    assert r["tr"] == pytest.approx(100 * r["successes"] / 80)
    ok = [o for o in r["outcomes"] if o["outcome"] == "success"]
    if ok:
        assert r["tp"] == pytest.approx(np.mean([o["path_length"] for o in ok]))
        assert all(o["path_length"] >= o["optimal_length"] - 1e-9 for o in ok)


def test_expert_imitation_is_perfect_on_its_own_states():
    """A policy that has memorised the expert on an open map succeeds along the optimal path."""
    m = lfdnav.Map(20, 20)
    routes = [((2, 2), (15, 9)), ((17, 3), (3, 16))]
    X, y = lfdnav.demos(m, routes)
    tree = lfdnav.DecisionTreeClassifier().fit(X, y)
    r = lfdnav.evaluate(tree, m, routes)
    assert r["tr"] == 100.0
    for o, (s, g) in zip(r["outcomes"], routes):
        assert o["path_length"] == pytest.approx(lfdnav.astar(m, s, g)[1])


def test_policy_errors_propagate(validation):
    with pytest.raises(ValueError, match="not an action index"):
        lfdnav.evaluate(lambda X: [9], validation)

    class Boom:
        def predict(self, X):
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        lfdnav.evaluate(Boom(), validation)
    with pytest.raises(TypeError):
        lfdnav.evaluate(object(), validation)


def test_constant_policy_outcomes(validation):
    """Always 'forward' never loops (it moves) and ends by a collision or at the goal."""
    r = lfdnav.evaluate(lambda X: np.zeros(len(X), dtype=int), validation)
    assert r["loops"] == 0 and r["collisions"] + r["successes"] + r["step_limits"] == 80
    assert r["collisions"] > 0

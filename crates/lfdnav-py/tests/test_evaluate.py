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
        assert X.ndim == 2 and X.shape[1] == 11 and X.dtype == np.float32
        self.calls += 1
        self.rows = getattr(self, "rows", 0) + len(X)
        return self.model.predict(X)


def test_native_and_python_loops_agree(small_rf, validation):
    native = lfdnav.evaluate(small_rf, validation)
    wrapper = PythonSide(small_rf)
    python = lfdnav.evaluate(wrapper, validation)
    assert len(native["episodes"]) == len(python["episodes"]) == 80
    # Lock-step: one call per action of the longest episode, one row per action of every episode.
    actions = [o["steps"] + (o["outcome"] == "collision") for o in python["episodes"]]
    assert (wrapper.calls, wrapper.rows) == (max(actions), sum(actions))
    for a, b in zip(native["episodes"], python["episodes"]):
        assert (a["map"], a["outcome"], a["steps"], a["length"]) == (b["map"], b["outcome"], b["steps"], b["length"])
    assert native["tr"] == python["tr"] and native["tp"] == pytest.approx(python["tp"])


def test_summary_is_consistent(small_rf):
    r = lfdnav.evaluate(small_rf)  # default: the embedded validation set
    outs = [o["outcome"] for o in r["episodes"]]
    n = r["outcomes"]
    assert n["success"] == outs.count("success") and n["collision"] == outs.count("collision")
    assert n["success"] + n["collision"] + n["loop"] + n["step_limit"] == len(r["episodes"]) == 80
    assert r["tr"] == pytest.approx(100 * n["success"] / 80)
    assert r["us_per_step"] == pytest.approx(1e6 * sum(o["time_s"] for o in r["episodes"])
                                             / sum(o["steps"] for o in r["episodes"]))
    assert (r["kind"], r["members"]) == ("base", ["rf"])
    ok = [o for o in r["episodes"] if o["outcome"] == "success"]
    if ok:
        assert r["tp"] == pytest.approx(np.mean([o["length"] for o in ok]))
        assert all(o["length"] >= o["optimal_length"] - 1e-9 for o in ok)


def test_expert_imitation_is_perfect_on_its_own_states():
    """A policy that has memorised the expert on an open map succeeds along the optimal path."""
    m = lfdnav.Map(20, 20)
    routes = [((2, 2), (15, 9)), ((17, 3), (3, 16))]
    X, y = lfdnav.demos(m, routes)
    tree = lfdnav.DecisionTreeClassifier().fit(X, y)
    r = lfdnav.evaluate(tree, m, routes)
    assert r["tr"] == 100.0
    for o, (s, g) in zip(r["episodes"], routes):
        assert o["length"] == pytest.approx(lfdnav.astar(m, s, g)[1])


def test_policy_errors_propagate(validation):
    with pytest.raises(ValueError, match="not an action index"):
        lfdnav.evaluate(lambda X: np.full(len(X), 9), validation)
    with pytest.raises(ValueError, match="non-integer"):
        lfdnav.evaluate(lambda X: np.full(len(X), 0.7), validation)
    with pytest.raises(ValueError, match="shape"):
        lfdnav.evaluate(lambda X: [0], validation)
    with pytest.raises(TypeError, match="labels"):
        lfdnav.evaluate(lambda X: np.array(["forward"] * len(X)), validation)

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
    n = r["outcomes"]
    assert n["loop"] == 0 and n["collision"] + n["success"] + n["step_limit"] == 80
    assert n["collision"] > 0 and r["kind"] == "python"


def test_lockstep_equals_an_episode_at_a_time_loop_in_python(small_rf, validation):
    """The lock-step evaluation against the plain loop a user would write: NavEnv, one episode per
    route (episode i seeded derive_seed(0, i), as evaluate does), one predict call per step."""
    pytest.importorskip("gymnasium")
    env = lfdnav.NavEnv(validation, detect_loops=True)
    loop = []
    for i in range(80):
        obs, info = env.reset(seed=lfdnav._lfdnav.derive_seed(0, i), options={"route": i})
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(int(small_rf.predict(obs[None, :])[0]))
            done = terminated or truncated
        loop.append((info["outcome"], info["steps"], info["path_length"]))
    lock = lfdnav.evaluate(PythonSide(small_rf), validation)
    assert [(o["outcome"], o["steps"], o["length"]) for o in lock["episodes"]] == loop


def test_rollouts_of_the_sensor_only_baselines(validation):
    """The replanner and Bug2 keep state per episode: each episode gets its own. The replanner
    reaches all 80 validation goals, Bug2 the 60 its wall walks allow (docs/baselines.md)."""
    replan = lfdnav.rollouts("replan", validation)
    assert len(replan) == 80 and all(r["outcome"] == "success" for r in replan)
    bug2 = lfdnav.rollouts("bug2", validation)
    assert sum(r["outcome"] == "success" for r in bug2) == 60
    assert all(r["outcome"] != "collision" for r in bug2 + replan)
    with pytest.raises(ValueError, match="policy must be 'expert', 'replan', 'bug2'"):
        lfdnav.rollouts("oracle", validation)

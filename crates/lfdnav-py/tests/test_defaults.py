"""The Python keyword defaults are the Rust settings' defaults (one definition), and the
environments and rollouts take ``sonar_noise=``."""
import inspect

import numpy as np
import pytest

pytest.importorskip("gymnasium")

import lfdnav  # noqa: E402
from lfdnav import _lfdnav  # noqa: E402
from lfdnav import estimators  # noqa: E402

ESTIMATORS = [
    (lfdnav.DecisionTreeClassifier, "tree"),
    (lfdnav.RandomForestClassifier, "rf"),
    (lfdnav.BaggingClassifier, "bag"),
    (lfdnav.AdaBoostClassifier, "ada"),
    (lfdnav.GradientBoostingClassifier, "xgb"),
]


def _defaults(f):
    return {n: p.default for n, p in inspect.signature(f).parameters.items()
            if p.default is not inspect.Parameter.empty}


@pytest.mark.parametrize("cls,kind", ESTIMATORS)
def test_estimator_defaults_are_the_rust_learners(cls, kind):
    rust = _lfdnav.NativeModel.defaults(kind)
    ours = _defaults(cls.__init__)
    ours.pop("random_state")
    rename = getattr(cls, "_rename", {})
    assert sorted(rename.get(k, k) for k in ours) == sorted(rust), cls
    for name, value in ours.items():
        key = rename.get(name, name)
        # The Python default, in the Rust syntax, is the Rust default (`None` for all features).
        want = rust[key]
        got = estimators._to_param(value)
        if want == "all":
            assert value is None, (cls, name)
        elif key in estimators._FLOAT_PARAMS:
            assert float(got) == float(want), (cls, name)
        else:
            assert got == want, (cls, name, got, want)


def test_estimator_api_is_unchanged():
    # The keyword defaults users saw before they were read from Rust.
    assert _defaults(lfdnav.RandomForestClassifier.__init__)["n_estimators"] == 100
    assert _defaults(lfdnav.RandomForestClassifier.__init__)["max_features"] == "sqrt"
    assert _defaults(lfdnav.AdaBoostClassifier.__init__)["max_depth"] == 1
    g = _defaults(lfdnav.GradientBoostingClassifier.__init__)
    assert (g["learning_rate"], g["max_depth"], g["reg_lambda"]) == (pytest.approx(0.3), 6, 1.0)
    assert lfdnav.RandomForestClassifier().get_params()["bootstrap"] is True


def test_env_defaults_are_the_rust_settings():
    rust = dict(_lfdnav.env_defaults())
    assert rust == {"max_steps": None, "sonar_range": None, "sonar_sigma": 0.0, "slip": 0.0,
                    "features": "paper", "detect_loops": False, "sonar_noise": "clean"}
    for f in (lfdnav.NavEnv.__init__, lfdnav.VecNavEnv.__init__):
        d = _defaults(f)
        for k, v in rust.items():
            assert d[k] == v, (f, k)
    d = _defaults(lfdnav.rollouts)
    for k, v in rust.items():
        if k != "detect_loops":  # rollouts detect loops by default: their drivers are deterministic
            assert d[k] == v, k
    assert d["detect_loops"] is True
    from lfdnav import _minari
    d = _defaults(_minari.to_minari)
    for k, v in rust.items():
        # to_minari's features default to the model file's own set (None: that, else paper).
        assert d[k] == (None if k == "features" else v), k


def test_sonar_noise_reaches_the_environments_and_rollouts():
    env = lfdnav.NavEnv(sonar_noise="indoor")
    assert env.sonar_noise == "indoor"
    assert lfdnav.NavEnv().sonar_noise == "clean"
    venv = lfdnav.VecNavEnv(2, sonar_noise="hit_sigma=0.05", seed=0)
    assert venv.sonar_noise == "hit_sigma=0.05"
    venv.close()
    clean = lfdnav.rollouts("expert", seed=0)
    noisy = lfdnav.rollouts("expert", seed=0, sonar_noise="harsh")
    assert len(clean) == len(noisy)
    assert any(not np.array_equal(a["obs"], b["obs"]) for a, b in zip(clean, noisy))
    # The environment's noise model is the rollouts'.
    from_env = lfdnav.rollouts("expert", lfdnav.NavEnv(sonar_noise="harsh"), seed=0)
    assert all(np.array_equal(a["obs"], b["obs"]) for a, b in zip(noisy, from_env))


@pytest.mark.parametrize("bad", ["foggy", "hit_sigma=-0.1", "max=0.7,rand=0.7"])
def test_bad_sonar_noise_is_a_value_error_naming_it(bad):
    for make in (lambda: lfdnav.NavEnv(sonar_noise=bad),
                 lambda: lfdnav.VecNavEnv(1, sonar_noise=bad),
                 lambda: lfdnav.rollouts("expert", sonar_noise=bad)):
        with pytest.raises(ValueError, match="sonar_noise"):
            make()
    with pytest.raises(ValueError, match="sonar_noise"):
        lfdnav.NavEnv(sonar_noise="indoor", sonar_sigma=0.1)
    with pytest.raises(TypeError, match="sonar_noise"):
        lfdnav.NavEnv(sonar_noise=0.1)


def test_demos_take_sonar_noise_and_goal_sight():
    maps = lfdnav.validation_maps()
    d = _defaults(lfdnav.demos)
    rust = dict(_lfdnav.demo_option_defaults())
    for k, v in rust.items():
        if k in d:
            assert d[k] == v, k
    # The options a file records only when not their defaults are among them too.
    assert (rust["sonar_noise"], rust["goal_sight"]) == (d["sonar_noise"], d["goal_sight"]) == ("clean", "line")
    X, y = lfdnav.demos(maps, teacher="replan", features="full")
    Xn, yn = lfdnav.demos(maps, teacher="replan", features="full", sonar_noise="indoor")
    assert X.shape[1] == Xn.shape[1] == 38
    assert X.shape != Xn.shape or not np.array_equal(X, Xn)
    # The same seed, the same noisy demonstrations.
    Xa, ya = lfdnav.demos(maps, teacher="replan", features="full", sonar_noise="indoor")
    assert np.array_equal(Xn, Xa) and np.array_equal(yn, ya)
    Xs, _ = lfdnav.demos(maps, goal_sight="sonar")
    assert Xs.shape[1] == 11


@pytest.mark.parametrize("bad", ["foggy", "hit_sigma=-0.1"])
def test_demos_refuse_a_bad_sonar_noise_naming_it(bad):
    with pytest.raises(ValueError, match="sonar_noise"):
        lfdnav.demos(lfdnav.validation_maps(), sonar_noise=bad)
    with pytest.raises(TypeError, match="sonar_noise"):
        lfdnav.demos(lfdnav.validation_maps(), sonar_noise=0.1)

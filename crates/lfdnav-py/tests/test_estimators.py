"""scikit-learn compatible estimators: conventions, determinism, errors, pickling, check_estimator."""
import json
import pickle

import numpy as np
import pytest

import lfdnav
from conftest import XGBOOST_DATA

BASES = [
    lfdnav.RandomForestClassifier(n_estimators=10),
    lfdnav.GradientBoostingClassifier(n_estimators=10),
    lfdnav.AdaBoostClassifier(n_estimators=10),
    lfdnav.BaggingClassifier(n_estimators=5),
    lfdnav.DecisionTreeClassifier(),
]
KIND = {"RandomForestClassifier": "rf", "GradientBoostingClassifier": "xgb", "AdaBoostClassifier": "ada",
        "BaggingClassifier": "bag", "DecisionTreeClassifier": "tree"}


def ids(e):
    return type(e).__name__


@pytest.mark.parametrize("est", BASES, ids=ids)
def test_defaults_are_the_rust_learners(est):
    """Every constructor default equals the Rust learner's default, key by key."""
    rust = lfdnav.NativeModel.defaults(KIND[type(est).__name__])
    py = type(est)()._rust_params()
    assert py.keys() == rust.keys()
    for k in rust:
        a, b = py[k], rust[k]
        try:
            assert float(a) == float(b), k
        except ValueError:
            assert a.lower() in (b.lower(), "none" if b == "all" else b), k


@pytest.mark.parametrize("est", BASES, ids=ids)
def test_fit_predict_conventions(est, blobs):
    X, y = blobs
    labels = np.array(["b", "a", "c"])[y]  # string labels map to sorted classes
    assert est.fit(X, labels) is est
    np.testing.assert_array_equal(est.classes_, ["a", "b", "c"])
    assert est.n_features_in_ == 2
    p = est.predict_proba(X)
    assert p.shape == (len(X), 3)
    np.testing.assert_allclose(p.sum(axis=1), 1.0, atol=1e-5)
    np.testing.assert_array_equal(est.predict(X), est.classes_[p.argmax(axis=1)])
    assert est.score(X, labels) > 0.9


@pytest.mark.parametrize("est", BASES[:4], ids=ids)
def test_same_seed_same_model_other_seed_other_model(est, val_demos):
    from sklearn.base import clone

    X, y = val_demos[0][:3000], val_demos[1][:3000]
    a = clone(est).set_params(random_state=3).fit(X, y)
    b = clone(est).set_params(random_state=3).fit(X, y)
    assert a.to_json() == b.to_json()
    if not isinstance(est, lfdnav.AdaBoostClassifier):  # stumps over all features are not random
        c = clone(est).set_params(random_state=4, **({"subsample": 0.5} if "subsample" in est.get_params() else {}))
        assert c.fit(X, y).to_json() != a.to_json()


def test_params_round_trip_and_unknown_values(blobs):
    X, y = blobs
    rf = lfdnav.RandomForestClassifier()
    assert rf.get_params()["n_estimators"] == 100
    rf.set_params(n_estimators=7, max_depth=3)
    assert rf.get_params()["max_depth"] == 3
    seven = rf.fit(X, y).to_json()
    assert lfdnav.RandomForestClassifier(n_estimators=7, max_depth=3).fit(X, y).to_json() == seven
    assert rf.set_params(n_estimators=8).fit(X, y).to_json() != seven
    with pytest.raises(lfdnav.InvalidParameterError, match="max_features"):
        lfdnav.RandomForestClassifier(max_features="most").fit(X, y)
    with pytest.raises(ValueError, match="n_estimators"):
        lfdnav.RandomForestClassifier(n_estimators=0).fit(X, y)
    with pytest.raises(ValueError, match="invalid parameter|Invalid parameter"):
        lfdnav.RandomForestClassifier().set_params(n_trees=5)


def test_bad_data_raises_value_error(blobs):
    X, y = blobs
    rf = lfdnav.RandomForestClassifier(n_estimators=3).fit(X, y)
    Xn = X.copy()
    Xn[3, 1] = np.nan
    for bad in (Xn, np.where(Xn == Xn, X, np.inf)):
        with pytest.raises(ValueError):
            lfdnav.RandomForestClassifier(n_estimators=3).fit(bad, y)
        with pytest.raises(ValueError):
            rf.predict(bad)
    with pytest.raises(ValueError, match="features"):
        rf.predict(X[:, :1])
    with pytest.raises(ValueError):
        rf.predict(X[0])  # 1-D
    with pytest.raises(ValueError):
        lfdnav.RandomForestClassifier().fit(X, y[:-1])
    with pytest.raises(ValueError, match="Unknown label type"):
        lfdnav.RandomForestClassifier().fit(X, y + 0.5)
    with pytest.raises(ValueError):
        lfdnav.RandomForestClassifier().fit(np.full((3, 2), 1e39), [0, 1, 0])  # overflows float32


def test_not_fitted():
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        lfdnav.RandomForestClassifier().predict(np.zeros((1, 2)))


@pytest.mark.parametrize("est", BASES, ids=ids)
def test_pickle_round_trip(est, blobs):
    X, y = blobs
    est.fit(X, y)
    back = pickle.loads(pickle.dumps(est))
    np.testing.assert_array_equal(back.predict_proba(X), est.predict_proba(X))
    assert back.get_params() == est.get_params()


def test_voting_hard_and_soft(val_demos):
    X, y = val_demos[0][:3000], val_demos[1][:3000]
    members = [("rf", lfdnav.RandomForestClassifier(n_estimators=10, random_state=1)),
               ("xgb", lfdnav.GradientBoostingClassifier(n_estimators=10, random_state=1))]
    soft = lfdnav.VotingClassifier(members, voting="soft").fit(X, y)
    p = np.mean([m.predict_proba(X) for m in soft.estimators_], axis=0)
    np.testing.assert_allclose(soft.predict_proba(X), p, atol=1e-5)
    hard = lfdnav.VotingClassifier(members, voting="hard").fit(X, y)
    assert set(hard.named_estimators_) == {"rf", "xgb"}
    agree = hard.estimators_[0].predict(X) == hard.estimators_[1].predict(X)
    np.testing.assert_array_equal(hard.predict(X)[agree], hard.estimators_[0].predict(X)[agree])
    assert members[0][1].__dict__.get("_native") is None, "fit clones the members"
    with pytest.raises(ValueError, match="voting"):
        lfdnav.VotingClassifier(members, voting="loud").fit(X, y)
    with pytest.raises(TypeError):
        lfdnav.VotingClassifier([("x", object())]).fit(X, y)


def test_sklearn_model_selection_and_pipeline(blobs):
    from sklearn.model_selection import GridSearchCV, cross_val_score
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    X, y = blobs
    scores = cross_val_score(lfdnav.RandomForestClassifier(n_estimators=10, random_state=0), X, y, cv=3)
    assert scores.shape == (3,) and scores.mean() > 0.9
    pipe = make_pipeline(StandardScaler(), lfdnav.GradientBoostingClassifier(n_estimators=10)).fit(X, y)
    assert pipe.score(X, y) > 0.9
    grid = GridSearchCV(lfdnav.DecisionTreeClassifier(), {"max_depth": [1, 3]}, cv=3).fit(X, y)
    assert grid.best_params_ == {"max_depth": 3}


def test_save_and_load_model(tmp_path, blobs):
    X, y = blobs
    rf = lfdnav.RandomForestClassifier(n_estimators=5, random_state=2).fit(X, y)
    rf.save(str(tmp_path / "m.json"))
    back = lfdnav.load_model(str(tmp_path / "m.json"))
    np.testing.assert_array_equal(back.predict(X), rf.predict(X))
    assert back.n_features_in_ == 2 and list(back.classes_) == [0, 1, 2]
    with pytest.raises(NotImplementedError):
        back.fit(X, y)
    (tmp_path / "bad.json").write_text('{"format": "lfdnav-model", "version": 99, "model": {}}')
    with pytest.raises(lfdnav.ModelFormatError, match="version"):
        lfdnav.load_model(str(tmp_path / "bad.json"))
    with pytest.raises(FileNotFoundError):
        lfdnav.load_model(str(tmp_path / "missing.json"))


def test_xgboost_model_matches_real_xgboost():
    expected = json.loads((XGBOOST_DATA / "softprob8.expected.json").read_text())
    m = lfdnav.XGBoostModel.load(str(XGBOOST_DATA / "softprob8.model.json"))
    rows = [i for i, r in enumerate(expected["inputs"]) if None not in r]
    assert rows, "the golden file has complete rows"
    X = np.array([expected["inputs"][i] for i in rows], dtype=np.float32)
    want = np.array([expected["prediction"][i] for i in rows])
    np.testing.assert_allclose(m.predict_proba(X), want, atol=1e-5)
    assert m.n_features_in_ == X.shape[1] and len(m.classes_) == 8


# --- scikit-learn's own estimator checks ---------------------------------------------------------
# Every applicable check passes, so no check is expected to fail. scikit-learn itself skips two:
# check_array_api_input (SCIPY_ARRAY_API unset) and check_classifier_data_not_an_array (without
# pandas); the sample_weight checks do not apply (fit takes no sample_weight).
EXPECTED_FAILED = {}


def _check_instances():
    yield from (type(e)(**{**e.get_params(), "random_state": 0}) for e in BASES)
    yield lfdnav.VotingClassifier([("rf", lfdnav.RandomForestClassifier(n_estimators=5)),
                                   ("ada", lfdnav.AdaBoostClassifier(n_estimators=5))], voting="soft")


@pytest.mark.parametrize("est", list(_check_instances()), ids=ids)
def test_check_estimator(est):
    from sklearn.utils.estimator_checks import check_estimator

    results = check_estimator(est, expected_failed_checks=EXPECTED_FAILED, on_fail=None)
    failed = [(r["check_name"], str(r["exception"])[:200]) for r in results if r["status"] == "failed"]
    assert not failed, failed
    passed = [r for r in results if r["status"] == "passed"]
    assert len(passed) >= 50, f"only {len(passed)} checks ran"
    assert all(r["status"] == "skipped" for r in results if r["status"] != "passed")


def test_fits_from_two_threads_leave_one_consistent_model():
    """fit releases the interpreter: two threads fitting one estimator with different label sets
    must each leave classes_ and the model from the same fit (the estimator's lock)."""
    import threading

    rng = np.random.RandomState(0)
    X = rng.rand(3000, 4)
    y2 = (X[:, 0] > 0.5).astype(int)
    y3 = np.minimum((X[:, 1] * 3).astype(int), 2) + 10
    est = lfdnav.RandomForestClassifier(n_estimators=20, random_state=0)
    # Without the lock 4 of 20 rounds came out inconsistent.
    for _ in range(20):
        threads = [threading.Thread(target=est.fit, args=(X, y)) for y in (y2, y3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        proba = est.predict_proba(X[:10])
        assert proba.shape[1] == len(est.classes_) == est._native.n_classes
        assert set(est.predict(X)) <= set(est.classes_)
    import pickle
    assert pickle.loads(pickle.dumps(est)).predict(X[:5]).tolist() == est.predict(X[:5]).tolist()

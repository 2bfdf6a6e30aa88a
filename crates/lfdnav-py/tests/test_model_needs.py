"""Model files record what they need (``trained_on``): the wheel writes it, reads it, and runs a
model on the sonar range it was trained with; one class-count rule."""
import json

import numpy as np
import pytest

import lfdnav


@pytest.fixture(scope="module")
def five(tmp_path_factory):
    """A small forest trained on range-5 demonstrations, saved and loaded back."""
    X, y = lfdnav.demos(lfdnav.validation_maps(), sonar_range=5)
    assert X[:, :8].max() <= 5.0
    rf = lfdnav.RandomForestClassifier(n_estimators=3, random_state=0).fit(X, y)
    path = tmp_path_factory.mktemp("m") / "five.json"
    rf.save(str(path), sonar_range=5)
    return path


def test_save_records_the_range_and_load_reads_it(five):
    record = json.loads(five.read_text())["trained_on"]
    assert record == {"actions": 8, "features": "paper", "sonar_range": 5.0}
    back = lfdnav.load_model(str(five))
    assert back._native.sonar_range == 5.0
    # Saved again, the record is kept; another range is refused.
    assert json.loads(back.to_json())["trained_on"] == record
    with pytest.raises(ValueError, match="trained with sonar range 5 cells; sonar_range=3 asked"):
        back.save(str(five.with_name("again.json")), sonar_range=3)


def test_a_policy_fitted_on_arrays_records_the_defaults(tmp_path):
    X, y = lfdnav.demos(lfdnav.validation_maps())
    rf = lfdnav.RandomForestClassifier(n_estimators=2, random_state=0).fit(X, y)
    assert json.loads(rf.to_json())["trained_on"] == {"actions": 8, "features": "paper", "sonar_range": 10.0}
    # A model that is no navigation policy gets no record.
    blobs = lfdnav.RandomForestClassifier(n_estimators=2).fit(np.eye(3, dtype=np.float32), [0, 1, 2])
    assert "trained_on" not in json.loads(blobs.to_json())


def test_evaluate_and_rollouts_run_the_model_on_its_range(five):
    model = lfdnav.load_model(str(five))
    scores = lfdnav.evaluate(model)
    runs = lfdnav.rollouts(model, lfdnav.validation_maps(), sonar_range=5)
    assert [r["outcome"] for r in runs] == [o["outcome"] for o in scores["episodes"]]
    assert all(r["obs"][:, :8].max() <= 5.0 for r in runs)
    assert [r["outcome"] for r in lfdnav.rollouts(model, lfdnav.validation_maps())] == \
        [r["outcome"] for r in runs]
    with pytest.raises(ValueError, match="sonar_range 3: the model was trained with sonar range 5 cells"):
        lfdnav.rollouts(model, lfdnav.validation_maps(), sonar_range=3)


def test_vote_members_must_agree(five):
    X, y = lfdnav.demos(lfdnav.validation_maps())
    ten = lfdnav.RandomForestClassifier(n_estimators=2, random_state=0).fit(X, y)
    five_model = lfdnav.load_model(str(five))
    with pytest.raises(ValueError, match="members of a vote must be trained alike"):
        lfdnav.NativeModel.vote([five_model._native, ten._native], "soft")
    both = lfdnav.NativeModel.vote([five_model._native, five_model._native], "soft")
    assert both.sonar_range == 5.0


def test_one_class_count_rule():
    X = np.repeat(np.arange(12, dtype=np.float32)[:, None], 11, axis=1)
    twelve = lfdnav.DecisionTreeClassifier().fit(X, np.arange(12))
    for run in (lambda m: lfdnav.evaluate(m), lambda m: lfdnav.rollouts(m)):
        with pytest.raises(ValueError, match="the model has 12 classes; there are 8 actions"):
            run(twelve._native)

"""lfdnav.Navigator: the Rust navigator from Python — a model file or a NativeModel, cells or
metres, and a ValueError naming the argument for every bad input."""
import math

import pytest

import lfdnav


def test_a_file_navigator_acts_in_cells_and_remembers_its_observation(model_file):
    nav = lfdnav.Navigator(str(model_file))
    assert (nav.features, nav.sonar_range) == ("paper", 10.0)
    nav.reset((2, 2, 7), (8, 8))
    a = nav.act([10.0] * 8, (2, 2, 7))
    assert a in range(8)
    obs = nav.observation()
    # GR 0 (the goal straight ahead along SE), DG 1 (sonar 1 reads free space past it), DR 6·√2.
    assert obs[8:10] == [0.0, 1.0]
    assert obs[10] == pytest.approx(6 * math.sqrt(2), rel=1e-6)
    # An echo nearer than the goal on sonar 1: no sonar sees it.
    nav.reset((2, 2, 7), (8, 8))
    nav.act([3.0] + [10.0] * 7, (2, 2, 7))
    assert nav.observation()[9] == 0.0


def test_metres_give_the_target_cell_and_heading(model_file):
    nav = lfdnav.Navigator(str(model_file), resolution=0.05, size=(53, 53))
    nav.reset_metres((0.125, 2.525, 0.0), (2.425, 2.525))
    c = nav.act_metres([0.5] * 8, (0.125, 2.525, 0.05))
    assert set(c) == {"action", "action_name", "cell", "heading", "x", "y", "yaw"}
    assert lfdnav.ACTION_NAMES[c["action"]] == c["action_name"]
    assert c["yaw"] == pytest.approx(c["heading"] * math.pi / 4)
    # The target is one cell from the pose's cell (2, 2), its centre in metres.
    dx, dy = c["cell"][0] - 2, c["cell"][1] - 2
    assert max(abs(dx), abs(dy)) == 1
    assert c["x"] == pytest.approx(0.05 * (c["cell"][0] + 0.5))
    assert c["y"] == pytest.approx(0.05 * (53 - c["cell"][1] - 0.5))


def test_a_native_model_navigator_takes_its_features_and_range():
    X, y = lfdnav.demos(lfdnav.validation_maps(), features="memory")
    rf = lfdnav.RandomForestClassifier(n_estimators=2, random_state=0).fit(X, y)
    nav = lfdnav.Navigator(model=rf._native, features="memory", sonar_range=10)
    assert nav.features == "memory"
    with pytest.raises(ValueError, match="^model: "):
        lfdnav.Navigator(model=rf._native, features="paper")


@pytest.mark.parametrize(
    "readings, message",
    [
        ([1.0] * 7, "^readings: expected 8"),
        ([1.0] * 7 + [-0.5], "^readings: d8 = -0.5"),
        ([float("nan")] + [1.0] * 7, "^readings: d1 = NaN"),
        ([10.5] + [1.0] * 7, "^readings: d1 = 10.5 cells is not a distance from 0 to the model's sonar range 10"),
    ],
)
def test_bad_readings_are_value_errors(model_file, readings, message):
    nav = lfdnav.Navigator(str(model_file))
    nav.reset((2, 2, 0), (10, 2))
    with pytest.raises(ValueError, match=message):
        nav.act(readings, (2, 2, 0))


def test_bad_poses_goals_and_models_are_value_errors(model_file, tmp_path):
    nav = lfdnav.Navigator(str(model_file), resolution=1.0, size=(20, 10))
    with pytest.raises(ValueError, match="^goal: .* is the start cell"):
        nav.reset((3, 3, 0), (3, 3))
    with pytest.raises(ValueError, match="^start: .* outside the map frame"):
        nav.reset((30, 3, 0), (3, 3))
    with pytest.raises(ValueError, match="^start: heading 9"):
        nav.reset((3, 3, 9), (5, 3))
    nav.reset((3, 3, 0), (8, 3))
    with pytest.raises(ValueError, match="^pose: the first pose after reset"):
        nav.act([1.0] * 8, (4, 3, 0))
    nav.act([1.0] * 8, (3, 3, 0))
    with pytest.raises(ValueError, match="^pose: .* outside the map frame"):
        nav.act([1.0] * 8, (3, 10, 0))
    with pytest.raises(ValueError, match="^frame: metres need a map frame"):
        lfdnav.Navigator(str(model_file)).reset_metres((0.0, 0.0, 0.0), (1.0, 1.0))
    with pytest.raises(ValueError, match="^size: "):
        lfdnav.Navigator(str(model_file), resolution=0.05)
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ValueError):
        lfdnav.Navigator(str(bad))
    with pytest.raises(ValueError, match="^sonar_range: "):
        X, y = lfdnav.demos(lfdnav.validation_maps())
        rf = lfdnav.RandomForestClassifier(n_estimators=1, random_state=0).fit(X, y)
        lfdnav.Navigator(model=rf._native, sonar_range=-1)


def test_the_sonar_noise_is_the_models_unless_given(model_file):
    # A file trained clean keeps its memory on the sensed map; the noise may be given.
    assert lfdnav.Navigator(str(model_file)).sonar_noise == "clean"
    nav = lfdnav.Navigator(str(model_file), sonar_noise="indoor")
    assert nav.sonar_noise == "indoor"
    nav.reset((3, 3, 0), (8, 3))
    assert nav.act([1.0] * 8, (3, 3, 0)) in range(8)
    with pytest.raises(ValueError, match="^sonar_noise"):
        lfdnav.Navigator(str(model_file), sonar_noise="foggy")

"""The Gymnasium environment."""
import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import lfdnav  # noqa: E402


def test_passes_gymnasium_check_env():
    env = lfdnav.NavEnv(render_mode="rgb_array")
    check_env(env, skip_render_check=False)


def test_gymnasium_make():
    import lfdnav.env

    env = gym.make(lfdnav.env.ENV_ID, max_steps=5)
    obs, info = env.reset(seed=0)
    assert obs.shape == (11,) and 0 <= info["expert_action"] < 8
    check_env(env.unwrapped)


def test_spaces_and_reset_determinism():
    env = lfdnav.NavEnv()
    assert env.action_space == gym.spaces.Discrete(8)
    assert env.observation_space.shape == (11,) and env.observation_space.dtype == np.float32
    a, ia = env.reset(seed=5)
    b, ib = env.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    assert (ia["map"], ia["route"]) == (ib["map"], ib["route"])
    assert env.observation_space.contains(a)


def test_following_the_expert_reaches_the_goal_optimally():
    env = lfdnav.NavEnv()
    for route in (0, 41, 79):
        obs, info = env.reset(options={"route": route})
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(info["expert_action"])
            total += reward
            done = terminated or truncated
        assert info["outcome"] == "success" and terminated
        assert info["path_length"] == pytest.approx(info["optimal_length"])
        assert total > 10.0


def test_collision_and_truncation():
    env = lfdnav.NavEnv(maps=lfdnav.Map(6, 6), routes=[((0, 0), (5, 5))], max_steps=3)
    env.reset(seed=0)
    # Facing SE at (0, 0): turning right 90° faces SW and leaves the map.
    _, reward, terminated, truncated, info = env.step(2)
    assert (terminated, truncated, info["outcome"], reward) == (True, False, "collision", -10.0)
    with pytest.raises(RuntimeError):
        env.step(0)
    env.reset(seed=0)
    for a in (0, 7, 7):  # forward to (1, 1), back to (0, 0) facing NW, back to (1, 1): no goal
        _, _, terminated, truncated, info = env.step(a)
    assert info["pose"][:2] == (1, 1) and info["steps"] == 3
    assert truncated and not terminated and info["outcome"] == "step_limit"


def test_render_frame():
    env = lfdnav.NavEnv(render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (53 * 8, 53 * 8, 3)
    assert lfdnav.NavEnv().render() is None
    with pytest.raises(ValueError):
        lfdnav.NavEnv(render_mode="human")
    with pytest.raises(ValueError):
        env.step(8)

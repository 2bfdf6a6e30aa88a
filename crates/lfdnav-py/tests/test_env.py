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

    env = gym.make(lfdnav.NAV_ID, max_steps=5)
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


def drive_expert(env, route, seed):
    """One episode on ``route`` stepped with the expert's actions: (final info, observations, rewards)."""
    obs, info = env.reset(seed=seed, options={"route": route})
    observations, rewards, done = [obs], [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(info["expert_action"])
        observations.append(obs)
        rewards.append(reward)
        done = terminated or truncated
    return info, np.array(observations), rewards


def test_expert_episode_equals_the_core_run_episode_with_noise_and_slip():
    env = lfdnav.NavEnv(sonar_sigma=0.05, slip=0.25)
    assert (env.sonar_sigma, env.slip) == (pytest.approx(0.05), 0.25)
    off_path = 0
    for route in (0, 17, 41, 79):
        for seed in (1, 2, 3):
            info, _, _ = drive_expert(env, route, seed)
            ref = env.expert_episode(route, seed)  # lfdnav_core::episode::run_episode, ExpertPolicy
            got = (info["outcome"], info["steps"], info["path_length"], env.trajectory())
            assert got == (ref["outcome"], ref["steps"], ref["path_length"], ref["trajectory"]), (route, seed)
            assert info["optimal_length"] == ref["optimal_length"]
            off_path += info["path_length"] > info["optimal_length"] + 1e-9 or info["outcome"] != "success"
    assert off_path > 0, "slip 0.25 never pushed the expert off its optimal path"
    # Another seed, another episode; the same seed, the same episode.
    runs = {tuple(env.expert_episode(41, s)["trajectory"]) for s in range(6)}
    assert len(runs) > 1
    assert drive_expert(env, 41, 4)[0]["path_length"] == drive_expert(env, 41, 4)[0]["path_length"]


def test_sonar_noise_changes_only_the_sonars():
    clean, noisy = lfdnav.NavEnv(), lfdnav.NavEnv(sonar_sigma=0.1)
    info_c, obs_c, _ = drive_expert(clean, 5, seed=9)
    info_n, obs_n, _ = drive_expert(noisy, 5, seed=9)
    # The expert reads its pose, not the sonars: the same path; the readings differ, gr/dg/dr do not.
    assert (info_c["outcome"], info_c["steps"]) == (info_n["outcome"], info_n["steps"]) == ("success", info_c["steps"])
    assert not np.array_equal(obs_c[:, :8], obs_n[:, :8])
    np.testing.assert_array_equal(obs_c[:, 8:], obs_n[:, 8:])
    assert np.all((obs_n[:, :8] >= 0) & (obs_n[:, :8] <= 10.0))
    # Seeded: the same seed gives the same readings, another seed others.
    np.testing.assert_array_equal(drive_expert(noisy, 5, seed=9)[1], obs_n)
    assert not np.array_equal(drive_expert(noisy, 5, seed=10)[1], obs_n)


def test_loop_is_reported_when_asked():
    open_map = dict(maps=lfdnav.Map(10, 10), routes=[((1, 1), (8, 1))])
    # Back and forth between (1, 1) and (2, 1): the second return to a (cell, heading) is a loop.
    env = lfdnav.NavEnv(**open_map, detect_loops=True)
    env.reset(seed=0)
    _, _, terminated, truncated, info = env.step(0)  # forward to (2, 1)
    assert info["outcome"] is None
    env.step(7)  # back to (1, 1), facing West
    _, reward, terminated, truncated, info = env.step(7)  # back to (2, 1) facing East: seen before
    assert (terminated, truncated, info["outcome"], info["steps"]) == (False, True, "loop", 3)
    assert reward == pytest.approx(1.0 - 0.01)  # the usual progress reward, no penalty
    assert info["outcome"] in lfdnav.OUTCOME_NAMES
    with pytest.raises(RuntimeError):
        env.step(0)
    # Off by default (an arbitrary agent may not be deterministic), and never with slip or noise.
    for kwargs in ({}, {"detect_loops": True, "slip": 0.1}, {"detect_loops": True, "sonar_sigma": 0.01}):
        env = lfdnav.NavEnv(**open_map, **kwargs)
        env.reset(seed=0)
        done, info = False, {}
        while not done:
            _, _, terminated, truncated, info = env.step(7)
            done = terminated or truncated
        assert info["outcome"] != "loop", kwargs
    assert info["outcome"] in ("step_limit", "collision")


def test_memory_features():
    env = lfdnav.NavEnv(maps=lfdnav.Map(10, 10), routes=[((1, 1), (8, 1))], features="memory")
    assert env.observation_space.shape == (13,) and env.feature_names[11:] == ("prev", "visits")
    assert env.observation_space.high[11] == 8.0 and env.observation_space.high[12] == 64.0
    obs, _ = env.reset(seed=0)
    assert obs.shape == (13,) and tuple(obs[11:]) == (8.0, 0.0)  # no previous action, first visit
    obs, *_ = env.step(0)
    assert tuple(obs[11:]) == (0.0, 0.0)
    obs, *_ = env.step(7)  # back to the start cell: visited once before
    assert tuple(obs[11:]) == (7.0, 1.0)
    assert env.observation_space.contains(obs)
    # The first 11 are the paper's features of the same state.
    paper = lfdnav.NavEnv(maps=lfdnav.Map(10, 10), routes=[((1, 1), (8, 1))])
    p, _ = paper.reset(seed=0)
    for a in (0, 7):
        p, *_ = paper.step(a)
    np.testing.assert_array_equal(obs[:11], p)
    check_env(lfdnav.NavEnv(features="memory", sonar_sigma=0.02, slip=0.1))


@pytest.mark.parametrize("features", ["paper", "memory", "tremaux", "sensed", "frontier", "stall", "full"])
def test_every_feature_set_s_observations_lie_in_its_space(features):
    env = lfdnav.NavEnv(family="rooms", features=features)
    names = env.feature_names
    assert env.observation_space.shape == (len(names),) and env.observation_space.low.min() == 0.0
    high = dict(zip(names, env.observation_space.high))
    assert high["d1"] == 10.0 and high.get("prev", 8.0) == 8.0 and high.get("r1", 32.0) == 32.0
    for route in range(4):
        obs, info = env.reset(seed=route, options={"route": route})
        done = False
        while not done:
            assert env.observation_space.contains(obs), dict(zip(names, obs))
            a = info["expert_action"] if route % 2 else int(env.np_random.integers(8))
            obs, _, terminated, truncated, info = env.step(a)
            done = terminated or truncated
        assert env.observation_space.contains(obs)
    check_env(env)
    vec = lfdnav.VecNavEnv(2, family="rooms", features=features)
    assert vec.single_observation_space == env.observation_space


def test_sonar_range():
    env = lfdnav.NavEnv(sonar_range=4)
    assert env.sonar_range == 4.0 and np.all(env.observation_space.high[:8] == 4.0)
    X, _, meta = lfdnav.demos(sonar_range=4, return_meta=True)  # the same validation routes
    for route in (0, 1, 30):
        obs, info = env.reset(options={"route": route})
        first = np.flatnonzero((meta["step"] == 0) & (meta["map"] == env.mapset.map_names.index(info["map"]))
                               & (meta["route"] == route % 2))[0]
        np.testing.assert_array_equal(obs, X[first])
        assert obs[:8].max() <= 4.0
    check_env(env)


@pytest.mark.parametrize("kwargs, name", [
    ({"sonar_range": -1.0}, "sonar_range"),
    ({"sonar_range": 0}, "sonar_range"),
    ({"sonar_range": float("nan")}, "sonar_range"),
    ({"sonar_sigma": -0.1}, "sonar_sigma"),
    ({"sonar_sigma": 1.5}, "sonar_sigma"),
    ({"slip": -0.5}, "slip"),
    ({"slip": 1.01}, "slip"),
    ({"features": "both"}, "features"),
    ({"max_steps": 0}, "max_steps"),
])
def test_bad_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        lfdnav.NavEnv(**kwargs)
    if name != "max_steps":  # the native simulator checks them itself too
        with pytest.raises(ValueError, match=name):
            settings = {**lfdnav._lfdnav.env_defaults(), **kwargs}
            lfdnav._lfdnav.NavSim(lfdnav.validation_maps(), settings)

"""VecNavEnv: spaces, autoreset modes, seeding, equality with NavEnv, bad input; rollouts and the
expert policy."""
import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.vector import AutoresetMode  # noqa: E402

import lfdnav  # noqa: E402
import lfdnav.env  # noqa: E402,F401  (registers lfdnav/Nav-v0)


def scripted(step, n):
    """Reproducible pseudo-random actions for n environments at a step."""
    return (np.arange(n) * 40503 + step * 2654435761) % 8


def run(env, steps, seed):
    obs, info = env.reset(seed=seed)
    trace = [obs]
    for s in range(steps):
        obs, rew, term, trunc, info = env.step(scripted(s, env.num_envs))
        trace.append(np.column_stack([obs, rew, term, trunc, info["pose"], info["route"]]))
    return trace


def test_spaces_and_make_vec():
    env = gym.make_vec("lfdnav/Nav-v0", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(env.unwrapped, lfdnav.VecNavEnv) and env.num_envs == 4
    assert env.single_action_space == gym.spaces.Discrete(8)
    assert env.action_space == gym.spaces.MultiDiscrete([8] * 4)
    assert env.observation_space.shape == (4, 11) and env.observation_space.dtype == np.float32
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = env.reset(seed=0)
    assert obs.shape == (4, 11) and env.observation_space.contains(obs)
    obs, rew, term, trunc, info = env.step(env.action_space.sample())
    assert (rew.dtype, term.dtype, trunc.dtype) == (np.float64, np.bool_, np.bool_)
    assert info["pose"].shape == (4, 3) and info["expert_action"].shape == (4,)
    env.close()


def test_seeding_does_not_depend_on_num_envs():
    wide = run(lfdnav.VecNavEnv(1100), 60, seed=3)  # enough environments to step in parallel
    narrow = run(lfdnav.VecNavEnv(2), 60, seed=3)
    for w, n in zip(wide, narrow):
        np.testing.assert_array_equal(w[:2], n)
    again = run(lfdnav.VecNavEnv(2), 60, seed=3)
    assert all(np.array_equal(a, b) for a, b in zip(again, narrow))
    other = run(lfdnav.VecNavEnv(2), 60, seed=4)
    assert not all(np.array_equal(a, b) for a, b in zip(other, narrow))


def test_a_vector_of_one_equals_nav_env_across_episodes():
    vec = lfdnav.VecNavEnv(1, sonar_sigma=0.05, slip=0.1, features="memory")
    single = lfdnav.NavEnv(sonar_sigma=0.05, slip=0.1, features="memory")
    vobs, vinfo = vec.reset(seed=8)
    obs, info = single.reset(seed=8)
    episodes = 0
    for s in range(400):
        np.testing.assert_array_equal(vobs[0], obs)
        assert tuple(vinfo["pose"][0]) == info["pose"] and vinfo["route"][0] == info["route"]
        a = int(scripted(s, 1)[0])
        vobs, vrew, vterm, vtrunc, vinfo = vec.step(np.array([a]))
        obs, rew, term, trunc, info = single.step(a)
        assert (vrew[0], vterm[0], vtrunc[0]) == (rew, term, trunc)
        if term or trunc:
            episodes += 1
            np.testing.assert_array_equal(vobs[0], obs)
            # NEXT_STEP: the vector resets on its next step; the single env on reset().
            vobs, vrew, vterm, vtrunc, vinfo = vec.step(np.array([0]))
            assert (vrew[0], vterm[0], vtrunc[0], vinfo["steps"][0]) == (0.0, False, False, 0)
            obs, info = single.reset()
    assert episodes > 10


def test_step_before_reset_raises_as_nav_env_does():
    for env, action in ((lfdnav.VecNavEnv(2, seed=0), np.zeros(2, dtype=np.int64)), (lfdnav.NavEnv(), 0)):
        with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
            env.step(action)
        env.reset(seed=0)
        env.step(action)


def test_next_step_autoreset_ignores_the_action_and_reports_a_fresh_episode():
    env = lfdnav.VecNavEnv(3, max_steps=2)
    env.reset(seed=1)
    for s in range(2):
        obs, rew, term, trunc, info = env.step(env.expert_actions())
    assert np.all(term | trunc) and np.all(info["outcome"] >= 0)
    obs, rew, term, trunc, info = env.step(np.zeros(3, dtype=np.int64))
    assert np.all(rew == 0) and not np.any(term | trunc) and np.all(info["steps"] == 0)
    assert np.all(info["executed_action"] == -1) and np.all(info["outcome"] == -1)


def test_same_step_autoreset_reports_final_observations():
    env = lfdnav.VecNavEnv(2, max_steps=3, autoreset_mode=AutoresetMode.SAME_STEP)
    assert env.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    env.reset(seed=0)
    ended = 0
    for s in range(12):
        obs, rew, term, trunc, info = env.step(env.expert_actions())
        done = term | trunc
        np.testing.assert_array_equal(info["_final_obs"], done)
        ended += done.sum()
        assert np.all(info["steps"][done] == 0) and np.all(info["final_steps"][done] == 3)
        assert np.all(info["final_outcome"][~done] == -1)
    assert ended == 8


def test_disabled_autoreset_needs_a_reset_mask():
    env = lfdnav.VecNavEnv(2, max_steps=1, autoreset_mode="Disabled")
    env.reset(seed=0)
    env.step(np.array([0, 0]))
    with pytest.raises(ValueError, match="has ended"):
        env.step(np.array([0, 0]))
    obs, info = env.reset(options={"reset_mask": np.array([True, False])})
    assert list(info["steps"]) == [0, 1]


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="num_envs"):
        lfdnav.VecNavEnv(0)
    with pytest.raises(TypeError, match="num_envs"):
        lfdnav.VecNavEnv(2.5)
    with pytest.raises(ValueError, match="autoreset_mode"):
        lfdnav.VecNavEnv(2, autoreset_mode="sometimes")
    with pytest.raises(ValueError, match="slip"):
        lfdnav.VecNavEnv(2, slip=2.0)
    env = lfdnav.VecNavEnv(3)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2, dtype=np.int64))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 1), dtype=np.int64))
    with pytest.raises(TypeError, match="integers"):
        env.step(np.full(3, 1.5))
    with pytest.raises(ValueError, match="not in 0..7"):
        env.step(np.array([0, 8, 0]))
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.array([True])})
    env.close()
    with pytest.raises(ValueError, match="closed"):
        env.step(np.zeros(3, dtype=np.int64))
    single = lfdnav.NavEnv()
    single.reset(seed=0)
    with pytest.raises(TypeError):
        single.step(2.5)
    with pytest.raises(ValueError):
        single.step(8)


def test_rollouts_have_the_imitation_layout():
    rolls = lfdnav.rollouts("expert")
    assert len(rolls) == 80
    for r in rolls:
        t = len(r["acts"])
        assert r["obs"].shape == (t + 1, 11) and r["obs"].dtype == np.float32
        assert r["acts"].dtype == np.int64 and r["rews"].shape == (t,) and r["poses"].shape == (t + 1, 3)
        assert r["terminal"] and r["outcome"] == "success" and r["infos"] is None
        np.testing.assert_array_equal(r["acts"], r["expert_acts"])
    X, y = lfdnav.demos()
    # The expert's rollouts are its demonstrations: the same rows and labels, route by route.
    np.testing.assert_array_equal(np.concatenate([r["obs"][:-1] for r in rolls]), X)
    np.testing.assert_array_equal(np.concatenate([r["acts"] for r in rolls]), y)


def test_rollouts_of_a_model_and_of_a_predict_callable_agree(val_demos):
    X, y = val_demos
    rf = lfdnav.RandomForestClassifier(n_estimators=5, random_state=0).fit(X, y)
    native = lfdnav.rollouts(rf)
    python = lfdnav.rollouts(lambda obs: rf.predict(obs))
    for a, b in zip(native, python):
        np.testing.assert_array_equal(a["obs"], b["obs"])
        np.testing.assert_array_equal(a["acts"], b["acts"])
        assert a["terminal"] == b["terminal"] and a["outcome"] == b["outcome"]
    # The same episodes as lfdnav.evaluate.
    r = lfdnav.evaluate(rf)
    assert [o["outcome"] for o in r["episodes"]] == [x["outcome"] for x in native]
    env = lfdnav.NavEnv(features="memory", slip=0.2)
    mem = lfdnav.rollouts("expert", env, seed=1)
    assert mem[0]["obs"].shape[1] == 13 and any(not np.array_equal(m["acts"], m["executed_acts"]) for m in mem)


def test_expert_policy_drives_a_vector_env_to_its_goals():
    env = lfdnav.VecNavEnv(8)
    expert = lfdnav.expert_policy(env)
    obs, _ = env.reset(seed=2)
    outcomes = []
    for _ in range(300):
        actions, state = expert.predict(obs)
        assert state is None
        obs, rew, term, trunc, info = env.step(np.maximum(actions, 0))
        outcomes += list(info["outcome"][term | trunc])
    assert len(outcomes) > 8 and set(outcomes) == {lfdnav.OUTCOME_NAMES.index("success")}
    with pytest.raises(TypeError):
        lfdnav.expert_policy(object())


def test_gymnasium_sync_vector_env_runs_over_nav_env():
    env = gym.vector.SyncVectorEnv([lambda: lfdnav.NavEnv() for _ in range(3)])
    env.reset(seed=0)
    for s in range(40):  # random actions end episodes, so autoreset mixes reset and step infos
        obs, rew, term, trunc, info = env.step(scripted(s, 3))
    assert obs.shape == (3, 11) and info["executed_action"].dtype.kind == "i"


def test_feeding_back_the_expert_action_for_1000_steps():
    """The loop a DAgger user writes: step with ``info["expert_action"]``. An environment that
    has just ended reports −1 there; under NEXT_STEP autoreset its next action is ignored, so −1
    is accepted for it (and only for it)."""
    envs = lfdnav.VecNavEnv(16, seed=0)
    _, info = envs.reset(seed=0)
    ended = 0
    for _ in range(1000):
        actions = info["expert_action"]
        _, _, terminated, truncated, info = envs.step(actions)
        ended += int(np.sum(terminated | truncated))
    assert ended > 16, "every environment ran through several episodes"
    # A running environment refuses −1.
    envs.reset(seed=1)
    with pytest.raises(ValueError, match="-1"):
        envs.step(np.full(16, -1))

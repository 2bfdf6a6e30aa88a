"""lfdnav.to_minari and the family ids: datasets Minari loads, equal to lfdnav.rollouts step by
step, an environment recovered by id, and errors that leave nothing in Minari's folder."""
import os
import subprocess
import sys

import numpy as np
import pytest

minari = pytest.importorskip("minari")
gym = pytest.importorskip("gymnasium")

import lfdnav  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


@pytest.fixture
def datasets(tmp_path, monkeypatch):
    root = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    return root


def _files(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)


def _assert_equal(ep, t, meta, seed, route):
    assert np.array_equal(ep.observations, t["obs"])
    assert np.array_equal(ep.actions, t["acts"])
    assert np.array_equal(ep.rewards, t["rews"])
    assert bool(ep.terminations[-1]) == t["terminal"] and bool(ep.truncations[-1]) == (not t["terminal"])
    assert not ep.terminations[:-1].any() and not ep.truncations[:-1].any()
    assert np.array_equal(ep.infos["pose"], t["poses"])
    assert np.array_equal(ep.infos["expert_action"][:-1], t["expert_acts"])
    assert np.array_equal(ep.infos["executed_action"][1:], t["executed_acts"])
    assert lfdnav.OUTCOME_NAMES[ep.infos["outcome"][-1]] == t["outcome"]
    assert meta["seed"] == lfdnav._lfdnav.derive_seed(seed, route)
    assert int(meta["options"]["route"]) == route


def test_import_registers_the_family_ids():
    code = ("import sys, lfdnav, gymnasium as gym; "
            "print(sorted(k for k in gym.registry if k.startswith('lfdnav/'))); "
            "print('lfdnav.env' in sys.modules, 'minari' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == str(sorted(["lfdnav/Nav-v0", *lfdnav.ENV_IDS.values()]))
    assert {"lfdnav/Validation-v0", "lfdnav/Train-v0", "lfdnav/Rooms-v0", "lfdnav/Maze-v0", "lfdnav/Narrow-v0",
            "lfdnav/MovingAI-v0", "lfdnav/PaperStyle106-v0"} <= set(lfdnav.ENV_IDS.values())
    assert out[1] == "False False", "registration must not import the environments or Minari"
    env = gym.make("lfdnav/Validation-v0")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (11,) and len(env.unwrapped.mapset.routes) == 80
    assert env.spec.kwargs == {"family": "validation"}
    for family in ("rooms", "maze"):
        e = gym.make(lfdnav.ENV_IDS[family])
        assert len(e.unwrapped.mapset.routes) == 20, "lfdnav unseen's 10 maps × 2 routes"
        assert e.unwrapped.mapset.map_names[0] == f"{family}_01"
    vec = gym.make_vec("lfdnav/Maze-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert vec.unwrapped.family == "maze"


def test_import_without_gymnasium(tmp_path):
    blocker = tmp_path / "gymnasium"
    blocker.mkdir()
    (blocker / "__init__.py").write_text("raise ImportError('no gymnasium here')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path)] + sys.path))
    out = subprocess.run([sys.executable, "-c", "import lfdnav; print(len(lfdnav.family_maps('maze').routes))"],
                         capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "20"


def test_expert_dataset_equals_rollouts_and_recovers_its_environment(datasets):
    ds = lfdnav.to_minari("lfdnav/rooms/expert-v0", "expert", "rooms", episodes=25, seed=7,
                          sonar_sigma=0.1, slip=0.1, author_email="dev@example.invalid")
    assert ds.total_episodes == 25
    again = minari.load_dataset("lfdnav/rooms/expert-v0")
    md = again.storage.metadata
    assert md["lfdnav_version"] == lfdnav.__version__ and md["feature_names"] == list(lfdnav.FEATURE_NAMES)
    assert "d1" in md["description"] and md["author"] == {"lfdnav developers"}
    # No placeholder for what lfdnav does not know: a code permalink only when one is given.
    assert not md.get("code_permalink") and "example.invalid/lfdnav" not in str(md)
    for e in (again.recover_environment(), again.recover_environment(eval_env=True)):
        assert e.spec.id == "lfdnav/Rooms-v0"
        assert e.spec.kwargs == {"family": "rooms", "sonar_sigma": 0.1, "slip": 0.1}
    env = gym.make("lfdnav/Rooms-v0", sonar_sigma=0.1, slip=0.1)
    first = lfdnav.rollouts("expert", env, seed=7)
    second = lfdnav.rollouts("expert", env, seed=8)[:5]
    assert md["ref_max_score"] == pytest.approx(np.mean([t["rews"].sum() for t in first]))
    assert md["ref_min_score"] < md["ref_max_score"]
    assert len(first) == 20
    metas = list(again.storage.get_episode_metadata(range(25)))
    for k, t in enumerate(first + second):
        r, i = divmod(k, 20)
        _assert_equal(again[k], t, metas[k], 7 + r, i)
        assert metas[k]["seed"] == lfdnav._lfdnav.derive_seed(7 + r, i)
    # An episode's seed and options replay it in the recovered environment.
    rec = again.recover_environment()
    for k in (3, 21):
        ep, m = again[k], metas[k]
        obs, _ = rec.reset(seed=int(m["seed"]), options={"route": int(m["options"]["route"])})
        seen = [obs]
        for a in ep.actions:
            obs, *_ = rec.step(a)
            seen.append(obs)
        assert np.array_equal(np.array(seen), ep.observations)
    assert _files(datasets) == sorted(["lfdnav/namespace_metadata.json", "lfdnav/rooms/namespace_metadata.json",
                                       "lfdnav/rooms/expert-v0/data/main_data.hdf5",
                                       "lfdnav/rooms/expert-v0/data/metadata.json"])


def test_model_dataset_and_bc_round_trip(datasets):
    X, y = lfdnav.demos(lfdnav.family_maps("maze"))
    rf = lfdnav.RandomForestClassifier(n_estimators=5, random_state=0).fit(X, y)
    ds = lfdnav.to_minari("maze-rf-v0", rf, "lfdnav/Maze-v0", episodes=6, seed=1)
    trajs = lfdnav.rollouts(rf, gym.make("lfdnav/Maze-v0"), seed=1)[:6]
    metas = list(ds.storage.get_episode_metadata(range(6)))
    for k, t in enumerate(trajs):
        _assert_equal(ds[k], t, metas[k], 1, k)
    assert ds.storage.metadata["policy"].startswith("model RandomForestClassifier")
    random = lfdnav.to_minari("maze-random-v0", "random", "maze", episodes=3, seed=2)
    assert [ep.rewards.sum() for ep in random] == pytest.approx(
        [t["rews"].sum() for t in lfdnav.rollouts(lfdnav.random_policy(2), lfdnav.family_maps("maze").with_route_list(
            lfdnav.family_maps("maze").routes[:3]), seed=2, detect_loops=False)])


def test_a_model_file_s_dataset_is_on_its_recorded_feature_set(datasets, tmp_path):
    X, y = lfdnav.demos(lfdnav.family_maps("rooms"), teacher="replan", features="full")
    lfdnav.RandomForestClassifier(n_estimators=3, random_state=0).fit(X, y).save(str(tmp_path / "m.json"))
    model = lfdnav.load_model(str(tmp_path / "m.json"))
    assert (model.features, model.sonar_range) == ("full", 10.0)
    # A features= that contradicts the file is refused; without one, the file's set is used.
    with pytest.raises(ValueError, match="policy takes 38 features but the environment's features='paper' has 11"):
        lfdnav.to_minari("lfdnav/rooms/m-v0", model, "rooms", episodes=2, features="paper")
    assert not _files(datasets)
    # Two sets of one width, and a file that does not say which: refused, not guessed.
    Xs, ys = lfdnav.demos(lfdnav.family_maps("rooms"), features="sensed")
    lfdnav.RandomForestClassifier(n_estimators=3, random_state=0).fit(Xs, ys).save(str(tmp_path / "s.json"))
    with pytest.raises(ValueError, match="takes 19 features, as the sensed and frontier feature sets do"):
        lfdnav.to_minari("lfdnav/rooms/s-v0", lfdnav.load_model(str(tmp_path / "s.json")), "rooms", episodes=2,
                         features="frontier")
    assert not _files(datasets)
    ds = lfdnav.to_minari("lfdnav/rooms/m-v0", model, "rooms", episodes=3, seed=4)
    assert ds.storage.metadata["feature_names"] == list(lfdnav._lfdnav.feature_names("full"))
    env = ds.recover_environment()
    assert env.observation_space.shape == (38,) and env.unwrapped.features == "full"
    trajs = lfdnav.rollouts(model, lfdnav.family_maps("rooms"), seed=4, features="full", detect_loops=False)[:3]
    metas = list(ds.storage.get_episode_metadata(range(3)))
    for k, t in enumerate(trajs):
        _assert_equal(ds[k], t, metas[k], 4, k)


def test_overwrite(datasets):
    lfdnav.to_minari("lfdnav/validation/expert-v0", episodes=2)
    before = _files(datasets)
    with pytest.raises(ValueError, match="already exists.*overwrite=True"):
        lfdnav.to_minari("lfdnav/validation/expert-v0", episodes=3)
    assert _files(datasets) == before
    ds = lfdnav.to_minari("lfdnav/validation/expert-v0", episodes=3, overwrite=True)
    assert ds.total_episodes == 3 and _files(datasets) == before


@pytest.mark.parametrize("kwargs, error, match", [
    ({"maps": "forest"}, ValueError, "maps must be one of validation, train, rooms, maze, narrow, movingai, paper53"),
    ({"policy": "teacher"}, ValueError, "policy must be 'expert', 'replan', 'bug2', 'random'"),
    ({"policy": 3}, TypeError, "policy must be"),
    ({"episodes": 0}, ValueError, "episodes must be at least 1"),
    ({"episodes": 1.5}, TypeError, "episodes must be an integer"),
    ({"features": "memory", "policy": "RF"}, ValueError, "policy takes 11 features .* has 13"),
    ({"sonar_range": 5, "policy": "RF"}, ValueError, "sonar_range.*5.*sonar range 10|sonar_range=10.*sonar_range=5"),
    ({"dataset_id": "no version"}, ValueError, "is not a Minari id"),
    ({"slip": 2.0}, ValueError, "slip"),
])
def test_bad_input_writes_nothing(datasets, kwargs, error, match):
    kwargs = dict(kwargs)
    if kwargs.get("policy") == "RF":
        X, y = lfdnav.demos(lfdnav.family_maps("rooms"))
        kwargs["policy"] = lfdnav.RandomForestClassifier(n_estimators=3, random_state=0).fit(X, y)
    dataset_id = kwargs.pop("dataset_id", "lfdnav/bad/x-v0")
    with pytest.raises(error, match=match):
        lfdnav.to_minari(dataset_id, **{"episodes": 2, **kwargs})
    assert not [f for f in _files(datasets) if f]


def test_failing_policy_leaves_nothing(datasets):
    calls = []

    def flaky(X):
        calls.append(len(X))
        if len(calls) > 3:
            raise RuntimeError("policy broke")
        return np.zeros(len(X), dtype=np.int64)

    with pytest.raises(RuntimeError, match="policy broke"):
        lfdnav.to_minari("lfdnav/bad/flaky-v0", flaky, "rooms", episodes=2)  # action 0 lasts 14 steps there
    assert _files(datasets) == []


def test_minari_missing(datasets, monkeypatch):
    monkeypatch.setitem(sys.modules, "minari", None)
    with pytest.raises(ImportError, match=r"lfdnav\[minari\]"):
        lfdnav.to_minari("lfdnav/x-v0", episodes=1)
    assert _files(datasets) == []


def test_the_replanner_s_dataset_equals_its_rollouts(datasets):
    ds = lfdnav.to_minari("lfdnav/validation/replan-v0", "replan", "validation", episodes=4, seed=0)
    runs = lfdnav.rollouts("replan", lfdnav.validation_maps(), seed=0)[:4]
    assert ds.storage.metadata["policy"].startswith("replan")
    for ep, r in zip(ds.iterate_episodes(), runs):
        np.testing.assert_array_equal(ep.actions, r["acts"])
        np.testing.assert_array_equal(ep.observations, r["obs"])


@pytest.mark.parametrize("family", ["narrow", "paper106"])
def test_datasets_of_the_new_families_equal_their_rollouts(datasets, family):
    env_id = lfdnav.ENV_IDS[family]
    ds = lfdnav.to_minari(f"lfdnav/{family}/expert-v0", "expert", family, episodes=3, seed=0)
    assert ds.total_episodes == 3
    md = ds.storage.metadata
    assert md["family"] == family and ds.recover_environment().spec.id == env_id
    runs = lfdnav.rollouts("expert", gym.make(env_id), seed=0)
    assert md["ref_max_score"] == pytest.approx(np.mean([t["rews"].sum() for t in runs]))
    metas = list(ds.storage.get_episode_metadata(range(3)))
    for k in range(3):
        _assert_equal(ds[k], runs[k], metas[k], 0, k)

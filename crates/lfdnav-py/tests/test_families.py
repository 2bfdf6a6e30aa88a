"""The map families' ids: one per family the facade defines, each making an environment whose maps
and routes are the facade's family set (``lfdnav::families``, the sets ``lfdnav unseen`` and
``lfdnav regimes`` measure), and refusing unknown names."""
import numpy as np
import pytest

import lfdnav
from lfdnav import _lfdnav

gym = pytest.importorskip("gymnasium")

FAMILIES = list(lfdnav.ENV_IDS)


def test_every_family_has_an_id_a_description_and_the_documented_names():
    assert FAMILIES == ["validation", "train", "rooms", "maze", "narrow", "movingai", "paper53", "paper106",
                        "paper212", "paper424"]
    assert lfdnav.ENV_IDS["movingai"] == "lfdnav/MovingAI-v0"
    assert lfdnav.ENV_IDS["paper212"] == "lfdnav/PaperStyle212-v0"
    assert list(lfdnav.FAMILY_DESCRIPTIONS) == FAMILIES
    assert lfdnav.family_names() == tuple(FAMILIES)
    assert "10 generated rooms maps" in lfdnav.FAMILY_DESCRIPTIONS["rooms"]


# paper424 is paper212's generator at twice the side (a minute to build twice): its id is checked
# without building it, below.
@pytest.mark.parametrize("family", [f for f in FAMILIES if f != "paper424"])
def test_each_id_makes_the_facade_s_family_and_steps(family):
    env = gym.make(lfdnav.ENV_IDS[family])
    assert env.spec.kwargs == {"family": family}
    got = env.unwrapped.mapset
    want = _lfdnav.family_map_set(family)
    assert got.map_names == want.map_names and got.routes == want.routes
    for name in {got.map_names[0], got.map_names[-1]}:
        assert np.array_equal(got.map(name).to_numpy(), want.map(name).to_numpy())
    obs, info = env.reset(seed=0, options={"route": len(got.routes) - 1})
    assert obs.shape == env.observation_space.shape and env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(int(info["expert_action"]))
    assert env.observation_space.contains(obs) and np.isfinite(reward)


def test_the_largest_family_s_id_names_it_unbuilt():
    spec = gym.spec(lfdnav.ENV_IDS["paper424"])
    assert spec.kwargs == {"family": "paper424"} and spec.id == "lfdnav/PaperStyle424-v0"
    assert "424" in lfdnav.FAMILY_DESCRIPTIONS["paper424"]


def test_the_families_have_unseen_s_and_regimes_s_counts():
    counts = {f: (len(lfdnav.family_maps(f).map_names), len(lfdnav.family_maps(f))) for f in
              ("validation", "rooms", "maze", "narrow", "paper53", "paper106")}
    assert counts == {"validation": (40, 80), "rooms": (10, 20), "maze": (10, 20), "narrow": (10, 20),
                      "paper53": (30, 60), "paper106": (30, 60)}
    movingai = lfdnav.family_maps("movingai")
    assert len(movingai) == 12 * len(movingai.map_names)
    assert lfdnav.family_maps("lfdnav/Narrow-v0") is lfdnav.family_maps("narrow")


def test_vector_envs_take_the_new_families():
    vec = gym.make_vec("lfdnav/Narrow-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert vec.unwrapped.family == "narrow"
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (2, 11)
    assert lfdnav.VecNavEnv(2, family="movingai").family == "movingai"


@pytest.mark.parametrize("make, argument", [
    (lambda: lfdnav.NavEnv(family="forest"), "family"),
    (lambda: lfdnav.VecNavEnv(2, family="paper64"), "family"),
    (lambda: lfdnav.family_maps("lfdnav/Forest-v0"), "family"),
    (lambda: lfdnav.to_minari("lfdnav/x/expert-v0", maps="forest", episodes=1), "maps"),
])
def test_an_unknown_family_is_a_value_error_naming_the_argument(make, argument):
    with pytest.raises(ValueError, match=f"^{argument} must be one of validation, train, rooms, maze, narrow"):
        make()


def test_the_native_function_names_the_setting():
    with pytest.raises(ValueError, match="^family `forest` is not a map family"):
        _lfdnav.family_map_set("forest")
    with pytest.raises(ValueError, match="^family `paper8`"):
        _lfdnav.family_map_set("paper8")

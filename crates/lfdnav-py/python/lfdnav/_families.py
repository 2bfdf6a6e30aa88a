"""Map families and their Gymnasium ids.

A *family* is a named map set that :class:`lfdnav.NavEnv` (``family=...``) and
:class:`lfdnav.VecNavEnv` build by name, so that an environment is a JSON-serialisable
Gymnasium spec (``gymnasium.make("lfdnav/Validation-v0")``) — what a Minari dataset records as its
environment and evaluation environment.

* ``validation`` (``lfdnav/Validation-v0``): the shipped validation set, 40 maps × 2 routes.
* ``train`` (``lfdnav/Train-v0``): the shipped training set, 600 maps × 20 routes.
* ``rooms`` (``lfdnav/Rooms-v0``), ``maze`` (``lfdnav/Maze-v0``): :data:`GENERATED_MAPS` maps
  ``lfdnav.Map.generate(category, seed=i)`` for ``i`` in ``0..GENERATED_MAPS`` (rooms joined by
  doorways; corridor mazes), each with the two validation routes ``(2, 2) → (48, 48)`` and
  ``(49, 2) → (3, 50)``, whose ends the generator keeps clear and connected. (These are not the
  random routes ``lfdnav unseen`` draws on its own generated maps.)

There is no ``narrow`` family: the narrow-map generator (``lfdnav_core::narrow``) is not exposed
to Python. Every family uses the environment's step limit rule (``max_steps=None``: 4× the optimal
number of steps of the route, at least 64), so the specs set no ``max_episode_steps``.
"""
from __future__ import annotations

import functools
from typing import Dict, Tuple

from . import _lfdnav

#: Maps per generated family (``rooms``, ``maze``).
GENERATED_MAPS = 20

#: The two validation routes, start → goal; the generator keeps their ends clear.
GENERATED_ROUTES: Tuple[Tuple[Tuple[int, int], Tuple[int, int]], ...] = (((2, 2), (48, 48)), ((49, 2), (3, 50)))

#: Family name → Gymnasium id.
ENV_IDS: Dict[str, str] = {
    "validation": "lfdnav/Validation-v0",
    "train": "lfdnav/Train-v0",
    "rooms": "lfdnav/Rooms-v0",
    "maze": "lfdnav/Maze-v0",
}

#: The id of the plain environment (maps given as arguments; default the validation set).
NAV_ID = "lfdnav/Nav-v0"


def family_names() -> Tuple[str, ...]:
    """The names of the map families, in the order of :data:`ENV_IDS`."""
    return tuple(ENV_IDS)


def check_family(family: str, argument: str = "family") -> str:
    """``family`` if it names a family (or is the id of one), else a ``ValueError`` naming
    ``argument``; returns the family's name."""
    if isinstance(family, str):
        if family in ENV_IDS:
            return family
        for name, env_id in ENV_IDS.items():
            if family == env_id:
                return name
    raise ValueError(f"{argument} must be one of {', '.join(ENV_IDS)} (or their ids "
                     f"{', '.join(ENV_IDS.values())}), not {family!r}")


@functools.lru_cache(maxsize=None)
def family_maps(family: str) -> "_lfdnav.MapSet":
    """The map set of ``family`` (see the module docs), built once per process."""
    name = check_family(family)
    if name == "validation":
        from ._maps import _validation

        return _validation()
    if name == "train":
        return _lfdnav.training_maps()
    maps = []
    routes = []
    for i in range(GENERATED_MAPS):
        map_name = f"{name}_{i:02d}"
        maps.append((map_name, _lfdnav.Map.generate(name, seed=i)))
        routes += [(map_name, s, g) for s, g in GENERATED_ROUTES]
    return _lfdnav.MapSet.from_maps(maps, routes)


def register_envs() -> bool:
    """Registers ``lfdnav/Nav-v0`` and one id per family with Gymnasium (if it is installed;
    only its registry is imported, and no map is built). Returns whether Gymnasium was found.
    Ids already registered are left alone."""
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:
        return False
    if NAV_ID not in registry:
        register(id=NAV_ID, entry_point="lfdnav.env:NavEnv", vector_entry_point="lfdnav.vec_env:VecNavEnv")
    for name, env_id in ENV_IDS.items():
        if env_id not in registry:
            register(id=env_id, entry_point="lfdnav.env:NavEnv", vector_entry_point="lfdnav.vec_env:VecNavEnv",
                     kwargs={"family": name})
    return True

"""Map families and their Gymnasium ids.

A *family* is a named map set that :class:`lfdnav.NavEnv` (``family=...``) and
:class:`lfdnav.VecNavEnv` build by name, so that an environment is a JSON-serialisable
Gymnasium spec (``gymnasium.make("lfdnav/Rooms-v0")``) — what a Minari dataset records as its
environment and evaluation environment. Every family is defined once, in the Rust facade
(``lfdnav::families``), with the settings of ``lfdnav unseen`` and ``lfdnav regimes`` (10 maps a
family or tier, 2 random routes a generated map, 12 queries a MovingAI map, seed 0, the point
robot): an id's maps and routes are exactly those the commands measure for that family.

* ``validation`` (``lfdnav/Validation-v0``): the shipped validation set, 40 maps × the paper's 2
  routes.
* ``train`` (``lfdnav/Train-v0``): the shipped training set, 600 maps × 20 random routes.
* ``rooms`` (``lfdnav/Rooms-v0``), ``maze`` (``lfdnav/Maze-v0``), ``narrow``
  (``lfdnav/Narrow-v0``): 10 generated 53×53 maps (rooms joined by doorways; corridor mazes;
  one-cell gaps and corridors), ``rooms_01`` ..., each with 2 random routes (start and goal at
  least 30 cells apart): ``lfdnav unseen``'s rooms and maze families, ``lfdnav regimes``'s narrow
  family.
* ``movingai`` (``lfdnav/MovingAI-v0``): the MovingAI benchmark maps shipped with lfdnav, 12
  scenario queries each (taken evenly across its ``.scen`` files), as ``lfdnav unseen`` drives
  them.
* ``paper53``, ``paper106``, ``paper212``, ``paper424`` (``lfdnav/PaperStyle53-v0`` ...): 30
  paper-style maps at N×N (10 easy, 10 medium, 10 hard; obstacle counts scaled by the area),
  each with the paper's 2 routes scaled to the side: the ``paper`` rows of ``lfdnav regimes`` at
  its default sizes. (``paper53`` is not the validation set: other maps of the same style.)

:data:`FAMILY_DESCRIPTIONS` says the same per family, from the Rust definitions. Every family uses
the environment's step limit rule (``max_steps=None``: 4× the optimal number of steps of the
route, at least 64), so the specs set no ``max_episode_steps``. A family's set is built on first
use (the largest paper-style sizes take the generator a while) and kept for the process.
"""
from __future__ import annotations

import functools
from typing import Dict, Tuple

from . import _lfdnav

_CATALOG = tuple(_lfdnav.family_catalog())

#: Family name → Gymnasium id.
ENV_IDS: Dict[str, str] = {name: env_id for name, env_id, _ in _CATALOG}

#: Family name → what its map set holds (maps and routes), from the Rust definitions.
FAMILY_DESCRIPTIONS: Dict[str, str] = {name: text for name, _, text in _CATALOG}

#: The id under which ``gymnasium.make`` finds the plain environment (maps given as arguments;
#: default the validation set): ``import lfdnav`` registers it, and one id per map family,
#: :data:`ENV_IDS`.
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


def family_maps(family: str) -> "_lfdnav.MapSet":
    """The map set of ``family`` (a name or id of :data:`ENV_IDS`; see the module docs), built
    once per process by ``lfdnav._lfdnav.family_map_set`` (a name and its id give the same
    object)."""
    return _family_set(check_family(family))


@functools.lru_cache(maxsize=None)
def _family_set(name: str) -> "_lfdnav.MapSet":
    if name == "validation":
        from ._maps import _validation

        return _validation()  # the same set, shared with the default maps of NavEnv and evaluate
    return _lfdnav.family_map_set(name)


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

"""``NavEnv``: the navigation task as a Gymnasium environment (needs ``pip install lfdnav[gym]``).

Every step goes through the core crate's own episode stepper (``lfdnav_core::episode::Episode``,
the one ``lfdnav.evaluate`` and ``lfdnav eval`` run), so an episode here follows exactly their
rules: actuation slip, collisions, the goal, loop detection, the step limit and sonar noise.

Observation (float32 ``Box``): with ``features="paper"`` (the default) the paper's 11 numbers
``d1..d8, gr, dg, dr``; with ``features="memory"`` those and ``prev, visits`` — the action chosen
at the previous step (8 at the first) and the earlier visits of the current cell — 13 numbers;
with ``"tremaux"``, ``"sensed"``, ``"frontier"``, ``"stall"`` or ``"full"`` the paper's 11 and that
set's memory columns (21, 19, 19, 12 and 38 numbers; docs/experiments.md §5) — as
``lfdnav_core::memory::FeatureSet`` fills them (``env.feature_names`` lists the columns). Action:
one of the 8 actions (``Discrete(8)``, paper order, :data:`lfdnav.ACTION_NAMES`).

Sensors and actuators: ``sonar_range`` is the sonar range R in cells (default 10; a model must run
with the range it was trained on), ``sonar_sigma`` the Gaussian sonar noise σ as a fraction of R
(in [0, 1], default 0), ``sonar_noise`` the sonar noise model (a preset, ``clean`` (the default),
``indoor`` or ``harsh``, or ``key=value`` pairs of the beam model, docs/sonar-noise.md; a bad one
is a ``ValueError`` naming ``sonar_noise``; ``sonar_sigma`` is the shorthand of its
``hit_sigma``, give one), ``slip`` the probability (in [0, 1], default 0) that the executed action is
a neighbour (±45°) of the chosen one. ``reset(seed=s)`` seeds the noise and slip streams with
``s`` (see the episode stream below), so the same seed and actions give the same episode.

An episode drives one route: ``reset`` picks a random route of the map set (or
``options={"route": i}``). The episodes of an environment form a seeded stream
(the ``lfdnav`` crate's ``sim::RouteStream``): ``reset(seed=s)`` starts the stream of seed ``s``
— its first episode has sonar noise and slip seeded by ``s`` itself —, and each ``reset()`` without
a seed takes the stream's next episode, so a ``NavEnv`` seeded ``s`` runs the episodes of
environment 0 of a :class:`lfdnav.VecNavEnv` seeded ``s``. It ends (``terminated``) on entering the goal or on a collision, and is
``truncated`` at ``max_steps`` (default 4× the optimal number of steps, at least 64) or, with
``detect_loops=True``, when the robot reaches a (cell, heading) for the second time. Loop
detection is off by default because the environment cannot know whether the agent is a
deterministic function of what it sees (only then does a repeated pose mean it cycles forever);
it applies only with noise-free sonars and no slip, as in ``lfdnav.evaluate``.

Reward: +10 on reaching the goal, −10 on a collision, otherwise the progress along the expert's
cost-to-go (cells) minus 0.01 per step. ``info`` holds ``expert_action`` (the A* expert's action at
the new pose, −1 at the goal), ``executed_action`` (the action the wheels executed, −1 after
``reset``: an integer always, so Gymnasium's ``SyncVectorEnv`` can stack it), ``pose`` ``(x, y, heading)``, ``goal``, ``map``, ``route``, ``steps``, ``max_steps``,
``path_length``, ``optimal_length`` and ``outcome`` (``None`` while running, else one of
:data:`OUTCOME_NAMES`: ``"success"``, ``"collision"``, ``"loop"`` or ``"step_limit"``).
"""
from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover
    raise ImportError("lfdnav.NavEnv needs gymnasium: pip install 'lfdnav[gym]'") from e

from . import _lfdnav
from ._api import _ENV_DEFAULTS, _env_settings
from ._families import check_family, family_maps, register_envs
from ._maps import as_mapset

#: How an episode can end, the values of ``info["outcome"]``.
OUTCOME_NAMES: Tuple[str, ...] = tuple(_lfdnav.OUTCOME_NAMES)

#: ``prev`` at the first step of an episode (no previous action): one past the last action index.
NO_PREVIOUS_ACTION = float(len(_lfdnav.ACTION_NAMES))


def _action_index(action: Any) -> int:
    """``action`` as an action index: an integer (Python or numpy, or a 0-d integer array) in
    0..7; anything else (a float such as ``2.5``, a bool, a string) is refused."""
    a = np.asarray(action)
    if a.shape != () or a.dtype.kind not in "iu":
        raise TypeError(f"an action is an integer in 0..7, not {action!r}")
    a = int(a)
    if not 0 <= a < len(_lfdnav.ACTION_NAMES):
        raise ValueError(f"action {a} is not in 0..7")
    return a


class NavEnv(gym.Env):
    """A Gymnasium environment over the routes of a map set (default: the embedded validation set),
    or of the map family ``family`` (a name of :data:`lfdnav.ENV_IDS`: ``"validation"``,
    ``"train"``, ``"rooms"``, ``"maze"``, ``"narrow"``, ``"movingai"``, ``"paper53"`` ...
    ``"paper424"``; see :func:`lfdnav.family_maps`; the ids ``lfdnav/Validation-v0``, ... make
    these)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, maps: Any = None, routes: Any = None,
                 max_steps: Optional[int] = _ENV_DEFAULTS["max_steps"],
                 render_mode: Optional[str] = None, *, sonar_range: Optional[float] = _ENV_DEFAULTS["sonar_range"],
                 sonar_sigma: float = _ENV_DEFAULTS["sonar_sigma"], slip: float = _ENV_DEFAULTS["slip"],
                 features: str = _ENV_DEFAULTS["features"], detect_loops: bool = _ENV_DEFAULTS["detect_loops"],
                 family: Optional[str] = None, sonar_noise: str = _ENV_DEFAULTS["sonar_noise"]) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        if max_steps is not None and int(max_steps) < 1:
            raise ValueError(f"max_steps must be at least 1, not {max_steps}")
        if family is not None:
            if maps is not None or routes is not None:
                raise ValueError("give either family or maps/routes, not both")
            self.family: Optional[str] = check_family(family)
            self.mapset = family_maps(self.family)
        else:
            self.family = None
            self.mapset = as_mapset(maps, routes)
        self._sim = _lfdnav.NavSim(self.mapset, _env_settings(max_steps, sonar_range, sonar_sigma, slip,
                                                              features, detect_loops, sonar_noise))
        self._seeded = False
        self.max_steps = None if max_steps is None else int(max_steps)
        self.render_mode = render_mode
        self.sonar_range = self._sim.sonar_range
        self.sonar_sigma = self._sim.sonar_sigma
        self.slip = self._sim.slip
        self.sonar_noise: str = self._sim.sonar_noise
        self.features = self._sim.features
        self.detect_loops = self._sim.detect_loops
        self.feature_names: Tuple[str, ...] = tuple(self._sim.feature_names)
        sizes = [self.mapset.map(n).shape for n in self.mapset.map_names]
        diagonal = max(math.hypot(h, w) for h, w in sizes)
        low = [0.0] * self._sim.n_features
        high = self._sim.observation_high(diagonal)
        self.observation_space = spaces.Box(low=np.array(low, dtype=np.float32),
                                            high=np.array(high, dtype=np.float32), dtype=np.float32)
        self.action_space = spaces.Discrete(len(_lfdnav.ACTION_NAMES))

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        route = int(options["route"]) if options and "route" in options else None
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(2**63))
        self._seeded = True
        return self._sim.reset(route, None if seed is None else int(seed))

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated, info = self._sim.step(_action_index(action))
        return obs, float(reward), bool(terminated), bool(truncated), info

    def expert_episode(self, route: int, seed: int = 0) -> Dict[str, Any]:
        """The core crate's own episode of the A* expert on ``route`` with this environment's
        sensors, slip and step limit, its noise and slip seeded by ``seed``: a dict with
        ``outcome``, ``steps``, ``path_length``, ``optimal_length`` and ``trajectory`` (poses
        ``(x, y, heading)``, the start first) — what ``reset(seed=seed, options={"route": route})``
        and stepping with ``info["expert_action"]`` reproduce."""
        return self._sim.expert_episode(int(route), int(seed))

    def expert_actions(self) -> np.ndarray:
        """The A* expert's action in the current state, as a one-entry int64 array (−1 at the
        goal): the interface :func:`lfdnav.expert_policy` shares with :class:`lfdnav.VecNavEnv`."""
        return np.array([self._sim.expert_action()], dtype=np.int64)

    def trajectory(self) -> list:
        """The poses ``(x, y, heading)`` of the current episode so far, the start first."""
        return self._sim.trajectory()

    def render(self) -> Optional[np.ndarray]:
        if self.render_mode == "rgb_array":
            return self._sim.render()
        return None


register_envs()

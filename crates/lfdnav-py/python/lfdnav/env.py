"""``NavEnv``: the navigation task as a Gymnasium environment (needs ``pip install lfdnav[gym]``).

Observation: the paper's 11 numbers ``d1..d8, gr, dg, dr`` (float32 ``Box``); action: one of the
8 actions (``Discrete(8)``, paper order, :data:`lfdnav.ACTION_NAMES`). An episode drives one
route: ``reset`` picks a random route of the map set (or ``options={"route": i}``); it ends
(``terminated``) on entering the goal or on a collision, and is ``truncated`` at ``max_steps``
(default 4× the optimal number of steps, at least 64).

Reward: +10 on reaching the goal, −10 on a collision, otherwise the progress along the expert's
cost-to-go (cells) minus 0.01 per step. ``info`` holds ``expert_action`` (the A* expert's action at
the new pose, −1 at the goal), ``pose`` ``(x, y, heading)``, ``map``, ``route``, ``steps``,
``path_length``, ``optimal_length`` and ``outcome`` (``None`` while running, else ``"success"``,
``"collision"`` or ``"step_limit"``).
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
from ._maps import as_mapset

#: Sonar range R of the default sensor model (cells).
SONAR_RANGE = 10.0


class NavEnv(gym.Env):
    """A Gymnasium environment over the routes of a map set (default: the embedded validation set)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, maps: Any = None, routes: Any = None, max_steps: Optional[int] = None,
                 render_mode: Optional[str] = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        if max_steps is not None and int(max_steps) < 1:
            raise ValueError(f"max_steps must be at least 1, not {max_steps}")
        self.mapset = as_mapset(maps, routes)
        self._sim = _lfdnav.NavSim(self.mapset)
        self.max_steps = None if max_steps is None else int(max_steps)
        self.render_mode = render_mode
        sizes = [self.mapset.map(n).shape for n in self.mapset.map_names]
        diagonal = max(math.hypot(h, w) for h, w in sizes)
        low = np.zeros(11, dtype=np.float32)
        high = np.array([SONAR_RANGE] * 8 + [7.0, 8.0, diagonal], dtype=np.float32)
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self.action_space = spaces.Discrete(8)

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        if options and "route" in options:
            route = int(options["route"])
        else:
            route = int(self.np_random.integers(self._sim.n_routes))
        obs, info = self._sim.reset(route, self.max_steps)
        return obs, info

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated, info = self._sim.step(int(action))
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self) -> Optional[np.ndarray]:
        if self.render_mode == "rgb_array":
            return self._sim.render()
        return None


#: The id under which ``gymnasium.make`` finds the environment (after ``import lfdnav.env``).
ENV_ID = "lfdnav/Nav-v0"
if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="lfdnav.env:NavEnv")

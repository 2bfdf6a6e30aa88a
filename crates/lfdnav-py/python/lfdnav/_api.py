"""Demonstrations and evaluation: thin wrappers over the native functions."""
from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _lfdnav
from ._maps import as_mapset

FEATURE_NAMES: Tuple[str, ...] = tuple(_lfdnav.FEATURE_NAMES)
ACTION_NAMES: Tuple[str, ...] = tuple(_lfdnav.ACTION_NAMES)
OUTCOME_NAMES: Tuple[str, ...] = tuple(_lfdnav.OUTCOME_NAMES)

#: The defaults of the settings every environment takes (``max_steps``, ``sonar_range``,
#: ``sonar_sigma``, ``slip``, ``features``, ``detect_loops``, ``sonar_noise``), read once from
#: their one definition in Rust (``lfdnav._lfdnav.env_defaults``); the keyword defaults of
#: :class:`lfdnav.NavEnv`, :class:`lfdnav.VecNavEnv`, :func:`rollouts` and ``to_minari``.
_ENV_DEFAULTS: Dict[str, Any] = dict(_lfdnav.env_defaults())


#: The demonstration options and their defaults (``restarts``, ``seed``, ``teacher``,
#: ``sonar_noise``, ``goal_sight``), read once from their one definition in Rust
#: (``lfdnav_core::demos::DemoOptions``, through ``lfdnav._lfdnav.demo_option_defaults``): the
#: keyword defaults of :func:`demos`.
_DEMO_DEFAULTS: Dict[str, Any] = dict(_lfdnav.demo_option_defaults())


def demos(maps: Any = None, routes: Any = None, *, sonar_range: Optional[float] = None,
          restarts: int = _DEMO_DEFAULTS["restarts"], seed: int = _DEMO_DEFAULTS["seed"],
          teacher: str = _DEMO_DEFAULTS["teacher"], features: str = "paper",
          sonar_noise: str = _DEMO_DEFAULTS["sonar_noise"], goal_sight: str = _DEMO_DEFAULTS["goal_sight"],
          return_meta: bool = False):
    """The teacher's demonstrations on every route of ``maps`` — the rows of ``lfdnav demos``
    for the same options (grouped by map, then route; within a route the teacher's own run, then
    the restarts, each by step).

    Options, with the command's defaults (the fields of ``lfdnav_core::demos::DemoOptions``):

    * ``sonar_range``: the sonar range R in cells (``--sonar-range``; default 10);
    * ``restarts``: extra teacher runs per route from random poses near its optimal path (``--restarts``);
    * ``seed``: seed of the restart poses (``--seed``);
    * ``teacher``: who drives and labels, ``"expert"`` (A* on the true map) or ``"replan"`` (A*
      replanning on the map the sonars have shown) (``--teacher``);
    * ``sonar_noise``: the noise of the sonars the runs are drawn with, a preset (``"clean"``,
      ``"indoor"``, ``"harsh"``) or ``key=value`` pairs (``--sonar-noise``); under noise the
      ``replan`` teacher is the belief replanner built for it, and the memory columns are read
      from a belief map;
    * ``goal_sight``: how DG is defined, ``"line"`` (the paper's line of sight on the true map)
      or ``"sonar"`` (from the readings alone, as :class:`Navigator` computes it) (``--goal-sight``).

    Returns ``(X, y)``: ``X`` float32 of shape ``(n, 11)`` with columns :data:`FEATURE_NAMES`
    (``d1..d8, gr, dg, dr``) — or, with another ``features`` set (``"memory"``, ``"tremaux"``,
    ``"sensed"``, ``"frontier"``, ``"stall"``, ``"full"``), followed by that set's memory columns —,
    ``y`` int64 labels, the teacher's action indices 0..7 (:data:`ACTION_NAMES`).
    With ``return_meta=True`` a third item: a dict with ``feature_names``, ``map_names`` and per-row
    ``map`` (index into ``map_names``), ``route`` (index among the map's routes) and ``step`` arrays.
    """
    ms = as_mapset(maps, routes)
    if not isinstance(sonar_noise, str):
        raise TypeError(f"sonar_noise must be the text of a noise model (e.g. 'indoor'), not {sonar_noise!r}")
    if not isinstance(goal_sight, str):
        raise TypeError(f"goal_sight must be 'line' or 'sonar', not {goal_sight!r}")
    options = {"restarts": int(restarts), "seed": int(seed), "teacher": str(teacher),
               "sonar_noise": sonar_noise, "goal_sight": goal_sight}
    X, y, m, r, s = _lfdnav.demos_arrays(ms, options, None if sonar_range is None else float(sonar_range),
                                         features)
    if not return_meta:
        return X, y
    names = list(_lfdnav.feature_names(features))
    meta = {"feature_names": names, "map_names": ms.map_names, "map": m, "route": r, "step": s}
    return X, y, meta


def _native_of(policy: Any):
    """The native model behind an lfdnav estimator (or None) and the action of each class."""
    if isinstance(policy, _lfdnav.NativeModel):
        return policy, None
    native = getattr(policy, "_native", None)
    if isinstance(native, _lfdnav.NativeModel):
        classes = np.asarray(policy.classes_)
        if classes.dtype.kind not in "iu" or classes.min() < 0 or classes.max() >= len(ACTION_NAMES):
            raise ValueError(f"the policy's classes {classes.tolist()} are not action indices 0..7")
        return native, [int(c) for c in classes]
    return None, None


def _env_settings(max_steps: Optional[int], sonar_range: Optional[float], sonar_sigma: float, slip: float,
                  features: str, detect_loops: bool,
                  sonar_noise: str = _ENV_DEFAULTS["sonar_noise"]) -> Dict[str, Any]:
    """The settings every environment takes, as the native simulators read them (every key).
    ``sonar_noise`` is the text of a noise model (a preset, ``clean``, ``indoor``, ``harsh``, or
    ``key=value`` pairs); the simulators refuse a bad one with a ``ValueError`` naming it."""
    if not isinstance(sonar_noise, str):
        raise TypeError(f"sonar_noise must be the text of a noise model (e.g. 'indoor'), not {sonar_noise!r}")
    return {"max_steps": None if max_steps is None else int(max_steps),
            "sonar_range": None if sonar_range is None else float(sonar_range),
            "sonar_sigma": float(sonar_sigma), "slip": float(slip), "features": str(features),
            "detect_loops": bool(detect_loops), "sonar_noise": sonar_noise}


def _labels(out: Any, n: int) -> np.ndarray:
    """``predict``'s output for ``n`` rows as int64 action indices, or a clear error: integers
    (or floats that are whole numbers), one per row, each in 0..7."""
    a = np.asarray(out)
    if a.ndim == 2 and a.shape[1] == 1:
        a = a[:, 0]
    if a.shape != (n,):
        raise ValueError(f"predict(X) returned shape {a.shape} for {n} rows; expected ({n},)")
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)) or not np.all(a == np.floor(a)):
            raise ValueError(f"predict(X) returned non-integer labels such as {a[a != np.floor(a)][:1]}: "
                             "expected action indices 0..7")
    elif a.dtype.kind not in "iu":
        raise TypeError(f"predict(X) returned {a.dtype} labels; expected integer action indices 0..7")
    a = a.astype(np.int64)
    bad = a[(a < 0) | (a >= len(ACTION_NAMES))]
    if bad.size:
        raise ValueError(f"predict(X) returned {int(bad[0])}, not an action index 0..7")
    return a


def _batch_predict(policy: Any):
    """A checked batch ``predict(X) -> int64 array`` of ``policy`` (an object with ``predict`` or a
    callable), or None."""
    predict = getattr(policy, "predict", None)
    if predict is None and callable(policy):
        predict = policy
    if predict is None or not callable(predict):
        return None
    return lambda X: _labels(predict(X), len(X))


def evaluate(policy: Any, maps: Any = None, routes: Any = None, *, seed: int = 0) -> Dict[str, Any]:
    """The paper's validation protocol: one episode per route of ``maps`` (default: the embedded
    validation set, 80 routes).

    ``policy`` is a fitted lfdnav estimator (run entirely in Rust, in parallel), or any object with
    ``predict(X)``, or a plain callable with that signature. Those are driven in lock-step: all
    episodes advance together, with one ``predict`` call per step on the ``(n, 11)`` float32 rows of
    the ``n`` episodes still running; it must return one integer action index 0..7 per row. The
    outcomes and paths equal those of driving the episodes one at a time. Loop detection applies,
    as for every policy of the paper's protocol (a second visit of a (cell, heading) ends the
    episode as a loop): it is right for a deterministic policy; for a stochastic one use
    :func:`rollouts` with ``detect_loops=False``.

    Returns the record ``lfdnav eval --json`` prints for each model, as a dict: ``name``,
    ``kind`` and ``members`` (the paper's name of a native model, ``"policy"``/``"python"`` for a
    Python one), ``tr`` (success rate, %), ``te_s`` (mean wall time of successful episodes, s; in
    lock-step an episode's share of each step it took part in), ``tp`` (mean path length of
    successful episodes, cells) — ``None`` without successes —, ``us_per_step`` (microseconds
    per step over all episodes), ``outcomes`` (counts: ``success``, ``collision``, ``loop``,
    ``step_limit``) and ``episodes``, one dict per episode (``map``, ``sx``, ``sy``, ``gx``,
    ``gy``, ``outcome``, ``steps``, ``length``, ``optimal_length``, ``time_s``).
    """
    ms = as_mapset(maps, routes)
    native, actions = _native_of(policy)
    if native is not None:
        return _lfdnav.evaluate_native(native, ms, actions, int(seed))
    predict = _batch_predict(policy)
    if predict is None:
        raise TypeError(f"policy must be an lfdnav estimator or have predict(X); got {type(policy).__name__}")
    return _lfdnav.evaluate_python(predict, ms, int(seed))


def rollouts(policy: Any = "expert", env_or_maps: Any = None, routes: Any = None, *, seed: int = 0,
             max_steps: Optional[int] = _ENV_DEFAULTS["max_steps"],
             sonar_range: Optional[float] = _ENV_DEFAULTS["sonar_range"],
             sonar_sigma: float = _ENV_DEFAULTS["sonar_sigma"], slip: float = _ENV_DEFAULTS["slip"],
             features: str = _ENV_DEFAULTS["features"], detect_loops: bool = True,
             sonar_noise: str = _ENV_DEFAULTS["sonar_noise"]) -> List[Dict[str, Any]]:
    """One episode per route, recorded in the layout of ``imitation``'s ``Trajectory``.

    ``policy``: ``"expert"`` (the A* expert), ``"replan"`` or ``"bug2"`` (the sensor-only
    baselines: A* replanning on the map the sonars have shown, Bug2), an lfdnav estimator (run in
    Rust), or any batch
    ``predict(X)`` / callable (driven in lock-step, one call per step on the running episodes).
    ``env_or_maps``: a :class:`lfdnav.NavEnv` or :class:`lfdnav.VecNavEnv` (its map set and
    settings are used, and the keyword settings here are ignored), or maps as for
    :func:`evaluate` (default: the embedded validation set). Episode ``i`` has sonar noise and slip
    seeded ``derive_seed(seed, i)``, as in :func:`evaluate`. ``sonar_noise`` is the sonar noise
    model (as :class:`lfdnav.NavEnv`'s); ``detect_loops`` is on by default here (the drivers of a
    batch of rollouts are deterministic), unlike the environments'.

    Returns a list of dicts, one per route in order: ``obs`` float32 ``(T + 1, n_features)``,
    ``acts`` int64 ``(T,)`` (the policy's actions), ``infos`` (``None``), ``terminal`` (the episode
    ended on the goal or a collision, not at the step limit or a loop), and beside them
    ``executed_acts`` (after slip), ``expert_acts`` (the expert's label of each state but the
    last, −1 where the goal is unreachable: what a DAgger trainer aggregates), ``rews``,
    ``poses`` ``(T + 1, 3)``, ``outcome``, ``map`` and ``route``.
    ``imitation.data.types.Trajectory(obs=r["obs"], acts=r["acts"], infos=None,
    terminal=r["terminal"])`` takes one as it is.
    """
    env = getattr(env_or_maps, "unwrapped", env_or_maps)
    if hasattr(env, "mapset") and hasattr(env, "sonar_sigma"):
        ms = env.mapset
        settings = _env_settings(env.max_steps, env.sonar_range, env.sonar_sigma, env.slip, env.features,
                                 env.detect_loops, env.sonar_noise)
    else:
        ms = as_mapset(env_or_maps, routes)
        settings = _env_settings(max_steps, sonar_range, sonar_sigma, slip, features, detect_loops, sonar_noise)
    if isinstance(policy, str):
        if policy not in ("expert", "replan", "bug2"):
            raise ValueError(f"policy must be 'expert', 'replan', 'bug2', an estimator or a predict callable, "
                             f"not {policy!r}")
        driver, actions = policy, None
    else:
        native, actions = _native_of(policy)
        driver = native if native is not None else _batch_predict(policy)
        if driver is None:
            raise TypeError(f"policy must be 'expert', an lfdnav estimator or have predict(X); "
                            f"got {type(policy).__name__}")
    return _lfdnav.rollouts_native(driver, ms, int(seed), settings, actions)


class ExpertPolicy:
    """The A* expert's actions for the current states of a :class:`lfdnav.VecNavEnv` (or a
    :class:`lfdnav.NavEnv`), read from the environments' true poses: ``policy(obs)`` and, in the
    Stable-Baselines3 style that ``imitation``'s DAgger trainers call, ``policy.predict(obs)``
    → ``(actions, None)``. ``obs`` is not read: the expert sees the map, not the sonars."""

    def __init__(self, env: Any) -> None:
        self.env = getattr(env, "unwrapped", env)
        if not hasattr(self.env, "expert_actions"):
            raise TypeError(f"expert_policy needs an lfdnav NavEnv or VecNavEnv, not {type(env).__name__}")

    def __call__(self, obs: Any = None) -> np.ndarray:
        return self.env.expert_actions()

    def predict(self, obs: Any = None, state: Any = None, episode_start: Any = None,
                deterministic: bool = True):
        return self(obs), None


def expert_policy(env: Any) -> ExpertPolicy:
    """The expert's batch policy for ``env`` (see :class:`ExpertPolicy`)."""
    return ExpertPolicy(env)

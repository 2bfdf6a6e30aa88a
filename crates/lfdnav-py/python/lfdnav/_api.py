"""Demonstrations and evaluation: thin wrappers over the native functions."""
from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import _lfdnav
from ._maps import as_mapset

FEATURE_NAMES: Tuple[str, ...] = tuple(_lfdnav.FEATURE_NAMES)
ACTION_NAMES: Tuple[str, ...] = tuple(_lfdnav.ACTION_NAMES)
OUTCOME_NAMES: Tuple[str, ...] = tuple(_lfdnav.OUTCOME_NAMES)


def demos(maps: Any = None, routes: Any = None, *, sonar_range: Optional[float] = None,
          restarts: int = 0, seed: int = 0,
          features: str = "paper", return_meta: bool = False):
    """The A* expert's demonstrations on every route of ``maps`` — the rows of ``lfdnav demos``
    for the same options (grouped by map, then route; within a route the expert's own run, then
    the restarts, each by step).

    Options, with the command's defaults (the fields of ``lfdnav_core::demos::DemoOptions``):

    * ``sonar_range``: the sonar range R in cells (``--sonar-range``; default 10);
    * ``restarts``: extra expert runs per route from random poses near its optimal path (``--restarts``);
    * ``seed``: seed of the restart poses (``--seed``).

    Returns ``(X, y)``: ``X`` float32 of shape ``(n, 11)`` with columns :data:`FEATURE_NAMES`
    (``d1..d8, gr, dg, dr``) — or ``(n, 13)`` with ``features="memory"``, followed by ``prev`` and
    ``visits``, the CSV's memory columns —, ``y`` int64 action indices 0..7 (:data:`ACTION_NAMES`).
    With ``return_meta=True`` a third item: a dict with ``feature_names``, ``map_names`` and per-row
    ``map`` (index into ``map_names``), ``route`` (index among the map's routes) and ``step`` arrays.
    """
    ms = as_mapset(maps, routes)
    options = {"restarts": int(restarts), "seed": int(seed)}
    X, y, m, r, s = _lfdnav.demos_arrays(ms, options, None if sonar_range is None else float(sonar_range),
                                         features)
    if not return_meta:
        return X, y
    names = list(FEATURE_NAMES) if features == "paper" else list(_lfdnav.MEMORY_FEATURE_NAMES)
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


def evaluate(policy: Any, maps: Any = None, routes: Any = None, *, seed: int = 0) -> Dict[str, Any]:
    """The paper's validation protocol: one episode per route of ``maps`` (default: the embedded
    validation set, 80 routes).

    ``policy`` is a fitted lfdnav estimator (run entirely in Rust, in parallel), or any object with
    ``predict(X)`` (X of shape ``(1, 11)``, float32; returns one action index 0..7 per row), or a
    plain callable with that signature (driven from Python, one call per step).

    Returns a dict: ``tr`` (success rate, %), ``te_s`` (mean wall time of successful episodes, s),
    ``tp`` (mean path length of successful episodes, cells) — ``None`` without successes —,
    ``episodes``, ``successes``, ``collisions``, ``loops``, ``step_limits`` and ``outcomes``, one
    dict per episode (``map``, ``start``, ``goal``, ``outcome``, ``steps``, ``path_length``,
    ``optimal_length``, ``wall_time_s``).
    """
    ms = as_mapset(maps, routes)
    native, actions = _native_of(policy)
    if native is not None:
        return _lfdnav.evaluate_native(native, ms, actions, int(seed))
    predict = getattr(policy, "predict", None)
    if predict is None and callable(policy):
        predict = policy
    if predict is None:
        raise TypeError(f"policy must be an lfdnav estimator or have predict(X); got {type(policy).__name__}")
    return _lfdnav.evaluate_python(predict, ms, int(seed))

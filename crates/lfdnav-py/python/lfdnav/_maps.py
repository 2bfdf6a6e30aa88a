"""Turning the ``maps`` / ``routes`` arguments of the public functions into a native MapSet."""
from __future__ import annotations

import functools
import os
from typing import Any

from . import _lfdnav


def as_mapset(maps: Any = None, routes: Any = None) -> "_lfdnav.MapSet":
    """A :class:`MapSet` from what the user gave.

    ``maps``: ``None`` (the embedded validation set), a :class:`MapSet`, a folder path (with a
    ``routes.csv``), a :class:`Map`, or a list of ``(name, Map)`` pairs.
    ``routes``: ``None`` (the set's own routes), a routes-file path (only with a folder), or a list
    of ``(map_name, (sx, sy), (gx, gy))`` — for a single :class:`Map`, ``((sx, sy), (gx, gy))``
    pairs are accepted too.
    """
    if maps is None:
        maps = _validation()
    if isinstance(maps, (str, os.PathLike)):
        if routes is None or isinstance(routes, (str, os.PathLike)):
            return _lfdnav.MapSet.load(os.fspath(maps), None if routes is None else os.fspath(routes))
        maps = _lfdnav.MapSet.load(os.fspath(maps))
    if isinstance(maps, _lfdnav.Map):
        if routes is None:
            raise ValueError("a single Map needs routes: [((sx, sy), (gx, gy)), ...]")
        pairs = [("map",) + tuple(r) if len(r) == 2 else tuple(r) for r in routes]
        return _lfdnav.MapSet.from_maps([("map", maps)], _route_list(pairs))
    if isinstance(maps, (list, tuple)):
        if routes is None:
            raise ValueError("a list of (name, Map) pairs needs routes: [(name, (sx, sy), (gx, gy)), ...]")
        return _lfdnav.MapSet.from_maps([(str(n), m) for n, m in maps], _route_list(routes))
    if not isinstance(maps, _lfdnav.MapSet):
        raise TypeError(
            f"maps must be a MapSet, a folder path, a Map or a list of (name, Map); not {type(maps).__name__}"
        )
    if routes is None:
        return maps
    if isinstance(routes, (str, os.PathLike)):
        raise TypeError("a routes file can only be given with a folder of maps (maps='path/to/folder')")
    return maps.with_route_list(_route_list(routes))


def _route_list(routes: Any) -> list:
    out = []
    for i, r in enumerate(routes):
        try:
            name, (sx, sy), (gx, gy) = r
        except (TypeError, ValueError):
            raise ValueError(f"route {i}: expected (map_name, (sx, sy), (gx, gy)), got {r!r}") from None
        out.append((str(name), (int(sx), int(sy)), (int(gx), int(gy))))
    return out


@functools.lru_cache(maxsize=1)
def _validation() -> "_lfdnav.MapSet":
    """The embedded validation set, parsed once; its worlds are then built once and reused."""
    return _lfdnav.validation_maps()

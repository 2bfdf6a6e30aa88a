"""The command's experiment protocols: ``reproduce`` (and ``reproduce_seeds``, several seeds with
a journal), ``dagger``, ``robustness``, ``unseen``.

Each takes the settings of its ``lfdnav`` subcommand as keyword arguments with the flags' names
(``--dagger-rounds`` → ``dagger_rounds``) and defaults, and returns what the command prints with
``--json`` as a dict, with the fitted models as estimators (:class:`lfdnav.LoadedModel`). The
settings go to the Rust library as JSON and are read there into the protocol's config struct:
an unknown keyword is a ``TypeError``, a value of the wrong type a ``TypeError``, a value out of
range a ``ValueError``, each naming the argument. The run releases the interpreter; Ctrl-C stops
it within a second (``tests/test_interrupt.py``).
"""
from __future__ import annotations

import inspect
import json
import logging
import math
import os
from typing import Any, Callable, Dict, Iterable, List, NamedTuple, Tuple, Union

from . import _lfdnav
from .estimators import LoadedModel


class ReproduceResult(NamedTuple):
    """What :func:`reproduce` returns."""

    results: Dict[str, Any]
    """``results.json`` (what ``lfdnav reproduce --json`` prints): ``seed``, ``episodes``,
    ``expert``, ``models`` (one record per model: ``name``, ``kind``, ``members``, ``tr``, ``te_s``,
    ``tp``, ``outcomes``, training metrics, ``fit_s``), ``dagger`` (when DAgger rows ran)."""
    models: Dict[str, LoadedModel]
    """The 26 fitted models keyed by spec (``rf``, ``xgb``, ``ada``, ``bag``, ``hard:rf+xgb``, ...),
    in the paper's order."""


class DaggerResult(NamedTuple):
    """What :func:`dagger` returns."""

    report: Dict[str, Any]
    """What ``lfdnav dagger --json`` prints (``dagger.json``): the settings and ``rounds``."""
    bc: LoadedModel
    """The behaviour-cloning model (round 0; ``bc.json``)."""
    model: LoadedModel
    """The final round's model (``model.json``)."""


def _json_value(value: Any) -> Any:
    """A setting JSON cannot write as it is: a path as its text, a numpy scalar or array as its
    value or list."""
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return tolist()
    raise TypeError(f"a setting of type {type(value).__name__} is not a number, string, list or path")


def _settings(kwargs: Dict[str, Any]) -> str:
    for name, value in kwargs.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value}")
    return json.dumps(kwargs, default=_json_value, allow_nan=False)


def _defaults(name: str) -> Dict[str, Any]:
    return json.loads(_lfdnav.protocol_defaults(name))


def _model(native: "_lfdnav.NativeModel") -> LoadedModel:
    return LoadedModel._wrap(native, None)


def _with_signature(name: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Gives the function the keyword-only signature of protocol ``name``, defaults from Rust."""

    def wrap(f: Callable[..., Any]) -> Callable[..., Any]:
        params = [inspect.Parameter(k, inspect.Parameter.KEYWORD_ONLY, default=v) for k, v in _defaults(name).items()]
        f.__signature__ = inspect.Signature(params, return_annotation=inspect.signature(f).return_annotation)  # type: ignore[attr-defined]
        return f

    return wrap


def parse_seeds(text: str) -> List[int]:
    """The seeds of a multi-seed run written as text, by the command's own rule (``--seeds``):
    ``"N"`` (seeds 0..N-1), ``"A..B"`` (B excluded) or ``"A..=B"``. A text that is none of these,
    or more seeds than a run takes, is a ``ValueError`` naming ``seeds``.

    >>> parse_seeds("3"), parse_seeds("5..=6")
    ([0, 1, 2], [5, 6])
    """
    return list(_lfdnav.parse_seeds_native(str(text)))


@_with_signature("reproduce")
def reproduce(**settings: Any) -> ReproduceResult:
    """The paper in one run, as ``lfdnav reproduce``: the expert's demonstrations on the training
    maps, the 26 models (4 base learners, 11 hard and 11 soft votes), their held-out metrics, 80
    validation episodes each, and (``dagger_rounds`` > 0) DAgger rows for each of ``dagger_models``
    (default ``["xgb", "vote"]``: XGB and the best behaviour-cloning vote).

    Keyword arguments: the command's flags — ``maps`` (a folder with ``train/`` and ``validation/``;
    ``None``: the shipped sets), ``seed``, ``sonar_range``, ``perturb``, ``rollouts``, ``restarts``,
    ``set`` (a list of ``"key=value"`` / ``"learner.key=value"``), ``class_weight``,
    ``test_fraction``, ``dagger_rounds``, ``dagger_models`` (a list of specs or ``"vote"``),
    ``dagger_beta``, ``dagger_fresh_maps``, ``robot_radius``
    (cells as a number or ``"2.5"``, metres as ``"0.105m"``; maps given with ``maps`` only) and
    ``unknown``; defaults as the command's (see ``inspect.signature(lfdnav.reproduce)``).

    Returns ``(results, models)``: the ``results.json`` dict and the fitted models keyed by spec.
    The same seed gives the command's records (``tests/test_protocols.py``).
    """
    text, models = _lfdnav.reproduce_native(_settings(settings))
    return ReproduceResult(json.loads(text), {spec: _model(m) for spec, m in models})


class SeedsSummary(NamedTuple):
    """What :func:`summarize` returns."""

    summary: Dict[str, Any]
    """``summary.json``: every model's TR, TE and TP over the seeds (``mean``, ``sd``, ``ci95``),
    TR pooled over the episodes (``tr_pooled``, Wilson interval), per tier, ``selected``."""
    csv: str
    """``summary.csv``: one line per model, set and tier."""


def summarize(results: List[Dict[str, Any]]) -> SeedsSummary:
    """The summary over seeds of :func:`reproduce` runs (their ``results`` dicts, one per seed, all
    of one setting), as ``lfdnav reproduce --seeds`` writes it. The runs may come from anywhere —
    one machine, or Ray tasks (``examples/ray_sweep.py``)."""
    if not isinstance(results, (list, tuple)) or not all(isinstance(r, dict) for r in results):
        raise TypeError("summarize() takes a list of reproduce() results dicts")
    text, csv = _lfdnav.summarize_native(json.dumps(list(results), allow_nan=False))
    return SeedsSummary(json.loads(text), csv)


class SeedsResult(NamedTuple):
    """What :func:`reproduce_seeds` returns."""

    summary: Dict[str, Any]
    """``summary.json``, as :attr:`SeedsSummary.summary`."""
    csv: str
    """``summary.csv``, as :attr:`SeedsSummary.csv`."""
    results: List[Dict[str, Any]]
    """Each seed's ``results.json`` dict (as :attr:`ReproduceResult.results`), in the order of
    ``seeds``: a reused seed's is the journal's record, unchanged."""
    reused: List[int]
    """The seeds taken from the journal of the interrupted run instead of run again."""


#: The logger of the progress lines of :func:`reproduce_seeds` (``seed 1 (2 of 3)``,
#: ``seed 0: reused from the journal``), at INFO.
LOG = logging.getLogger("lfdnav")


def _seed_list(seeds: Union[int, str, Iterable[int]], who: str = "reproduce_seeds") -> List[int]:
    """``seeds`` as a list: a count ``N`` or a text (``"N"``, ``"A..B"``, ``"A..=B"``) by the
    command's rule, or the seeds themselves (``who``: the function named in a ``TypeError``)."""
    if isinstance(seeds, bool):
        raise TypeError(f"{who}(): argument seeds: a count, a text such as '0..3', or a list of seeds")
    if isinstance(seeds, (int, str)):
        return parse_seeds(str(seeds))
    try:
        listed = list(seeds)
    except TypeError:
        raise TypeError(f"{who}(): argument seeds: a count, a text such as '0..3', or a list of seeds") from None
    for s in listed:
        if isinstance(s, bool) or not isinstance(s, int):
            raise TypeError(f"{who}(): argument seeds: {s!r} is not a seed (an integer)")
        if s < 0 or s >= 2**64:
            raise ValueError(f"seeds {s}: a seed is an integer from 0 to 2**64 - 1")
    return listed


def reproduce_seeds(seeds: Union[int, str, Iterable[int]], out: Union[str, "os.PathLike[str]"], *,
                    resume: bool = False, **settings: Any) -> SeedsResult:
    """:func:`reproduce` once per seed, as ``lfdnav reproduce --seeds S --out OUT [--resume]``
    (the same code): each seed's ``results.json``, tables, ``training.csv`` and ``timing.json`` in
    ``out/seed-S/``, the summary over the seeds in ``out/summary.json``, ``out/summary.csv``, the
    tables and ``out/results.md`` (the command's bytes, timings and figures aside), the folder
    staged and swapped in whole at the end.

    ``seeds``: a count ``N`` (seeds 0..N-1), a text ``"A..B"`` / ``"A..=B"``, or a list of seeds.
    The other keyword arguments are :func:`reproduce`'s settings (but ``seed``).

    Each finished seed is kept in a journal, ``.<name>.lfdnav-journal/`` beside ``out``, before
    the next starts, so a run that is killed or interrupted (Ctrl-C stops it within a second)
    keeps the seeds it finished; ``resume=True`` continues it, reusing those seeds instead of
    running them again; the journal of a killed ``lfdnav reproduce --seeds`` is continued too,
    and the command continues this one's. A journal of other settings is refused with a ``ValueError`` naming the
    setting that differs; a run without ``resume`` over an existing journal, or ``resume`` without
    one, is a ``ValueError`` naming ``resume``. Progress lines go to the ``lfdnav`` logger at INFO.

    Returns ``(summary, csv, results, reused)`` (:class:`SeedsResult`). No fitted models: one run
    per seed would hold 26 each; :func:`reproduce` returns one seed's.
    """
    if not isinstance(resume, bool):
        raise TypeError(f"reproduce_seeds(): argument resume: True or False, got {type(resume).__name__}")
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"reproduce_seeds(): argument out: a path, got {type(out).__name__}")
    summary, csv, results, reused = _lfdnav.reproduce_seeds_native(
        _seed_list(seeds), os.fspath(out), resume, _settings(settings), LOG.info)
    return SeedsResult(json.loads(summary), csv, [json.loads(r) for r in results], list(reused))


def _seeds_of(name: str, returns: Any, own: Tuple[inspect.Parameter, ...] = ()) -> inspect.Signature:
    """The signature of ``<name>_seeds``: ``seeds`` and ``own``, then protocol ``name``'s settings
    but ``seed``."""
    P = inspect.Parameter
    rest = [P(k, P.KEYWORD_ONLY, default=v) for k, v in _defaults(name).items() if k not in ("seed", "seeds")]
    return inspect.Signature([P("seeds", P.POSITIONAL_OR_KEYWORD), *own] + rest, return_annotation=returns)


reproduce_seeds.__signature__ = _seeds_of(  # type: ignore[attr-defined]
    "reproduce", SeedsResult,
    (inspect.Parameter("out", inspect.Parameter.POSITIONAL_OR_KEYWORD),
     inspect.Parameter("resume", inspect.Parameter.KEYWORD_ONLY, default=False)))


@_with_signature("dagger")
def dagger(**settings: Any) -> DaggerResult:
    """Behaviour cloning, then DAgger rounds, validated on the validation maps after each, as
    ``lfdnav dagger``.

    Keyword arguments: the command's flags — ``model`` (a spec: ``rf``, ``xgb``, ``ada``, ``bag``,
    ``soft:rf+xgb``, ...), ``iterations``, ``beta_schedule``, ``set``, ``rollout_slip``,
    ``rollout_sigma``, ``fresh_maps``, ``fresh_routes``, ``fresh_narrow``, ``features``, ``maps``,
    ``sonar_range``, ``robot_radius`` (as for :func:`reproduce`; needs ``fresh_maps=0``),
    ``unknown``, ``seed``.

    Returns ``(report, bc, model)``: the ``--json`` report dict, the round-0 and the final model.
    """
    text, bc, model = _lfdnav.dagger_native(_settings(settings))
    return DaggerResult(json.loads(text), _model(bc), _model(model))


@_with_signature("robustness")
def robustness(**settings: Any) -> Dict[str, Any]:
    """TR of the behaviour-cloning and the DAgger model on the validation routes under sonar noise
    (``sigmas``, no slip) and actuation slip (``slips``, no noise), as ``lfdnav robustness``.

    Keyword arguments: the command's flags — ``models`` (a folder written by ``lfdnav dagger --out``
    or ``None`` to train), ``sigmas``, ``slips`` (lists), ``repeats``, and flat, as the command takes
    them, the training settings of :func:`dagger` (``iterations``, ``maps``, ``seed``, ...).

    Returns the report: ``seed``, ``sonar_range``, ``routes`` (validation routes per repeat) and
    ``points`` (``model``, ``sweep``, ``sigma``, ``slip``, ``episodes``, ``tr``, outcome counts).
    """
    return json.loads(_lfdnav.robustness_native(_settings(settings)))


def robustness_seeds(seeds: Union[int, str, Iterable[int]], **settings: Any) -> Dict[str, Any]:
    """:func:`robustness` once per seed, as ``lfdnav robustness --seeds S``: seed ``S`` with its
    own noise and slip, and, when ``models`` holds ``seed-S/`` folders, the models of
    ``models/seed-S`` (a folder holding some seeds' folders but not this one's is a
    ``ValueError`` naming ``models``; no ``models``: trained once per seed).

    ``seeds``: a count ``N`` (seeds 0..N-1), a text ``"A..B"`` / ``"A..=B"``, or a list of seeds.
    The other keyword arguments are :func:`robustness`'s settings (but ``seed``).

    Returns ``{"summary": ..., "runs": [...]}``: the command's ``summary.json`` (every grid point
    of every model with its TR over the seeds: ``mean``, ``sd``, ``ci95``, ``n``) and each seed's
    report, as :func:`robustness` returns it.
    """
    return json.loads(_lfdnav.robustness_seeds_native(_seed_list(seeds, "robustness_seeds"), _settings(settings)))


@_with_signature("unseen")
def unseen(**settings: Any) -> Dict[str, Any]:
    """TR on map families nothing was tuned on (generated rooms and mazes, MovingAI benchmark
    maps) beside the validation set, for the behaviour-cloning and the DAgger model, as
    ``lfdnav unseen``.

    Keyword arguments: the command's flags — ``models``, ``maps_per_family``, ``routes_per_map``,
    ``movingai`` (a folder; ``None``: the shipped benchmark maps), ``queries_per_map``, and flat
    the training settings of :func:`dagger`.

    Returns the report: ``seed``, ``sonar_range``, ``families``, ``rows`` (per family and model:
    ``family``, ``model``, ``summary``) and ``maps`` (per family, map and model).
    """
    return json.loads(_lfdnav.unseen_native(_settings(settings)))


@_with_signature("regimes")
def regimes(**settings: Any) -> Dict[str, Any]:
    """Where learning wins, as ``lfdnav regimes``: per map family (the validation set, rooms,
    mazes, narrow maps, MovingAI maps, and paper-style maps at each of ``sizes``) and sonar noise
    σ (``sigmas``), the TR, TP and µs/step of the A* expert, the replanner on the sensed map,
    Bug2, and the learned policies of ``models`` (``["NAME=DIR", ...]`` of ``lfdnav dagger
    --out`` folders: each folder's ``bc``, ``dagger`` and ``distilled`` models).

    Returns the report: ``lfdnav_version``, ``protocol`` (the settings) and ``rows`` (``family``,
    ``size``, ``sigma``, ``policy``, ``teacher``, ``features``, ``episodes``, ``tr``, ``tp``,
    ``us_per_step``, ``collisions``, ``loops``, ``step_limits``).
    """
    return json.loads(_lfdnav.regimes_native(_settings(settings)))


def regimes_seeds(seeds: Union[int, str, Iterable[int]], **settings: Any) -> Dict[str, Any]:
    """:func:`regimes` once per seed, as ``lfdnav regimes --seeds S``: seed ``S`` with its own
    maps, routes and noise, and, for each ``"NAME=DIR"`` of ``models`` whose folder holds
    ``seed-S/`` folders, the policies of ``DIR/seed-S``.

    ``seeds``: a count ``N`` (seeds 0..N-1), a text ``"A..B"`` / ``"A..=B"``, or a list of seeds.
    The other keyword arguments are :func:`regimes`'s settings (but ``seed``).

    Returns ``{"summary": ..., "runs": [...]}``: the command's ``summary.json`` (every cell's TR
    over the seeds) and each seed's report, as :func:`regimes` returns it.
    """
    return json.loads(_lfdnav.regimes_seeds_native(_seed_list(seeds, "regimes_seeds"), _settings(settings)))


robustness_seeds.__signature__ = _seeds_of("robustness", Dict[str, Any])  # type: ignore[attr-defined]
regimes_seeds.__signature__ = _seeds_of("regimes", Dict[str, Any])  # type: ignore[attr-defined]

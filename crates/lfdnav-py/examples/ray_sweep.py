"""A sweep of ``lfdnav reproduce`` over seeds × settings, one Ray task per seed and setting.

    python ray_sweep.py --seeds 10 --dagger-rounds 0 --set rf.n_estimators=100,200 --out sweep

Each task runs :func:`lfdnav.reproduce` (the paper's pipeline, as the command runs it) for one seed
and one setting and returns its ``results.json`` record; the records of a setting are summarised
by :func:`lfdnav.summarize`, the same code as ``lfdnav reproduce --seeds``, so that
``OUT/summary.json`` (one setting) or ``OUT/<setting>/summary.json`` (a grid) equals what the
command writes for those seeds. Without ``--address`` a local Ray starts (``--num-cpus`` CPUs);
with one, the tasks go to that cluster (every node needs the same lfdnav wheel).

``--set key=v1,v2`` is a grid axis: every combination of the values of every ``--set`` is one
setting. ``--option key=value`` passes any other keyword of :func:`lfdnav.reproduce` (JSON
values: ``--option selection_maps=5``, ``--option maps='"my/maps"'`` or plain text).
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import pathlib
import sys
import tempfile
from typing import Any, Dict, List

import lfdnav


def parse_seeds(text: str) -> List[int]:
    """``N`` (0..N-1), ``A..B`` (B excluded) or ``A..=B``: the command's own rule, from Rust."""
    try:
        return lfdnav.parse_seeds(text)
    except ValueError as e:
        raise SystemExit(str(e))


def settings_grid(sets: List[str]) -> List[List[str]]:
    """Every combination of the ``key=v1,v2`` axes, as lists of ``key=value``."""
    axes = []
    for s in sets:
        key, sep, values = s.partition("=")
        if not sep or not key or not values:
            raise SystemExit(f"--set {s!r}: give key=value or key=v1,v2")
        axes.append([f"{key}={v}" for v in values.split(",")])
    return [list(c) for c in itertools.product(*axes)] if axes else [[]]


def parse_options(options: List[str]) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for o in options:
        key, sep, value = o.partition("=")
        if not sep or not key:
            raise SystemExit(f"--option {o!r}: give key=value")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def write_atomic(path: pathlib.Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def label(setting: List[str]) -> str:
    return "_".join(s.replace("=", "-").replace("/", "-") for s in setting) or "default"


def main(argv: List[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", required=True, help="N, A..B or A..=B")
    ap.add_argument("--dagger-rounds", type=int, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--address", default=None, help="a Ray cluster (default: a local Ray)")
    ap.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray")
    ap.add_argument("--out", required=True, type=pathlib.Path)
    args = ap.parse_args(argv)

    import ray  # the optional extra: pip install 'lfdnav[ray]'

    seeds = parse_seeds(args.seeds)
    grid = settings_grid(args.set)
    base = parse_options(args.option)
    if args.dagger_rounds is not None:
        base["dagger_rounds"] = args.dagger_rounds
    # Fail on a bad keyword here, not in a task.
    unknown = set(base) - set(json.loads(lfdnav._protocols._lfdnav.protocol_defaults("reproduce"))) - {"set"}
    if unknown or "seed" in base or "seeds" in base:
        raise SystemExit(f"--option: not a reproduce() keyword here: {sorted(unknown | ({'seed', 'seeds'} & set(base)))}")

    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False)

    @ray.remote
    def run(settings: Dict[str, Any]) -> Dict[str, Any]:
        return lfdnav.reproduce(**settings).results

    tasks = {
        (i, seed): run.remote({**base, "set": list(base.get("set", [])) + setting, "seed": seed})
        for i, setting in enumerate(grid)
        for seed in seeds
    }
    results = {key: ray.get(ref) for key, ref in tasks.items()}
    for i, setting in enumerate(grid):
        runs = [results[(i, seed)] for seed in seeds]
        summary = lfdnav.summarize(runs)
        folder = args.out if len(grid) == 1 else args.out / label(setting)
        write_atomic(folder / "summary.json", json.dumps(summary.summary, indent=2) + "\n")
        write_atomic(folder / "summary.csv", summary.csv)
        sel = summary.summary.get("selected")
        head = f"{label(setting)}: " if len(grid) > 1 else ""
        if sel:
            tr = sel["tr"]
            half = (tr["ci95"][1] - tr["ci95"][0]) / 2 if tr.get("ci95") else 0.0
            print(f"{head}selected TR {tr['mean']:.2f} ± {half:.2f} % over {len(seeds)} seeds; wrote {folder}")
        else:
            print(f"{head}wrote {folder}")
    ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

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

Results are kept as the tasks finish: ``OUT/runs.jsonl`` gets one line per finished task (its
setting, seed, key — a hash of the settings, the seed and the lfdnav version — and its record,
or its error), written whole and synced, with a progress line and the setting's TR so far (mean
± 95 % half-width over its finished seeds). A task that raises is retried up to ``--retries``
times (default 1), then recorded as failed; the others go on and are summarised. After a kill,
``--resume`` skips the tasks whose records ``runs.jsonl`` holds (a line torn by the kill is
dropped); without it an existing ``runs.jsonl`` stops the sweep.
"""
from __future__ import annotations

import argparse
import hashlib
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


#: The most retries of a failed task.
MAX_RETRIES = 100


def task_key(settings: Dict[str, Any], seed: int) -> str:
    """The key of one task's record: its settings, seed and the lfdnav version."""
    text = json.dumps({"settings": settings, "seed": seed, "lfdnav": lfdnav.__version__}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_runs(path: pathlib.Path) -> Dict[str, Dict[str, Any]]:
    """The finished tasks of ``runs.jsonl`` by key (records only; errors run again). A torn last
    line is dropped; any other line that is not a record is an error naming the file and line."""
    text = path.read_text()
    lines = text.split("\n")
    tail = lines.pop()  # after the last newline: empty, or a line a kill tore
    done: Dict[str, Dict[str, Any]] = {}
    for i, line in enumerate(lines, 1):
        try:
            entry = json.loads(line)
            if not isinstance(entry, dict) or "key" not in entry or "seed" not in entry:
                raise ValueError("not a task line")
        except ValueError as e:
            raise SystemExit(f"{path}:{i}: not a line of a ray_sweep.py journal: {e}")
        if "record" in entry:
            done[entry["key"]] = entry
    if tail:
        print(f"{path}: its last line was cut by a kill: that task runs again", file=sys.stderr)
        path.write_text("".join(line + "\n" for line in lines))
    return done


def append_line(path: pathlib.Path, entry: Dict[str, Any]) -> None:
    """Appends one line and syncs it before returning."""
    with open(path, "a") as f:
        f.write(json.dumps(entry) + "\n")
        f.flush()
        os.fsync(f.fileno())


def tr_so_far(records: List[Dict[str, Any]]) -> str:
    """The selected model's TR over the finished seeds (mean ± 95 % half-width), or its TR."""
    sel = lfdnav.summarize(records).summary.get("selected") if records else None
    if not sel:
        return "–"
    tr = sel["tr"]
    half = (tr["ci95"][1] - tr["ci95"][0]) / 2 if tr.get("ci95") else None
    return f"{tr['mean']:.2f}" + (f" ± {half:.2f} %" if half is not None else " %")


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
    ap.add_argument("--resume", action="store_true", help="skip the tasks OUT/runs.jsonl holds")
    ap.add_argument("--retries", type=int, default=1, help=f"retries of a failed task, 0..{MAX_RETRIES}")
    args = ap.parse_args(argv)
    if not 0 <= args.retries <= MAX_RETRIES:
        raise SystemExit(f"--retries {args.retries}: give 0 to {MAX_RETRIES}")
    runs_path = args.out / "runs.jsonl"
    if runs_path.exists() and not args.resume:
        raise SystemExit(f"{runs_path} holds the tasks of an earlier sweep: continue it with --resume, "
                         f"or remove it to start again")
    if args.resume and not runs_path.exists():
        raise SystemExit(f"--resume: no {runs_path} to continue")
    finished = read_runs(runs_path) if args.resume else {}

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

    args.out.mkdir(parents=True, exist_ok=True)
    plan = {}
    for i, setting in enumerate(grid):
        for seed in seeds:
            settings = {**base, "set": list(base.get("set", [])) + setting, "seed": seed}
            plan[(i, seed)] = (settings, task_key({k: v for k, v in settings.items() if k != "seed"}, seed))
    results: Dict[Any, Dict[str, Any]] = {}
    for task, (settings, key) in plan.items():
        if key in finished:
            results[task] = finished[key]["record"]
            print(f"{label(grid[task[0]])} seed {task[1]}: reused from {runs_path}", file=sys.stderr)
    failed: Dict[Any, str] = {}
    pending = {run.remote(plan[t][0]): (t, 0) for t in plan if t not in results}
    total = len(plan)
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        ref = ready[0]
        task, attempt = pending.pop(ref)
        (i, seed), (settings, key) = task, plan[task]
        try:
            record = ray.get(ref)
        except Exception as e:  # a task that raised: retried, then recorded as failed
            error = str(e).strip().splitlines()[-1] if str(e).strip() else type(e).__name__
            if attempt < args.retries:
                pending[run.remote(settings)] = (task, attempt + 1)
                continue
            failed[task] = error
            append_line(runs_path, {"setting": label(grid[i]), "set": grid[i], "seed": seed, "key": key,
                                    "error": error})
            print(f"[{len(results) + len(failed)}/{total}] {label(grid[i])} seed {seed}: failed: {error}")
            continue
        results[task] = record
        append_line(runs_path, {"setting": label(grid[i]), "set": grid[i], "seed": seed, "key": key,
                                "record": record})
        done_here = [results[(i, s)] for s in seeds if (i, s) in results]
        print(f"[{len(results) + len(failed)}/{total}] {label(grid[i])} seed {seed}: done; "
              f"selected TR so far {tr_so_far(done_here)} over {len(done_here)} seeds", flush=True)
    for i, setting in enumerate(grid):
        runs = [results[(i, seed)] for seed in seeds if (i, seed) in results]
        if not runs:
            print(f"{label(setting)}: every seed failed")
            continue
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
    for (i, seed), error in sorted(failed.items()):
        print(f"{label(grid[i])} seed {seed} failed: {error}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Guards that catch a slowdown: speed RATIOS measured in one run, against their recorded values.

    python scripts/bench_guard.py [--require-all] [--reps N] [--scale-recorded F] [--record]

Run it with the Python of a virtual environment holding the lfdnav wheel (``pip install
'lfdnav[test]'`` gives gymnasium and scikit-learn), from anywhere; cargo must be on the PATH for
ratio (b). ``crates/lfdnav-py/ci.sh`` runs it with ``--require-all`` after the wheel's tests.
Every ratio is "higher is better" (lfdnav's speed over a reference's, measured in the same run,
so the machine's drift cancels); each is the median over ``--reps`` interleaved repetitions:

* ``vec_over_sync_paper``, ``vec_over_sync_full``: random-action steps/s of
  ``lfdnav.VecNavEnv(256, features=F)`` over those of gymnasium's ``SyncVectorEnv`` of 16
  ``lfdnav.NavEnv(features=F)`` (the peer of issue 33);
* ``floor_over_policy_full``: a step's floor (the episode step replayed with the same memory
  needs and the ``full`` row filled, no prediction) over the step of a 100-tree forest policy on
  the ``full`` features, both timed in one process by ``cargo run --release -p lfdnav --example
  policy_floor`` (or the built example at ``$LFDNAV_POLICY_FLOOR``): a dearer prediction lowers it;
* ``sklearn_fit_over_ours``: scikit-learn's ``RandomForestClassifier`` fit time over
  ``lfdnav.RandomForestClassifier``'s on the same rows (every 20th expert demonstration of the
  shipped training maps), 100 trees, full depth, √k features, bootstrap, ``--threads`` threads
  on both sides.

A ratio fails when it falls below half of its recorded value (``scripts/bench_ratios.json``):
the script prints each ratio, its recorded value and that floor, and exits 1 when one is under
its floor. A ratio whose peer is not installed (gymnasium, scikit-learn) or without cargo is
skipped with a message saying so, and counts as a failure with ``--require-all``.
``--scale-recorded F`` multiplies every recorded value by F (``--scale-recorded 2`` shows that
the guard can fail); ``--record`` writes the measured values into the file instead of checking.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional

ROOT = Path(__file__).resolve().parent.parent
RATIOS = Path(__file__).resolve().parent / "bench_ratios.json"

#: What each ratio is, for the table and the recorded file.
WHAT = {
    "vec_over_sync_paper": "VecNavEnv(256) / SyncVectorEnv(16 x NavEnv) random-action steps/s, features=paper",
    "vec_over_sync_full": "VecNavEnv(256) / SyncVectorEnv(16 x NavEnv) random-action steps/s, features=full",
    "floor_over_policy_full": "step floor / forest policy step, µs per step, features=full (examples/policy_floor)",
    "sklearn_fit_over_ours": "scikit-learn RandomForestClassifier fit s / lfdnav's, same rows, 100 trees",
}


class Skip(Exception):
    """A ratio that cannot be measured here (a peer or tool missing)."""


def steps_per_second(step: Callable[[], None], per_call: int, seconds: float) -> float:
    step()  # warm up
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(8):
            step()
        n += 8
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return n * per_call / dt


def vec_rate(env, n: int, seconds: float, seed: int) -> float:
    import numpy as np

    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = [rng.integers(0, 8, size=n) for _ in range(64)]
    k = [0]

    def step():
        k[0] = (k[0] + 1) % len(actions)
        env.step(actions[k[0]])

    return steps_per_second(step, n, seconds)


def vec_over_sync(features: str, reps: int, seconds: float) -> Dict[str, float]:
    try:
        import gymnasium as gym
    except ImportError as e:
        raise Skip("gymnasium is not installed (pip install 'lfdnav[gym]')") from e
    import lfdnav
    from lfdnav.env import NavEnv

    vec = lfdnav.VecNavEnv(256, features=features)
    sync = gym.vector.SyncVectorEnv([lambda: NavEnv(features=features) for _ in range(16)])
    ours, theirs, ratios = [], [], []
    for rep in range(reps):  # interleaved, so that a slow moment of the machine hits both
        a = vec_rate(vec, 256, seconds, rep)
        b = vec_rate(sync, 16, seconds, rep)
        ours.append(a)
        theirs.append(b)
        ratios.append(a / b)
    vec.close()
    sync.close()
    return {"ratio": statistics.median(ratios), "VecNavEnv(256) steps/s": statistics.median(ours),
            "SyncVectorEnv(16) steps/s": statistics.median(theirs)}


def floor_over_policy(reps: int) -> Dict[str, float]:
    args = ["--reps", str(reps), "--every", "8", "--features", "full"]
    # $LFDNAV_POLICY_FLOOR: the example already built (scripts/test.sh's one release build sets it).
    built = os.environ.get("LFDNAV_POLICY_FLOOR")
    if built:
        cmd = [built] + args
    else:
        cmd = ["cargo", "run", "--release", "--quiet", "-p", "lfdnav", "--example", "policy_floor", "--"] + args
    try:
        out = subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.PIPE, text=True).stdout
    except FileNotFoundError as e:
        raise Skip("cargo is not on the PATH") from e
    r = json.loads(out.strip().splitlines()[-1])
    return {"ratio": r["floor_over_policy"], "policy µs/step": r["policy_us"], "floor µs/step": r["floor_us"]}


def sklearn_fit_over_ours(reps: int, threads: int) -> Dict[str, float]:
    try:
        from sklearn.ensemble import RandomForestClassifier as SkForest
    except ImportError as e:
        raise Skip("scikit-learn is not installed (pip install 'lfdnav[sklearn]')") from e
    import lfdnav

    X, y = lfdnav.demos(lfdnav.training_maps())
    X, y = X[::20], y[::20]
    ours, theirs, ratios = [], [], []
    for rep in range(reps):
        t0 = time.perf_counter()
        lfdnav.RandomForestClassifier(n_estimators=100, random_state=rep).fit(X, y)
        a = time.perf_counter() - t0
        t0 = time.perf_counter()
        SkForest(n_estimators=100, random_state=rep, n_jobs=threads).fit(X, y)
        b = time.perf_counter() - t0
        ours.append(a)
        theirs.append(b)
        ratios.append(b / a)
    return {"ratio": statistics.median(ratios), "rows": float(len(y)), "lfdnav fit s": statistics.median(ours),
            "scikit-learn fit s": statistics.median(theirs)}


def commit() -> str:
    """The checkout's commit (what the wheel was built from, in CI), or "unknown"."""
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True,
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=5, help="repetitions per ratio (the median is kept)")
    ap.add_argument("--seconds", type=float, default=0.3, help="seconds per environment rate")
    ap.add_argument("--threads", type=int, default=2, help="threads of both forest fits")
    ap.add_argument("--only", action="append", choices=sorted(WHAT), help="measure only these ratios")
    ap.add_argument("--require-all", action="store_true", help="a skipped ratio fails (CI)")
    ap.add_argument("--scale-recorded", type=float,
                    default=float(os.environ.get("LFDNAV_BENCH_SCALE", "1")),
                    help="multiply the recorded values by this (default $LFDNAV_BENCH_SCALE or 1)")
    ap.add_argument("--record", action="store_true", help=f"write the measured ratios to {RATIOS.name}")
    ap.add_argument("--ratios", type=Path, default=RATIOS, help="the recorded values")
    args = ap.parse_args(argv)
    if args.reps < 1:
        ap.error("--reps must be at least 1")
    # rayon reads this when its pool starts, at lfdnav's first parallel call.
    os.environ.setdefault("RAYON_NUM_THREADS", str(args.threads))

    measure = {
        "vec_over_sync_paper": lambda: vec_over_sync("paper", args.reps, args.seconds),
        "vec_over_sync_full": lambda: vec_over_sync("full", args.reps, args.seconds),
        "floor_over_policy_full": lambda: floor_over_policy(args.reps),
        "sklearn_fit_over_ours": lambda: sklearn_fit_over_ours(min(args.reps, 3), args.threads),
    }
    recorded = json.loads(args.ratios.read_text())["ratios"] if args.ratios.exists() else {}
    names = args.only or list(WHAT)
    measured: Dict[str, Dict[str, float]] = {}
    failed: List[str] = []
    skipped: List[str] = []
    t_all = time.perf_counter()
    for name in names:
        t0 = time.perf_counter()
        try:
            m = measure[name]()
        except Skip as e:
            print(f"SKIP {name}: {e}" + (" -- a failure with --require-all" if args.require_all else ""),
                  flush=True)
            skipped.append(name)
            continue
        measured[name] = m
        details = ", ".join(f"{k} {v:,.4g}" for k, v in m.items() if k != "ratio")
        line = f"{name}: {m['ratio']:.4g}"
        if args.record:
            print(f"{line}  ({details}; {time.perf_counter() - t0:.1f} s)", flush=True)
            continue
        if name not in recorded:
            print(f"{line}  no recorded value in {args.ratios} -- FAIL ({details})", flush=True)
            failed.append(name)
            continue
        want = recorded[name]["value"] * args.scale_recorded
        ok = m["ratio"] >= want / 2
        print(f"{line}  recorded {want:.4g}, floor {want / 2:.4g}  {'ok' if ok else 'FAIL'}  "
              f"({details}; {time.perf_counter() - t0:.1f} s)", flush=True)
        if not ok:
            failed.append(name)
    print(f"bench guard: {len(measured)} measured, {len(skipped)} skipped, {len(failed)} under the floor, "
          f"{time.perf_counter() - t_all:.0f} s")

    if args.record:
        import lfdnav

        data = {
            "about": "Speed ratios (higher is better) that scripts/bench_guard.py checks: a ratio fails "
                     "below half of its value here. Re-record with the command below on a 2-core machine.",
            "command": " ".join(["python scripts/bench_guard.py --record"] + [
                a for a in (argv if argv is not None else sys.argv[1:]) if a != "--record"]),
            "commit": commit(),
            "recorded": datetime.date.today().isoformat(),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
                       f"lfdnav {lfdnav.__version__}",
            "ratios": dict(recorded),
        }
        for name, m in measured.items():
            data["ratios"][name] = {"value": round(m["ratio"], 4), "what": WHAT[name],
                                    "measured": {k: round(v, 4) for k, v in m.items() if k != "ratio"}}
        args.ratios.write_text(json.dumps(data, indent=2, ensure_ascii=False) + "\n")
        print(f"recorded in {args.ratios}")
        return 0
    if failed or (args.require_all and skipped):
        print("FAILED: " + ", ".join(failed + (skipped if args.require_all else [])), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

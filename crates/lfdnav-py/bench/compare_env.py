"""Environment and evaluation throughput of lfdnav beside its peers, measured in one run.

    python crates/lfdnav-py/bench/compare_env.py [--seconds S] [--out FILE]

Run it in a virtual environment that has the lfdnav wheel, gymnasium, scikit-learn and (for the
peers' rows) minigrid: ``pip install lfdnav[gym,sklearn] minigrid``. minigrid is a dependency of
this benchmark only. It prints (and with ``--out`` writes) one table:

* random-action steps per second of ``lfdnav.VecNavEnv`` with 1, 16 and 256 environments, of
  Gymnasium's ``SyncVectorEnv`` over ``NavEnv`` (16 environments), of ``NavEnv`` alone, and of
  MiniGrid's ``MiniGrid-Empty-8x8-v0`` and ``MiniGrid-FourRooms-v0`` (one environment, as
  Gymnasium steps them);
* the 80 validation episodes of a scikit-learn ``RandomForestClassifier`` (100 trees, fitted on the
  validation demonstrations) evaluated by the per-row loop (one ``predict`` call per row, as
  ``lfdnav.evaluate`` did before lock-step) and by lock-step ``lfdnav.evaluate`` (one call per step
  on all running episodes), with their outcomes compared.

Random actions are drawn once per step for all environments (numpy), as a training loop would.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np


def rate(step, seconds: float, per_call: int) -> float:
    """Steps per second of ``step()`` (``per_call`` environment steps a call) over ``seconds``."""
    step()  # warm up
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(16):
            step()
        n += 16
    return n * per_call / (time.perf_counter() - t0)


def vec_rate(make, n: int, seconds: float) -> float:
    env = make(n)
    env.reset(seed=0)
    rng = np.random.default_rng(0)

    def step():
        env.step(rng.integers(0, 8, size=n))

    r = rate(step, seconds, n)
    env.close()
    return r


def single_rate(env, seconds: float) -> float:
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    n_actions = env.action_space.n

    def step():
        _, _, term, trunc, _ = env.step(int(rng.integers(n_actions)))
        if term or trunc:
            env.reset()

    return rate(step, seconds, 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="measuring time per row")
    ap.add_argument("--out", help="also write the table to this file")
    args = ap.parse_args()

    import gymnasium as gym

    import lfdnav
    import lfdnav.env  # noqa: F401  (registers lfdnav/Nav-v0)

    rows = []
    vec = {}
    for n in (1, 16, 256):
        vec[n] = vec_rate(lambda k: lfdnav.VecNavEnv(k), n, args.seconds)
        rows.append((f"lfdnav VecNavEnv, {n} envs", vec[n]))
    sync = vec_rate(lambda k: gym.vector.SyncVectorEnv([lambda: lfdnav.NavEnv() for _ in range(k)]), 16,
                    args.seconds)
    rows.append(("Gymnasium SyncVectorEnv over NavEnv, 16 envs", sync))
    rows.append(("lfdnav NavEnv (gymnasium.make)", single_rate(gym.make("lfdnav/Nav-v0"), args.seconds)))
    try:
        import minigrid  # noqa: F401

        for name in ("MiniGrid-Empty-8x8-v0", "MiniGrid-FourRooms-v0"):
            rows.append((f"MiniGrid {name}", single_rate(gym.make(name), args.seconds)))
    except ImportError:
        rows.append(("MiniGrid (not installed: pip install minigrid)", float("nan")))

    from sklearn.ensemble import RandomForestClassifier

    X, y = lfdnav.demos()
    rf = RandomForestClassifier(n_estimators=100, random_state=0, n_jobs=1).fit(X, y)

    def per_row(X):
        return np.concatenate([rf.predict(X[i:i + 1]) for i in range(len(X))])

    t0 = time.perf_counter()
    loop = lfdnav.evaluate(per_row)
    loop_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    lock = lfdnav.evaluate(rf)
    lock_s = time.perf_counter() - t0
    same = [o["outcome"] for o in loop["outcomes"]] == [o["outcome"] for o in lock["outcomes"]]

    lines = [f"lfdnav {lfdnav.__version__}, {os.cpu_count()} cores, {args.seconds:g} s a row", "",
             "| environment | steps/s |", "|---|---:|"]
    lines += [f"| {name} | {r:,.0f} |" for name, r in rows]
    lines += ["", f"VecNavEnv at 256 envs / SyncVectorEnv over NavEnv: {vec[256] / sync:.1f}x", "",
              "| scikit-learn forest (100 trees), 80 validation episodes | s |", "|---|---:|",
              f"| per-row loop (one predict call per row) | {loop_s:.2f} |",
              f"| lock-step lfdnav.evaluate (one call per step) | {lock_s:.2f} |",
              "", f"lock-step speed-up: {loop_s / lock_s:.1f}x; TR {lock['tr']:.2f} % both: {same}"]
    text = "\n".join(lines)
    print(text)
    if args.out:
        with open(args.out + ".tmp", "w") as f:
            f.write(text + "\n")
        os.replace(args.out + ".tmp", args.out)


if __name__ == "__main__":
    main()

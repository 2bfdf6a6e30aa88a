"""lfdnav vs scikit-learn on the demonstration data, run once:

1. fit seconds and held-out accuracy of ``lfdnav.RandomForestClassifier`` and scikit-learn's
   ``RandomForestClassifier`` (100 trees, default settings, all cores for both);
2. ``lfdnav.evaluate`` (80 validation episodes) driven by our model in Rust, against the same
   loop driven by scikit-learn's model through a Python ``predict`` (and by our model through the
   same Python loop, to separate the loop's cost from the model's).

Usage: python crates/lfdnav-py/bench/compare_py.py [--trees 100] [--seed 0]
"""
import argparse
import os
import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier as SkForest

import lfdnav


class PredictPolicy:
    """A Python predict policy: one (1, 11) row per step."""

    def __init__(self, model):
        self.model = model

    def predict(self, X):
        return self.model.predict(X)


def timed(f):
    t0 = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trees", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()

    (X, y), t_demos = timed(lambda: lfdnav.demos(lfdnav.training_maps()))
    rng = np.random.RandomState(a.seed)
    order = rng.permutation(len(y))
    cut = int(0.8 * len(y))
    tr, te = order[:cut], order[cut:]
    print(f"demonstrations: {len(y)} rows from the shipped training set in {t_demos:.2f} s; "
          f"{len(tr)} train / {len(te)} test; {os.cpu_count()} CPUs")

    ours, t_ours = timed(lambda: lfdnav.RandomForestClassifier(n_estimators=a.trees, random_state=a.seed)
                         .fit(X[tr], y[tr]))
    sk, t_sk = timed(lambda: SkForest(n_estimators=a.trees, random_state=a.seed, n_jobs=-1).fit(X[tr], y[tr]))
    acc_ours, acc_sk = ours.score(X[te], y[te]), sk.score(X[te], y[te])
    print(f"fit  lfdnav RF   {t_ours:8.3f} s   accuracy {100 * acc_ours:.2f} %")
    print(f"fit  sklearn RF  {t_sk:8.3f} s   accuracy {100 * acc_sk:.2f} %")
    print(f"fit  ratio sklearn/lfdnav = {t_sk / t_ours:.2f}x")

    sk.set_params(n_jobs=1)  # single-row predictions: threads only add overhead
    val = lfdnav.validation_maps()
    _, t_worlds = timed(lambda: lfdnav.evaluate(lambda X: [0], val))  # builds the 40 worlds once
    print(f"eval warm-up (sonar tables and goal fields of the 40 validation worlds) {t_worlds:.3f} s")
    r_ours, e_ours = timed(lambda: lfdnav.evaluate(ours, val))
    r_loop, e_loop = timed(lambda: lfdnav.evaluate(PredictPolicy(ours), val))
    r_sk, e_sk = timed(lambda: lfdnav.evaluate(PredictPolicy(sk), val))
    steps = lambda r: sum(o["steps"] for o in r["outcomes"])  # noqa: E731
    for name, r, t in [("lfdnav model, in Rust (parallel)", r_ours, e_ours),
                       ("lfdnav model, Python predict loop", r_loop, e_loop),
                       ("sklearn model, Python predict loop", r_sk, e_sk)]:
        print(f"eval {name:36s} {t:8.3f} s  TR {r['tr']:6.2f} %  {steps(r):6d} steps  "
              f"{1e6 * t / max(1, steps(r)):9.1f} us/step")
    print(f"eval ratio sklearn-loop/lfdnav-rust = {e_sk / e_ours:.1f}x; "
          f"lfdnav-python-loop/lfdnav-rust = {e_loop / e_ours:.1f}x")


if __name__ == "__main__":
    main()

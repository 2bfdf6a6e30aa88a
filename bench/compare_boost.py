#!/usr/bin/env python3
"""Compare lfdnav-ml gradient boosting with XGBoost (hist) and LightGBM on one data set.

    cargo build --release -p lfdnav-ml --example gb_bench
    /work/wt/venv-xgb3/bin/python bench/compare_boost.py [--rounds 100] [--depth 6] [--eta 0.3]

Data: sklearn make_classification(n_samples=200000, n_features=11, n_informative=8,
n_redundant=2, n_classes=8, n_clusters_per_class=2, random_state=0), 80/20 split with
random_state=0. Every learner runs in its own subprocess with 2 threads; its peak memory is that
subprocess's ru_maxrss (resource.getrusage). Needs numpy, scikit-learn, xgboost, lightgbm.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def make_data(out):
    import numpy as np
    from sklearn.datasets import make_classification
    from sklearn.model_selection import train_test_split

    x, y = make_classification(n_samples=200000, n_features=11, n_informative=8, n_redundant=2,
                               n_classes=8, n_clusters_per_class=2, random_state=0)
    x = x.astype(np.float32)
    xtr, xte, ytr, yte = train_test_split(x, y, test_size=0.2, random_state=0)
    for name, a, b in [("train", xtr, ytr), ("test", xte, yte)]:
        np.save(out / f"{name}_x.npy", a)
        np.save(out / f"{name}_y.npy", b)
        np.savetxt(out / f"{name}.csv", np.column_stack([a, b]), delimiter=",", fmt="%.9g")


def python_learner(kind, data, rounds, depth, eta):
    """Runs inside a child process: fit, accuracy, latency, throughput, own peak RSS."""
    import numpy as np

    xtr, ytr = np.load(data / "train_x.npy"), np.load(data / "train_y.npy")
    xte, yte = np.load(data / "test_x.npy"), np.load(data / "test_y.npy")
    if kind == "xgboost":
        import xgboost as xgb

        model = xgb.XGBClassifier(n_estimators=rounds, max_depth=depth, learning_rate=eta,
                                  tree_method="hist", n_jobs=2, max_bin=256)
        version = xgb.__version__
    else:
        import lightgbm as lgb

        model = lgb.LGBMClassifier(n_estimators=rounds, max_depth=depth, num_leaves=2 ** depth - 1,
                                   learning_rate=eta, n_jobs=2, verbose=-1)
        version = lgb.__version__
    t = time.perf_counter()
    model.fit(xtr, ytr)
    fit_s = time.perf_counter() - t
    t = time.perf_counter()
    pred = model.predict(xte)
    batch = len(xte) / (time.perf_counter() - t)
    lat = []
    for i in range(300):
        row = xte[i:i + 1]
        t = time.perf_counter()
        if kind == "xgboost":
            model.get_booster().inplace_predict(row)
        else:
            model.booster_.predict(row, raw_score=True)
        lat.append((time.perf_counter() - t) * 1e6)
    lat.sort()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"learner": f"{kind} {version}", "fit_s": fit_s, "test_accuracy": float((pred == yte).mean()),
            "predict_row_us": lat[len(lat) // 2], "batch_rows_per_s": batch, "peak_rss_mb": peak}


def run_child(args):
    """A subprocess per learner, so ru_maxrss is that learner's alone."""
    out = subprocess.run([sys.executable, __file__, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=100)
    ap.add_argument("--depth", type=int, default=6)
    ap.add_argument("--eta", type=float, default=0.3)
    ap.add_argument("--gb-bench", default=str(ROOT / "target" / "release" / "examples" / "gb_bench"))
    ap.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        kind, data = a.child[0], Path(a.child[1])
        if kind == "lfdnav":
            env = {**os.environ, "RAYON_NUM_THREADS": "2"}
            cmd = [a.gb_bench, str(data / "train.csv"), "--test", str(data / "test.csv"), "--rounds",
                   str(a.rounds), "--depth", str(a.depth), "--eta", str(a.eta)]
            res = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout)
            res["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        else:
            res = python_learner(kind, data, a.rounds, a.depth, a.eta)
        print(json.dumps(res))
        return
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp)
        make_data(data)
        common = ["--rounds", str(a.rounds), "--depth", str(a.depth), "--eta", str(a.eta), "--gb-bench", a.gb_bench]
        results = [run_child([*common, "--child", k, str(data)]) for k in ["lfdnav", "xgboost", "lightgbm"]]
    ours = results[0]
    print(f"make_classification 200k x 11, 8 classes, 80/20; {a.rounds} rounds, depth {a.depth}, eta {a.eta}, 2 threads")
    head = f"{'learner':<18} {'fit_s':>8} {'fit/ours':>8} {'acc':>7} {'row_us':>8} {'rows/s':>10} {'peak_MB':>8}"
    print(head)
    print("-" * len(head))
    for r in results:
        print(f"{r['learner']:<18} {r['fit_s']:>8.2f} {r['fit_s'] / ours['fit_s']:>8.2f} {r['test_accuracy']:>7.4f} "
              f"{r['predict_row_us']:>8.2f} {r['batch_rows_per_s']:>10.0f} {r['peak_rss_mb']:>8.1f}")


if __name__ == "__main__":
    main()

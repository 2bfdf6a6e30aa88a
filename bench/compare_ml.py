#!/usr/bin/env python3
"""Compare lfdnav-ml's learners with scikit-learn's on one data set, one subprocess per learner.

    python3 -m venv /work/wt/venv-bench && /work/wt/venv-bench/bin/pip install scikit-learn numpy
    cargo build --release -p lfdnav-ml --example ml_bench
    /work/wt/venv-bench/bin/python bench/compare_ml.py [--out DIR] [--only rf,ada] [--train CSV --test CSV]

Without --train/--test it writes make_classification(n_samples=200000, n_features=11,
n_informative=8, n_redundant=2, n_classes=8, n_clusters_per_class=2, random_state=0), split 80/20
with random_state=0, to DIR. Every run (ours: the ml_bench example; peers: this script re-invoked
with --peer) prints one JSON line: fit_s, accuracy, predict_row_us (median single-row predict),
batch_rows_per_s and peak_rss_mb (its own peak RSS). The table gives peer/ours ratios of times
(> 1: ours is faster) and the accuracy difference in points.

To add a peer (xgboost hist, lightgbm, ...), add an entry to LEARNERS: our ml_bench arguments
(or None) and the peer's constructor as a string evaluated with n_jobs=N_JOBS in scope.
"""

import argparse
import json
import os
import subprocess
import sys
import time

N_JOBS = 2
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ML_BENCH = os.path.join(ROOT, "target", "release", "examples", "ml_bench")

# name: (ml_bench arguments or None, peer module to import, peer constructor expression)
LEARNERS = {
    "rf": (["--model", "rf"], "sklearn.ensemble",
           "RandomForestClassifier(n_estimators=100, n_jobs=N_JOBS, random_state=0)"),
    "bag": (["--model", "bag"], "sklearn.ensemble",
            "BaggingClassifier(sklearn.tree.DecisionTreeClassifier(), n_estimators=10, n_jobs=N_JOBS, random_state=0)"),
    "ada": (["--model", "ada"], "sklearn.ensemble",
            "AdaBoostClassifier(sklearn.tree.DecisionTreeClassifier(max_depth=1), n_estimators=50, "
            "learning_rate=1.0, random_state=0)"),
    "tree": (["--model", "tree"], "sklearn.tree", "DecisionTreeClassifier(random_state=0)"),
    # Boosting peers, once lfdnav-ml has `--model gb`:
    # "gb": (["--model", "gb"], "xgboost", "XGBClassifier(tree_method='hist', n_jobs=N_JOBS)"),
    # "lgbm": (["--model", "gb"], "lightgbm", "LGBMClassifier(n_jobs=N_JOBS, verbose=-1)"),
}


def make_data(out):
    import numpy as np
    from sklearn.datasets import make_classification
    from sklearn.model_selection import train_test_split

    os.makedirs(out, exist_ok=True)
    train, test = os.path.join(out, "mc_train.csv"), os.path.join(out, "mc_test.csv")
    if os.path.exists(train) and os.path.exists(test):
        return train, test
    X, y = make_classification(n_samples=200000, n_features=11, n_informative=8, n_redundant=2,
                               n_classes=8, n_clusters_per_class=2, random_state=0)
    Xtr, Xte, ytr, yte = train_test_split(X, y, test_size=0.2, random_state=0)
    header = ",".join([f"f{i}" for i in range(X.shape[1])] + ["label"])
    for path, X_, y_ in [(train, Xtr, ytr), (test, Xte, yte)]:
        np.savetxt(path, np.column_stack([X_, y_]), delimiter=",", header=header, comments="",
                   fmt=["%.7g"] * X.shape[1] + ["%d"])
    return train, test


def run_peer(name, train, test):
    """Runs inside the subprocess: fits and measures one peer, prints one JSON line."""
    import importlib
    import resource

    import numpy as np
    import sklearn.tree  # noqa: F401  (constructors refer to sklearn.tree)

    _, module, ctor = LEARNERS[name]
    mod = importlib.import_module(module)
    tr = np.loadtxt(train, delimiter=",", skiprows=1, dtype=np.float32)
    te = np.loadtxt(test, delimiter=",", skiprows=1, dtype=np.float32)
    Xtr, ytr, Xte, yte = tr[:, :-1], tr[:, -1].astype(int), te[:, :-1], te[:, -1].astype(int)
    scope = dict(vars(mod), N_JOBS=N_JOBS, sklearn=sys.modules["sklearn"])
    model = eval(ctor, scope)
    t = time.perf_counter()
    model.fit(Xtr, ytr)
    fit_s = time.perf_counter() - t
    t = time.perf_counter()
    pred = model.predict(Xte)
    batch_s = time.perf_counter() - t
    times = []
    for i in range(min(200, len(Xte))):
        row = Xte[i:i + 1]
        t = time.perf_counter()
        model.predict(row)
        times.append((time.perf_counter() - t) * 1e6)
    times.sort()
    print(json.dumps({
        "model": name, "fit_s": fit_s, "accuracy": float((pred == yte).mean()),
        "predict_row_us": times[len(times) // 2], "batch_rows_per_s": len(Xte) / batch_s,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "n_train": len(Xtr), "n_test": len(Xte),
    }))


def last_json(cmd):
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.stderr.write(res.stderr)
        return None
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="/tmp/lfdnav-bench")
    ap.add_argument("--train")
    ap.add_argument("--test")
    ap.add_argument("--only", help="comma-separated learners")
    ap.add_argument("--peer", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.peer:
        return run_peer(args.peer, args.train, args.test)
    if args.train and args.test:
        train, test = args.train, args.test
    else:
        train, test = make_data(args.out)
    names = args.only.split(",") if args.only else list(LEARNERS)
    rows = []
    for name in names:
        ours_args, module, _ = LEARNERS[name]
        ours = last_json([ML_BENCH, train, "--test", test] + ours_args) if ours_args else None
        peer = last_json([sys.executable, os.path.abspath(__file__), "--peer", name,
                          "--train", train, "--test", test])
        print(json.dumps({"learner": name, "ours": ours, "peer": peer}), file=sys.stderr)
        rows.append((name, module, ours, peer))

    def g(d, k):
        return d[k] if d else float("nan")

    head = ("learner", "peer", "fit ours s", "fit peer s", "fit x", "acc ours", "acc peer", "d acc pt",
            "row ours us", "row peer us", "row x", "batch ours r/s", "batch peer r/s", "rss ours MB",
            "rss peer MB")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name, module, o, p in rows:
        cells = [name, module.split(".")[0],
                 f"{g(o, 'fit_s'):.2f}", f"{g(p, 'fit_s'):.2f}", f"{g(p, 'fit_s') / g(o, 'fit_s'):.1f}",
                 f"{100 * g(o, 'accuracy'):.2f}", f"{100 * g(p, 'accuracy'):.2f}",
                 f"{100 * (g(o, 'accuracy') - g(p, 'accuracy')):+.2f}",
                 f"{g(o, 'predict_row_us'):.1f}", f"{g(p, 'predict_row_us'):.1f}",
                 f"{g(p, 'predict_row_us') / g(o, 'predict_row_us'):.1f}",
                 f"{g(o, 'batch_rows_per_s'):.0f}", f"{g(p, 'batch_rows_per_s'):.0f}",
                 f"{g(o, 'peak_rss_mb'):.0f}", f"{g(p, 'peak_rss_mb'):.0f}"]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

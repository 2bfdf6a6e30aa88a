#!/usr/bin/env python3
"""Compare lfdnav-ml's learners with scikit-learn, xgboost, lightgbm, smartcore and linfa-trees
on two data sets, one subprocess per learner, and print one markdown table per data set.

    python bench/compare_ml.py [--out DIR] [--demos CSV] [--only rf,gb] [--sets demos,mc]
                               [--impl lfdnav,xgboost] [--bench-bin PATH]

It first builds the ml_bench example (`cargo build --release -p lfdnav-ml --example ml_bench`),
so the table is always of the checked-out code, unless --bench-bin names an ml_bench binary to
run instead (for example one built from an earlier commit, for a before/after comparison).

Run it with the Python of a venv with scikit-learn, xgboost, lightgbm (and numpy).

Data sets:
  demos  the expert demonstrations (columns d1..d8, gr, dg, dr, action; about 40k rows), made by
         `cargo run --release -p lfdnav-cli -- demos --maps maps/train --out CSV` when --demos
         names a file that does not exist, split 80/20 here with random_state=0;
  mc     make_classification(n_samples=200000, n_features=11, n_informative=8, n_redundant=2,
         n_classes=8, n_clusters_per_class=2, random_state=0), split 80/20 with random_state=0.

Learners, with the same hyper-parameters on both sides and 2 threads (n_jobs=2,
RAYON_NUM_THREADS=2): rf (100 trees), bag (10 full trees), ada (SAMME, 50 stumps, learning rate
1), tree (one full CART tree), gb (100 rounds, depth 6, eta 0.3; xgboost tree_method="hist",
max_bin 256; lightgbm num_leaves 63). Ours and the two Rust peers (smartcore's random forest,
100 trees, fitted on the first SMARTCORE_ROWS training rows only because it is slow;
linfa-trees' decision tree) run through the ml_bench example; the Python peers through this
script re-invoked with --peer. Each prints one JSON line: fit_s, accuracy, predict_row_us (median
single-row predict: ours over 5000 test rows, best of 3 passes; Python peers over PY_ROWS rows
with their fastest single-row call — predict() for scikit-learn, Booster.inplace_predict for
xgboost, Booster.predict for lightgbm), batch_rows_per_s (predict on the whole test split) and
peak_rss_mb (the subprocess's own peak RSS, data included). Ours also save the fitted model, and
a second ml_bench run loads it (--load) for model_mb (the resident growth from that load: the
model with its inference layouts) and file_mb (the saved file's size).

In the tables "x" columns say how many times faster lfdnav is than that row (fit time and
single-row time: theirs / ours; batch: ours / theirs), and "d acc" is lfdnav's test accuracy
minus theirs, in points.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time

N_JOBS = 2
SMARTCORE_ROWS = 5000
PY_ROWS = 50
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ML_BENCH = os.path.join(ROOT, "target", "release", "examples", "ml_bench")

GB = ["--n-estimators", "100", "--max-depth", "6", "--learning-rate", "0.3"]
# (learner, implementation, ml_bench arguments or a Python constructor evaluated with N_JOBS)
LEARNERS = [
    ("rf", "lfdnav", ["--model", "rf"]),
    ("rf", "scikit-learn", "sklearn.ensemble.RandomForestClassifier(n_estimators=100, n_jobs=N_JOBS, "
                           "random_state=0)"),
    ("rf", "smartcore", ["--model", "smartcore-rf", "--max-train", str(SMARTCORE_ROWS)]),
    ("bag", "lfdnav", ["--model", "bag"]),
    ("bag", "scikit-learn", "sklearn.ensemble.BaggingClassifier(sklearn.tree.DecisionTreeClassifier(), "
                            "n_estimators=10, n_jobs=N_JOBS, random_state=0)"),
    ("ada", "lfdnav", ["--model", "ada"]),
    ("ada", "scikit-learn", "sklearn.ensemble.AdaBoostClassifier(sklearn.tree.DecisionTreeClassifier("
                            "max_depth=1), n_estimators=50, learning_rate=1.0, random_state=0)"),
    ("tree", "lfdnav", ["--model", "tree"]),
    ("tree", "scikit-learn", "sklearn.tree.DecisionTreeClassifier(random_state=0)"),
    ("tree", "linfa-trees", ["--model", "linfa-tree"]),
    ("gb", "lfdnav", ["--model", "gb"] + GB),
    ("gb", "xgboost", "xgboost.XGBClassifier(n_estimators=100, max_depth=6, learning_rate=0.3, "
                      "tree_method='hist', max_bin=256, n_jobs=N_JOBS)"),
    ("gb", "lightgbm", "lightgbm.LGBMClassifier(n_estimators=100, max_depth=6, num_leaves=63, "
                       "learning_rate=0.3, n_jobs=N_JOBS, verbose=-1)"),
]
FEATURES = ["d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr"]


def write_split(X, y, out, stem, header):
    import numpy as np
    from sklearn.model_selection import train_test_split

    Xtr, Xte, ytr, yte = train_test_split(X, y, test_size=0.2, random_state=0)
    paths = os.path.join(out, f"{stem}_train.csv"), os.path.join(out, f"{stem}_test.csv")
    for path, X_, y_ in [(paths[0], Xtr, ytr), (paths[1], Xte, yte)]:
        np.savetxt(path, np.column_stack([X_, y_]), delimiter=",", header=",".join(header), comments="",
                   fmt=["%.9g"] * X.shape[1] + ["%d"])
    return paths


def make_mc(out):
    from sklearn.datasets import make_classification

    paths = os.path.join(out, "mc_train.csv"), os.path.join(out, "mc_test.csv")
    if all(os.path.exists(p) for p in paths):
        return paths
    X, y = make_classification(n_samples=200000, n_features=11, n_informative=8, n_redundant=2,
                               n_classes=8, n_clusters_per_class=2, random_state=0)
    return write_split(X.astype("float32"), y, out, "mc", [f"f{i}" for i in range(11)] + ["label"])


def make_demos(out, demos):
    import csv

    import numpy as np

    if not os.path.exists(demos):
        subprocess.run(["cargo", "run", "--release", "-p", "lfdnav-cli", "--", "demos", "--maps",
                        "maps/train", "--out", demos], cwd=ROOT, check=True)
    with open(demos, newline="") as f:
        rows = list(csv.DictReader(f))
    X = np.array([[float(r[c]) for c in FEATURES] for r in rows], dtype=np.float32)
    y = np.array([int(r["action"]) for r in rows])
    return write_split(X, y, out, "demos", FEATURES + ["action"])


def run_peer(index, train, test):
    """Runs inside the subprocess: fits and measures one Python peer, prints one JSON line."""
    import importlib
    import resource

    import numpy as np

    learner, impl, ctor = LEARNERS[index]
    scope = {"N_JOBS": N_JOBS}
    for name in ["sklearn.ensemble", "sklearn.tree", "xgboost", "lightgbm"]:
        if ctor.startswith(name.split(".")[0]):
            importlib.import_module(name)
    scope[ctor.split(".")[0]] = sys.modules[ctor.split(".")[0]]
    tr = np.loadtxt(train, delimiter=",", skiprows=1, dtype=np.float32)
    te = np.loadtxt(test, delimiter=",", skiprows=1, dtype=np.float32)
    classes, ytr = np.unique(tr[:, -1].astype(int), return_inverse=True)
    Xtr, Xte, yte = tr[:, :-1], te[:, :-1], te[:, -1].astype(int)
    model = eval(ctor, scope)
    t = time.perf_counter()
    model.fit(Xtr, ytr)
    fit_s = time.perf_counter() - t
    t = time.perf_counter()
    pred = classes[np.asarray(model.predict(Xte)).astype(int)]
    batch_s = time.perf_counter() - t
    if impl == "xgboost":
        one = model.get_booster().inplace_predict
    elif impl == "lightgbm":
        one = model.booster_.predict
    else:
        one = model.predict
    times = []
    for i in range(min(PY_ROWS, len(Xte))):
        row = Xte[i:i + 1]
        t = time.perf_counter()
        one(row)
        times.append((time.perf_counter() - t) * 1e6)
    times.sort()
    print(json.dumps({
        "model": f"{learner} {impl}", "fit_s": fit_s, "accuracy": float((pred == yte).mean()),
        "predict_row_us": times[len(times) // 2], "batch_rows_per_s": len(Xte) / batch_s,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "n_train": len(Xtr), "n_test": len(Xte),
    }))


def last_json(cmd, env=None):
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        sys.stderr.write(res.stderr)
        return None
    return json.loads(res.stdout.strip().splitlines()[-1])


def versions():
    import importlib.metadata as md

    def v(p):
        try:
            return md.version(p)
        except md.PackageNotFoundError:
            return "missing"

    lock = open(os.path.join(ROOT, "Cargo.lock")).read()

    def crate(name):
        at = lock.find(f'name = "{name}"\nversion = "')
        return lock[at:].split('"')[3] if at >= 0 else "?"

    return (f"Python {platform.python_version()}, scikit-learn {v('scikit-learn')}, xgboost {v('xgboost')}, "
            f"lightgbm {v('lightgbm')}, numpy {v('numpy')}; smartcore {crate('smartcore')}, "
            f"linfa-trees {crate('linfa-trees')}")


def table(title, results):
    def g(d, k):
        return d[k] if d else float("nan")

    def opt(d, k):
        return f"{d[k]:.1f}" if d and d.get(k) is not None else ""

    head = ("learner", "implementation", "train rows", "fit s", "fit x", "test acc %", "d acc pt",
            "row us", "row x", "batch rows/s", "batch x", "peak MB", "model MB", "file MB")
    lines = [f"**{title}**", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    ours = {}
    for (learner, impl, _), r in results:
        if impl == "lfdnav":
            ours[learner] = r
    for (learner, impl, _), r in results:
        o = ours.get(learner)
        mine = impl == "lfdnav"
        cells = [learner, impl, f"{g(r, 'n_train'):.0f}", f"{g(r, 'fit_s'):.2f}",
                 "" if mine else f"{g(r, 'fit_s') / g(o, 'fit_s'):.1f}",
                 f"{100 * g(r, 'accuracy'):.2f}",
                 "" if mine else f"{100 * (g(o, 'accuracy') - g(r, 'accuracy')):+.2f}",
                 f"{g(r, 'predict_row_us'):,.1f}",
                 "" if mine else f"{g(r, 'predict_row_us') / g(o, 'predict_row_us'):,.0f}",
                 f"{g(r, 'batch_rows_per_s'):,.0f}",
                 "" if mine else f"{g(o, 'batch_rows_per_s') / g(r, 'batch_rows_per_s'):.1f}",
                 f"{g(r, 'peak_rss_mb'):.0f}", opt(r, "model_mb"), opt(r, "file_mb")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="/tmp/lfdnav-bench", help="folder of the split CSVs")
    ap.add_argument("--demos", default="/tmp/demos.csv", help="demonstrations CSV (made if missing)")
    ap.add_argument("--sets", default="demos,mc", help="comma-separated: demos, mc")
    ap.add_argument("--only", help="comma-separated learners (rf, bag, ada, tree, gb)")
    ap.add_argument("--impl", help="comma-separated implementations (lfdnav, scikit-learn, smartcore, "
                                   "linfa-trees, xgboost, lightgbm)")
    ap.add_argument("--bench-bin", help="an ml_bench binary to run instead of building the checkout's")
    ap.add_argument("--keep-models", action="store_true", help="keep our saved models in --out")
    ap.add_argument("--peer", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--train", help=argparse.SUPPRESS)
    ap.add_argument("--test", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.peer is not None:
        return run_peer(args.peer, args.train, args.test)
    os.makedirs(args.out, exist_ok=True)
    bench = args.bench_bin or ML_BENCH
    if not args.bench_bin:
        # A stale binary would measure other code than the checkout's.
        subprocess.run(["cargo", "build", "--release", "-p", "lfdnav-ml", "--example", "ml_bench"],
                       cwd=ROOT, check=True)
    only = set(args.only.split(",")) if args.only else None
    impls = set(args.impl.split(",")) if args.impl else None
    env = dict(os.environ, RAYON_NUM_THREADS=str(N_JOBS))
    titles = {"demos": "expert demonstrations (maps/train), 80/20 split",
              "mc": "make_classification 200k x 11, 8 classes, 80/20 split"}
    print(versions())
    for name in args.sets.split(","):
        train, test = make_demos(args.out, args.demos) if name == "demos" else make_mc(args.out)
        results = []
        for i, spec in enumerate(LEARNERS):
            if (only and spec[0] not in only) or (impls and spec[1] not in impls):
                continue
            if isinstance(spec[2], list):
                if spec[1] != "lfdnav":
                    r = last_json([bench, train, "--test", test] + spec[2], env)
                else:
                    saved = os.path.join(args.out, f"{name}_{spec[0]}.json")
                    r = last_json([bench, train, "--test", test, "--save", saved] + spec[2], env)
                    loaded = last_json([bench, train, "--test", test, "--load", saved], env)
                    if os.path.exists(saved) and not args.keep_models:
                        os.remove(saved)
                    if r and loaded:
                        r["model_mb"], r["file_mb"] = loaded["model_mb"], loaded["file_mb"]
            else:
                r = last_json([sys.executable, os.path.abspath(__file__), "--peer", str(i),
                               "--train", train, "--test", test], env)
            print(json.dumps({"set": name, "learner": spec[0], "implementation": spec[1], "result": r}),
                  file=sys.stderr, flush=True)
            results.append((spec, r))
        print()
        print(table(titles[name], results), flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Golden files for the XGBoost JSON loader of lfdnav-ml.

Run without arguments: creates (or reuses) virtual environments OUTSIDE the repository, one per
XGBoost major version, and runs itself inside each with `--emit DIR`:

    /work/wt/venv-xgb1  xgboost>=1.7,<2 (numpy<2)
    /work/wt/venv-xgb2  xgboost>=2,<3
    /work/wt/venv-xgb3  xgboost>=3

(`XGB_VENV_ROOT` overrides /work/wt.) Each emits, under crates/lfdnav-ml/tests/data/xgboost/vN/,
one `NAME.model.json` (Booster.save_model) and one `NAME.expected.json` with the inputs (null =
NaN), XGBoost's own `output_margin=True` margins and its probabilities / values. The Rust test
`tests/xgboost_golden.rs` reads only these files.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "crates" / "lfdnav-ml" / "tests" / "data" / "xgboost"
VENVS = {
    "v1": ["xgboost>=1.7,<2", "numpy<2", "pandas<2.2"],
    "v2": ["xgboost>=2,<3", "numpy", "pandas"],
    "v3": ["xgboost>=3", "numpy", "pandas"],
}


def driver():
    base = Path(os.environ.get("XGB_VENV_ROOT", "/work/wt"))
    for tag, reqs in VENVS.items():
        venv = base / f"venv-xgb{tag[1:]}"
        py = venv / "bin" / "python"
        if not py.exists():
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", *reqs], check=True)
        subprocess.run([str(py), __file__, "--emit", str(OUT / tag)], check=True)


def data(rng, n, n_features, n_classes, nan_frac):
    import numpy as np

    x = rng.normal(size=(n, n_features)).astype(np.float32)
    w = rng.normal(size=(n_features, n_classes))
    y = np.argmax(x @ w + 0.5 * rng.normal(size=(n, n_classes)), axis=1)
    mask = rng.random(size=x.shape) < nan_frac
    x[mask] = np.nan
    return x, y


def as_list(a):
    import numpy as np

    return [[None if np.isnan(v) else float(v) for v in row] for row in np.asarray(a, dtype=np.float64)]


def emit(out_dir):
    import numpy as np
    import xgboost as xgb

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(7)
    major = int(xgb.__version__.split(".")[0])

    def save(name, booster, x_test, objective, n_classes):
        booster.save_model(str(out_dir / f"{name}.model.json"))
        d = xgb.DMatrix(x_test, missing=np.nan)
        margin = booster.predict(d, output_margin=True).reshape(len(x_test), -1)
        pred = booster.predict(d).reshape(len(x_test), -1)
        expected = {
            "xgboost_version": xgb.__version__,
            "objective": objective,
            "n_classes": n_classes,
            "inputs": as_list(x_test),
            "margin": as_list(margin),
            "prediction": as_list(pred),
        }
        with open(out_dir / f"{name}.expected.json", "w") as f:
            json.dump(expected, f)

    def train(params, x, y, rounds):
        p = {"tree_method": "hist", "seed": 0, "nthread": 1, **params}
        return xgb.train(p, xgb.DMatrix(x, label=y, missing=np.nan), num_boost_round=rounds)

    x, y = data(rng, 400, 11, 8, 0.1)
    xt, _ = data(rng, 40, 11, 8, 0.15)
    b = train({"objective": "multi:softprob", "num_class": 8, "max_depth": 3, "eta": 0.3}, x, y, 5)
    save("softprob8", b, xt, "multi:softprob", 8)

    x3, y3 = data(rng, 300, 11, 3, 0.05)
    xt3, _ = data(rng, 30, 11, 3, 0.1)
    b = train({"objective": "multi:softmax", "num_class": 3, "max_depth": 3}, x3, y3, 4)
    save("softmax3", b, xt3, "multi:softmax", 3)

    x2, y2 = data(rng, 300, 11, 2, 0.1)
    xt2, _ = data(rng, 30, 11, 2, 0.1)
    b = train({"objective": "binary:logistic", "max_depth": 3}, x2, y2, 5)
    save("binary", b, xt2, "binary:logistic", 2)
    b = train({"objective": "binary:logistic", "max_depth": 2, "base_score": 0.2}, x2, y2, 3)
    save("binary_base_score", b, xt2, "binary:logistic", 2)

    yr = np.nan_to_num(x2[:, 0]) * 2.0 - np.nan_to_num(x2[:, 1]) + rng.normal(size=len(x2)) * 0.1
    b = train({"objective": "reg:squarederror", "max_depth": 3, "base_score": 1.5}, x2, yr, 5)
    save("regression", b, xt2, "reg:squarederror", 0)

    b = train(
        {"booster": "dart", "objective": "multi:softprob", "num_class": 3, "max_depth": 2,
         "rate_drop": 0.5, "skip_drop": 0.0},
        x3, y3, 6,
    )
    save("dart3", b, xt3, "multi:softprob", 3)

    if major >= 2:
        import pandas as pd

        df = pd.DataFrame(np.nan_to_num(x2[:, :3]), columns=["a", "b", "c"])
        df["cat"] = pd.Categorical(rng.integers(0, 4, size=len(df)))
        yc = (df["cat"].cat.codes.to_numpy() % 2 == 1).astype(int)
        dm = xgb.DMatrix(df, label=yc, enable_categorical=True)
        b = xgb.train({"tree_method": "hist", "objective": "binary:logistic", "max_depth": 3,
                       "max_cat_to_onehot": 1}, dm, num_boost_round=3)
        b.save_model(str(out_dir / "categorical.model.json"))
    print(f"xgboost {xgb.__version__}: wrote {out_dir}")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--emit":
        emit(sys.argv[2])
    else:
        driver()

"""Shared fixtures: small demonstration data sets and the repository paths."""
import os
import shutil
import pathlib

import numpy as np
import pytest

import lfdnav

REPO = pathlib.Path(__file__).resolve().parents[3]
MAPS = REPO / "maps"
XGBOOST_DATA = REPO / "crates" / "lfdnav-ml" / "tests" / "data" / "xgboost" / "v1"


@pytest.fixture(scope="session")
def validation():
    return lfdnav.validation_maps()


@pytest.fixture(scope="session")
def val_demos(validation):
    """The expert's demonstrations on the 80 validation routes (a few thousand rows)."""
    return lfdnav.demos(validation)


@pytest.fixture(scope="session")
def model_file(tmp_path_factory, val_demos):
    """A small paper-features forest (3 trees) trained on the validation demonstrations, saved
    with its sonar range (10): the model the navigator, node and bag tests drive by."""
    X, y = val_demos
    rf = lfdnav.RandomForestClassifier(n_estimators=3, random_state=0).fit(X, y)
    path = tmp_path_factory.mktemp("forest") / "rf.json"
    rf.save(str(path), sonar_range=10)
    return path


@pytest.fixture(scope="session")
def blobs():
    """A small, well separated 3-class problem."""
    rng = np.random.RandomState(0)
    centres = np.array([[0.0, 0.0], [4.0, 4.0], [0.0, 5.0]])
    X = np.vstack([c + rng.randn(40, 2) for c in centres])
    y = np.repeat([0, 1, 2], 40)
    return X, y


def lfdnav_binary():
    """The `lfdnav` binary: $LFDNAV_BIN, else target/release or target/debug of the workspace."""
    env = os.environ.get("LFDNAV_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "lfdnav"
        if p.exists():
            return p
    return None


#: With this environment variable set (CI sets it), a skipped test fails the run: the CLI,
#: gymnasium and Ray suites skip silently in a bare local ``pytest``, never in CI.
NO_SKIPS = "LFDNAV_NO_SKIPS"


def _fail_skip(report):
    if os.environ.get(NO_SKIPS) and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
        report.outcome = "failed"
        report.longrepr = f"skipped with {NO_SKIPS} set: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_skip(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_skip(outcome.get_result())


@pytest.fixture(scope="module")
def small_maps(tmp_path_factory):
    """A map folder, made once per test module, with `train/` (12 training maps, 5 routes each)
    and `validation/` (4 validation maps, their 8 routes)."""
    root = tmp_path_factory.mktemp("maps")
    train = [f"{c}_{i:03d}.png" for c in ("easy", "medium", "hard") for i in range(1, 5)]
    copy_subset(MAPS / "train", root / "train", train, 5)
    copy_subset(MAPS / "validation", root / "validation", ["easy_01.png", "medium_01.png", "hard_01.png", "empty.png"], 2)
    return root


def copy_subset(src, dst, maps, routes_per_map):
    """`maps` of the folder `src` with their first routes, as a map folder `dst`."""
    dst.mkdir(parents=True)
    lines = (src / "routes.csv").read_text().splitlines()
    kept, count = [lines[0]], {}
    for line in lines[1:]:
        name = line.split(",")[0]
        if name in maps and count.get(name, 0) < routes_per_map:
            count[name] = count.get(name, 0) + 1
            kept.append(line)
    (dst / "routes.csv").write_text("\n".join(kept) + "\n")
    for m in maps:
        shutil.copy(src / m, dst / m)

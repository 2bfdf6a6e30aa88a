"""examples/ray_sweep.py on a local Ray (2 CPUs): the summary of 2 seeds as Ray tasks equals what
`lfdnav reproduce --seeds 2` writes, and a grid of settings writes one summary per setting."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

from conftest import MAPS, copy_subset, lfdnav_binary

pytest.importorskip("ray", reason="the ray extra: pip install 'lfdnav[ray]'")
BIN = lfdnav_binary()
SWEEP = pathlib.Path(__file__).resolve().parents[1] / "examples" / "ray_sweep.py"


def untimed(v):
    """`v` without its timings (wall times differ run to run)."""
    if isinstance(v, dict):
        return {k: untimed(x) for k, x in v.items() if k not in ("te_s", "total_s")}
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    root = tmp_path_factory.mktemp("maps")
    copy_subset(MAPS / "train", root / "train", [f"{c}_{i:03d}.png" for c in ("easy", "hard") for i in (1, 2)], 4)
    copy_subset(MAPS / "validation", root / "validation", ["easy_01.png", "hard_01.png"], 2)
    return root


def sweep(out, maps, *extra):
    args = [sys.executable, str(SWEEP), "--seeds", "2", "--dagger-rounds", "0", "--num-cpus", "2",
            "--option", f"maps={json.dumps(str(maps))}", "--option", "selection_maps=1", "--out", str(out), *extra]
    return subprocess.run(args, capture_output=True, text=True, timeout=600)


@pytest.mark.skipif(BIN is None, reason="no lfdnav binary (set LFDNAV_BIN or cargo build -p lfdnav-cli)")
def test_two_seeds_on_ray_equal_the_command(maps, tmp_path):
    r = sweep(tmp_path / "ray", maps, "--set", "n_estimators=3")
    assert r.returncode == 0, r.stderr[-3000:]
    assert "selected TR" in r.stdout
    cli = subprocess.run([str(BIN), "reproduce", "--seeds", "2", "--maps", str(maps), "--dagger-rounds", "0",
                          "--set", "n_estimators=3", "--selection-maps", "1", "--out", str(tmp_path / "cli"), "--quiet"],
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    ours = json.loads((tmp_path / "ray" / "summary.json").read_text())
    theirs = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert ours["seeds"] == [0, 1] and len(ours["models"]) == 26
    assert untimed(ours) == untimed(theirs)
    assert (tmp_path / "ray" / "summary.csv").read_text().splitlines()[0] == (tmp_path / "cli" / "summary.csv").read_text().splitlines()[0]


def test_a_grid_writes_one_summary_per_setting_and_bad_options_fail_before_ray(maps, tmp_path):
    r = sweep(tmp_path / "grid", maps, "--set", "n_estimators=2,3")
    assert r.returncode == 0, r.stderr[-3000:]
    for label in ("n_estimators-2", "n_estimators-3"):
        assert json.loads((tmp_path / "grid" / label / "summary.json").read_text())["seeds"] == [0, 1]
    r = sweep(tmp_path / "bad", maps, "--option", "trees=4")
    assert r.returncode != 0 and "trees" in r.stderr


def test_a_failing_cell_is_retried_recorded_and_the_others_summarised(maps, tmp_path):
    r = sweep(tmp_path / "fail", maps, "--set", "n_estimators=3,0", "--retries", "1")
    assert r.returncode == 1, r.stderr[-3000:]
    lines = [json.loads(l) for l in (tmp_path / "fail" / "runs.jsonl").read_text().splitlines()]
    bad = [l for l in lines if l["setting"] == "n_estimators-0"]
    assert len(bad) == 2 and all("error" in l and "n_estimators" in l["error"] for l in bad), bad
    good = [l for l in lines if l["setting"] == "n_estimators-3"]
    assert len(good) == 2 and all("record" in l for l in good)
    assert json.loads((tmp_path / "fail" / "n_estimators-3" / "summary.json").read_text())["seeds"] == [0, 1]
    assert not (tmp_path / "fail" / "n_estimators-0" / "summary.json").exists()
    assert "n_estimators-0 seed 0 failed" in r.stderr and "done; selected TR so far" in r.stdout


@pytest.mark.skipif(BIN is None, reason="no lfdnav binary (set LFDNAV_BIN or cargo build -p lfdnav-cli)")
def test_resume_after_killing_the_driver_skips_the_finished_tasks(maps, tmp_path):
    import signal
    import time

    out = tmp_path / "killed"
    args = [sys.executable, str(SWEEP), "--seeds", "2", "--dagger-rounds", "0", "--num-cpus", "1",
            "--option", f"maps={json.dumps(str(maps))}", "--option", "selection_maps=1", "--set", "n_estimators=3",
            "--out", str(out)]
    driver = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    runs = out / "runs.jsonl"
    t = time.time()
    while not (runs.exists() and runs.read_text().count("\n") >= 1):
        assert driver.poll() is None, "the sweep ended before it was killed"
        assert time.time() - t < 300
        time.sleep(0.05)
    os.killpg(driver.pid, signal.SIGKILL)  # the driver and the local Ray it started
    driver.wait()
    first = json.loads(runs.read_text().splitlines()[0])
    r = sweep(out, maps, "--set", "n_estimators=3")
    assert r.returncode != 0 and "--resume" in r.stderr
    r = sweep(out, maps, "--set", "n_estimators=3", "--resume")
    assert r.returncode == 0, r.stderr[-3000:]
    assert f"seed {first['seed']}: reused from" in r.stderr
    lines = runs.read_text().splitlines()
    assert len(lines) == 2 and json.loads(lines[0]) == first, "the finished task was not run again"
    cli = subprocess.run([str(BIN), "reproduce", "--seeds", "2", "--maps", str(maps), "--dagger-rounds", "0",
                          "--set", "n_estimators=3", "--selection-maps", "1", "--out", str(tmp_path / "cli"), "--quiet"],
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    assert untimed(json.loads((out / "summary.json").read_text())) == untimed(
        json.loads((tmp_path / "cli" / "summary.json").read_text()))


def test_bad_sweep_flags_and_journals_fail_before_any_task(maps, tmp_path):
    r = sweep(tmp_path / "r1", maps, "--retries", "-1")
    assert r.returncode != 0 and "--retries -1" in r.stderr
    r = sweep(tmp_path / "r2", maps, "--retries", "100000")
    assert r.returncode != 0 and "--retries 100000" in r.stderr
    r = sweep(tmp_path / "r3", maps, "--resume")
    assert r.returncode != 0 and "--resume: no" in r.stderr
    (tmp_path / "r4").mkdir()
    (tmp_path / "r4" / "runs.jsonl").write_text("garbage\n")
    r = sweep(tmp_path / "r4", maps, "--resume")
    assert r.returncode != 0 and "runs.jsonl:1: not a line of a ray_sweep.py journal" in r.stderr

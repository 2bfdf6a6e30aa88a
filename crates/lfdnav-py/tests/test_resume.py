"""lfdnav.reproduce_seeds: a multi-seed run that keeps each finished seed in a journal beside
`out`; killed (SIGKILL) or interrupted (Ctrl-C) after its first seed, `resume=True` reuses that
seed (its record byte for byte, the log says so) and ends with the summary an uninterrupted run
writes, the command's own bytes; other settings, a missing journal and a forgotten `resume` are
errors naming the keyword."""
import json
import logging
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import lfdnav
from conftest import lfdnav_binary

BIN = lfdnav_binary()
needs_bin = pytest.mark.skipif(BIN is None, reason="no lfdnav binary (set LFDNAV_BIN or cargo build -p lfdnav-cli)")

# A cheap pipeline (no DAgger rows, no selection maps) on the small maps (conftest): under a second a seed, long
# enough for a kill to land between two seeds.
FAST = {"dagger_rounds": 0, "selection_maps": 0}
FAST_FLAGS = ["--dagger-rounds", "0", "--selection-maps", "0", "--quiet"]

RUN = textwrap.dedent("""
    import json, os, signal, sys, time
    import lfdnav
    out, maps, settings = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    # A shell that starts a job in the background hands it SIGINT ignored: install the handler.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        lfdnav.reproduce_seeds(3, out, maps=maps, **settings)
        print("finished")
    except KeyboardInterrupt:
        print("interrupted", time.perf_counter())
    sys.stdout.flush()
    os._exit(0)  # do not wait for the abandoned work
""")


@pytest.fixture(scope="module")
def whole(small_maps, tmp_path_factory):
    """An uninterrupted 3-seed run, for comparison."""
    out = tmp_path_factory.mktemp("whole") / "results"
    return out, lfdnav.reproduce_seeds(3, out, maps=small_maps, **FAST)


def journal_of(out):
    return out.parent / f".{out.name}.lfdnav-journal"


def start_and_wait_for_first_seed(out, maps):
    """Starts a 3-seed run in a subprocess and returns it once its journal holds its first seed."""
    child = subprocess.Popen([sys.executable, "-c", RUN, str(out), str(maps), json.dumps(FAST)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return wait_for_first_seed(child, out)


def wait_for_first_seed(child, out):
    """Returns `child` once the journal of its run into `out` holds its first seed."""
    lines = journal_of(out) / "journal.jsonl"
    t = time.monotonic()
    while not (lines.exists() and len(lines.read_text().splitlines()) >= 2):
        assert child.poll() is None, f"the run ended before its first seed: {child.communicate()}"
        assert time.monotonic() - t < 120, "no seed finished"
        time.sleep(0.02)
    return child


def untimed_summary(v):
    """`v` without its timings: TE is wall time, as are `total_s` and µs per step."""
    if isinstance(v, dict):
        return {k: untimed_summary(x) for k, x in v.items() if not (k.endswith("_s") or k.endswith("us_per_step"))}
    if isinstance(v, list):
        return [untimed_summary(x) for x in v]
    return v


def untimed_csv(text):
    """`summary.csv` with its TE columns (wall time) blanked."""
    rows = [line.split(",") for line in text.splitlines()]
    timed = [i for i, name in enumerate(rows[0]) if name.startswith("te_s")]
    return [[("" if i in timed else x) for i, x in enumerate(r)] for r in rows]


def test_the_run_writes_the_outputs_and_removes_its_journal(whole):
    out, res = whole
    assert not journal_of(out).exists(), "the journal goes once the outputs are in place"
    assert res.reused == [] and [r["seed"] for r in res.results] == [0, 1, 2]
    assert json.loads((out / "summary.json").read_text()) == res.summary
    assert (out / "summary.csv").read_text() == res.csv
    assert res.summary["seeds"] == [0, 1, 2]
    for r in res.results:
        assert json.loads((out / f"seed-{r['seed']}" / "results.json").read_text()) == r
    # The summary of the records is the run's.
    again = lfdnav.summarize(res.results)
    assert untimed_summary(again.summary) == untimed_summary(res.summary) and again.csv == res.csv
    assert "te_s" in res.summary["models"][0], "the timings the comparisons leave out are there"


@needs_bin
def test_the_summary_is_the_command_s(whole, small_maps, tmp_path):
    out, res = whole
    cli = tmp_path / "cli"
    subprocess.run([str(BIN), "reproduce", "--seeds", "3", "--out", cli, "--maps", small_maps, *FAST_FLAGS],
                   check=True, capture_output=True)
    assert untimed_csv((cli / "summary.csv").read_text()) == untimed_csv((out / "summary.csv").read_text())
    ours, theirs = (json.loads((d / "summary.json").read_text()) for d in (out, cli))
    assert untimed_summary(ours) == untimed_summary(theirs)


def test_a_killed_run_resumes_from_its_journal(whole, small_maps, tmp_path, caplog):
    out = tmp_path / "results"
    child = start_and_wait_for_first_seed(out, small_maps)
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert not out.exists(), "the staged outputs were not swapped in"
    kept = (journal_of(out) / "seed-0" / "results.json").read_bytes()

    # (d) Without resume, the run says a journal exists and how to continue it.
    with pytest.raises(ValueError, match=r"^resume not given, but .* continue it with `resume`"):
        lfdnav.reproduce_seeds(3, out, maps=small_maps, **FAST)
    # (b) Other settings are refused, naming the setting that differs.
    other = dict(FAST, set=["n_estimators=4"])
    with pytest.raises(ValueError, match=r'^set \["n_estimators=4"\]: the journal .* was written with \[\]'):
        lfdnav.reproduce_seeds(3, out, resume=True, maps=small_maps, **other)

    with caplog.at_level(logging.INFO, logger="lfdnav"):
        res = lfdnav.reproduce_seeds(3, out, resume=True, maps=small_maps, **FAST)
    assert "seed 0: reused from the journal" in caplog.text
    assert res.reused[:1] == [0]
    assert (out / "seed-0" / "results.json").read_bytes() == kept, "seed 0 was not rerun"
    assert res.results[0] == json.loads(kept)
    assert untimed_summary(res.summary) == untimed_summary(whole[1].summary)
    assert untimed_csv(res.csv) == untimed_csv(whole[1].csv)
    assert not journal_of(out).exists()


@needs_bin
def test_each_front_end_continues_the_other_s_killed_run(whole, small_maps, tmp_path):
    # Python killed, the command continues.
    out = tmp_path / "from_python"
    child = start_and_wait_for_first_seed(out, small_maps)
    child.send_signal(signal.SIGKILL)
    child.wait()
    kept = (journal_of(out) / "seed-0" / "results.json").read_bytes()
    o = subprocess.run([str(BIN), "reproduce", "--seeds", "3", "--out", out, "--maps", small_maps, *FAST_FLAGS,
                        "--resume"], capture_output=True, text=True)
    assert o.returncode == 0, o.stderr
    assert (out / "seed-0" / "results.json").read_bytes() == kept, "seed 0 was run again"
    assert not (out / "seed-0" / "tr_per_model.png").exists() and (out / "seed-1" / "tr_per_model.png").exists(), \
        "the seed Python ran has no figures; the command's have"
    summary = json.loads((out / "summary.json").read_text())
    assert untimed_summary(summary) == untimed_summary(whole[1].summary)
    assert not journal_of(out).exists()

    # The command killed after its first seed, Python continues.
    out = tmp_path / "from_command"
    child = subprocess.Popen([str(BIN), "reproduce", "--seeds", "3", "--out", out, "--maps", small_maps,
                              *FAST_FLAGS], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_first_seed(child, out).kill()
    child.wait()
    kept = (journal_of(out) / "seed-0" / "results.json").read_bytes()
    res = lfdnav.reproduce_seeds(3, out, resume=True, maps=small_maps, **FAST)
    assert res.reused[:1] == [0] and (out / "seed-0" / "results.json").read_bytes() == kept
    assert (out / "seed-0" / "tr_per_model.png").exists(), "the command's seed keeps its figures"
    assert untimed_summary(res.summary) == untimed_summary(whole[1].summary)
    for f in ("table2.csv", "table3.csv", "training.csv", "timing.json", "results.json"):
        assert (out / "seed-2" / f).exists(), f
    assert "lfdnav.reproduce_seeds([0, 1, 2]" in (out / "results.md").read_text()


def test_ctrl_c_stops_the_run_and_keeps_the_finished_seeds(small_maps, tmp_path):
    out = tmp_path / "results"
    child = start_and_wait_for_first_seed(out, small_maps)
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=60)
    word, *_ = stdout.split() or ["nothing"]
    assert word == "interrupted", (stdout, stderr)
    assert time.perf_counter() - sent < 5, "stopped within a second or so of the signal"
    lines = (journal_of(out) / "journal.jsonl").read_text().splitlines()
    assert json.loads(lines[1])["seed"] == 0 and not out.exists()
    # The journal is whole: a resume accepts it (and is refused only for the wrong settings).
    with pytest.raises(ValueError, match="^dagger_rounds 1: the journal"):
        lfdnav.reproduce_seeds(3, out, resume=True, maps=small_maps, **dict(FAST, dagger_rounds=1))


def test_bad_arguments_name_their_keyword(tmp_path, small_maps):
    # (c) resume without a journal.
    with pytest.raises(ValueError, match=r"^resume: no journal of an unfinished run into .*nothing"):
        lfdnav.reproduce_seeds(2, tmp_path / "nothing", resume=True, maps=small_maps, **FAST)
    assert not (tmp_path / "nothing").exists()
    with pytest.raises(ValueError, match=r"^seeds 0: given twice"):
        lfdnav.reproduce_seeds([0, 0], tmp_path / "twice", maps=small_maps, **FAST)
    with pytest.raises(ValueError, match=r'^seeds "0": give between 1'):
        lfdnav.reproduce_seeds(0, tmp_path / "none")
    with pytest.raises(ValueError, match=r"^seeds -1"):
        lfdnav.reproduce_seeds([-1], tmp_path / "negative")
    with pytest.raises(TypeError, match="seeds"):
        lfdnav.reproduce_seeds(1.5, tmp_path / "float")
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(ValueError, match=r"^out .*file: is a file"):
        lfdnav.reproduce_seeds(2, tmp_path / "file", maps=small_maps, **FAST)
    with pytest.raises(TypeError, match="out"):
        lfdnav.reproduce_seeds(2, 3)
    with pytest.raises(TypeError, match="resume"):
        lfdnav.reproduce_seeds(2, tmp_path / "r", resume="yes")
    with pytest.raises(TypeError, match="unexpected keyword argument 'seed'"):
        lfdnav.reproduce_seeds(2, tmp_path / "seed", seed=1)
    with pytest.raises(TypeError, match="sed"):
        lfdnav.reproduce_seeds(2, tmp_path / "sed", sed=1)
    assert os.listdir(tmp_path) == ["file"], "nothing is left behind by a refused call"

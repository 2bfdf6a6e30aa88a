"""Ctrl-C interrupts a long Rust call (it runs off the interpreter, which keeps handling signals)."""
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import os, signal, threading, time
    import numpy as np
    import lfdnav
    {setup}
    # A shell that starts a job in the background hands it SIGINT ignored, and then Python
    # installs no KeyboardInterrupt handler: install it, as an interactive session has it.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    t0 = time.perf_counter()
    try:
        {call}
        print("finished", time.perf_counter() - t0)
    except KeyboardInterrupt:
        print("interrupted", time.perf_counter() - t0)
    os._exit(0)  # do not wait for the abandoned work
""")

FIT_SETUP = "X, y = lfdnav.demos(lfdnav.validation_maps()); X, y = np.tile(X, (4, 1)), np.tile(y, 4)"


@pytest.mark.parametrize("setup, call", [
    (FIT_SETUP, "lfdnav.RandomForestClassifier(n_estimators=20000).fit(X, y)"),
    ("", "lfdnav.reproduce(dagger_rounds=0)"),
], ids=["fit", "reproduce"])
def test_ctrl_c_interrupts_a_long_call(setup, call):
    script = SCRIPT.format(setup=setup, call=call)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    word, seconds = out.stdout.split()
    assert word == "interrupted", out
    assert float(seconds) < 1.5, "within a second of the signal (sent at 0.5 s)"

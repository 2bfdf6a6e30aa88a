#!/usr/bin/env bash
# Builds the lfdnav wheel (maturin, release; after scripts/test.sh's build it compiles only PyO3 and
# the bindings, reusing that build's lfdnav-core, lfdnav-ml and lfdnav: Cargo.toml of this crate),
# installs it with its `test` extra into a fresh virtual environment in a temporary folder, and runs
# the pytest suite there on 2 workers (pytest-xdist, a test file to a worker) against the installed
# package (with the `ray`, `minari` and `ros` extras, so those suites run), with the `lfdnav`
# binary the CLI-equality tests run ($LFDNAV_BIN, or built here).
# Then the benchmark guard (scripts/bench_guard.py): speed ratios measured in one run against their
# recorded values in scripts/bench_ratios.json, failing when one falls to half.
# Exits non-zero on any failure. Called by `.ci/run`.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
python="${PYTHON:-python3}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

if command -v maturin >/dev/null 2>&1; then
    maturin=maturin
else
    "$python" -m venv "$tmp/build"
    "$tmp/build/bin/pip" install -q "maturin>=1.5,<2"
    maturin="$tmp/build/bin/maturin"
fi

echo "== building the wheel"
"$maturin" build --release -m "$here/Cargo.toml" -o "$tmp/wheels" 2>&1 | tee "$tmp/wheel.log"
wheel="$(ls "$tmp"/wheels/lfdnav-*.whl)"
# After scripts/test.sh's build the crates below the bindings are fresh; compiled again, their
# features differ between the two builds (the list in Cargo.toml of this crate is out of date).
if [[ -n "${LFDNAV_BIN:-}" ]] && grep -qE "Compiling lfdnav(-core|-ml)? v" "$tmp/wheel.log"; then
    echo "note: the wheel compiled $(sed -nE 's/.*Compiling (lfdnav(-core|-ml)?) v.*/\1/p' "$tmp/wheel.log" | tr '\n' ' ')again:" \
        "its features differ from the test build's (cargo tree -e features; crates/lfdnav-py/Cargo.toml)"
fi
# The CLI-equality tests run the `lfdnav` binary: $LFDNAV_BIN when it exists (scripts/test.sh's
# test build made it), else built here.
if [[ -z "${LFDNAV_BIN:-}" || ! -x "$LFDNAV_BIN" ]]; then
    echo "== building the lfdnav binary (for the CLI-equality tests)"
    (cd "$root" && cargo build --release --quiet -p lfdnav-cli)
    LFDNAV_BIN="$root/target/release/lfdnav"
fi
# The ROS 2 node test's node: $LFDNAV_ROS_BIN when it exists, else built here.
if [[ -z "${LFDNAV_ROS_BIN:-}" || ! -x "$LFDNAV_ROS_BIN" ]]; then
    echo "== building the lfdnav-ros node (for the ROS 2 node test)"
    (cd "$root" && cargo build --release --quiet -p lfdnav-ros)
    LFDNAV_ROS_BIN="$root/target/release/lfdnav-ros"
fi

echo "== installing $(basename "$wheel") into a fresh venv"
"$python" -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install -q "${wheel}[test,ray,minari,ros]"

echo "== pytest"
cd "$tmp"
# Two workers (the CI machine's cores), each given whole test files (--dist loadfile): a module's
# fixtures are made once, and the ROS 2 node test's DDS domain is its worker's alone.
LFDNAV_NO_SKIPS=1 LFDNAV_BIN="$LFDNAV_BIN" LFDNAV_ROS_BIN="$LFDNAV_ROS_BIN" "$tmp/venv/bin/python" -m pytest -q -p no:cacheprovider \
    -n 2 --dist loadfile "$here/tests"

echo "== bench guard (ratios against scripts/bench_ratios.json)"
"$tmp/venv/bin/python" "$root/scripts/bench_guard.py" --require-all

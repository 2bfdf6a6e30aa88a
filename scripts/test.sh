#!/usr/bin/env bash
# Every test of the project, built once in the release profile (the Rust suites, the examples and
# the command the end-to-end tests run share its artefacts; the wheel reuses its lfdnav-core,
# lfdnav-ml and lfdnav and builds PyO3 and the bindings): the Rust workspace's
# unit, integration and end-to-end tests (cargo-nextest when installed, else cargo test), its doc
# tests (the ml crate's linfa interop with them), the front page's example and own_robot (each asserts its result), then
# the Python wheel's pytest suite in a fresh virtual environment and the benchmark guard.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() { echo "== $1 (${SECONDS} s so far)"; }

# One build of every binary, test and example (the end-to-end tests run `lfdnav`: tests/src/lib.rs
# reads LFDNAV_BIN; the benchmark guard runs the policy_floor example it built), with the ml crate's
# linfa interop, so the runs below build nothing more of the workspace.
export LFDNAV_BIN="$PWD/target/release/lfdnav"
# The ROS 2 node the Python suite's robot talks to over DDS (crates/lfdnav-py/tests/test_ros_node.py).
export LFDNAV_ROS_BIN="$PWD/target/release/lfdnav-ros"
export LFDNAV_POLICY_FLOOR="$PWD/target/release/examples/policy_floor"
features=(--features lfdnav-ml/linfa)
stage "Rust build"
cargo build --release --workspace --bins --tests --examples "${features[@]}"
stage "Rust tests"
if cargo nextest --version >/dev/null 2>&1; then
    cargo nextest run --release --workspace --no-fail-fast "${features[@]}"
    cargo test --release --workspace --doc "${features[@]}"
else
    cargo test --release --workspace "${features[@]}"
fi
stage "examples: the front page's, a robot of your own (each asserts its result)"
target/release/examples/navigate
target/release/examples/own_robot
stage "Python wheel"
bash crates/lfdnav-py/ci.sh
stage "done"

#!/usr/bin/env bash
# Every test of the project: the Rust workspace (unit, integration, doc and end-to-end tests),
# the ml crate's linfa interop, the front-page example (it asserts its success rate), then the
# Python wheel's pytest suite in a fresh virtual environment.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace
cargo test -p lfdnav-ml --features linfa
cargo run --release -p lfdnav --example navigate
bash crates/lfdnav-py/ci.sh

#!/usr/bin/env bash
# Every test of the project: the Rust workspace (unit, integration, doc and end-to-end tests),
# then the Python wheel's pytest suite in a fresh virtual environment.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace
bash crates/lfdnav-py/ci.sh

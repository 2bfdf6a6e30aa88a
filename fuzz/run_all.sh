#!/usr/bin/env bash
# Runs the given fuzz targets (default: all) one after another, one job each, for SECONDS
# seconds (default 600), from the committed seeds in corpus/<target>/; what libFuzzer adds goes
# to grown/<target>/ (not committed), crashes to artifacts/<target>/, each run's log to
# logs/<target>.log. Prints one summary line per target.
set -u
cd "$(dirname "$0")"
SECONDS_PER_TARGET=${SECONDS_PER_TARGET:-600}
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(pgm movingai_map movingai_scen demos_csv model_json xgboost_json png ros_yaml routes)
mkdir -p logs
for t in "${targets[@]}"; do
    case $t in model_json | xgboost_json) max_len=65536 ;; *) max_len=16384 ;; esac
    mkdir -p "grown/$t" "artifacts/$t"
    cargo +nightly fuzz run -O "$t" "grown/$t" "corpus/$t" -- \
        -max_total_time="$SECONDS_PER_TARGET" -max_len="$max_len" -print_final_stats=1 \
        -artifact_prefix="artifacts/$t/" >"logs/$t.log" 2>&1
    rc=$?
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$')
    last=$(grep -E '^#[0-9]+' "logs/$t.log" | tail -n1)
    echo "$t rc=$rc executions=${execs:-?} last: $last"
done

#!/usr/bin/env bash
# Every teacher × feature set × seed of `lfdnav dagger` (its defaults otherwise): one folder
# OUT/<teacher>-<features>/seed-<S>/ per run (dagger.json, the models), then OUT/summary.md and
# OUT/summary.json with each cell's validation TR over the seeds (mean ± 95 % interval) by round,
# its collisions, loops and step limits, and the distilled tree's TR and µs/step.
#   bash scripts/teacher_features.sh OUT [SEEDS] [TEACHERS] [FEATURES]
# e.g. bash scripts/teacher_features.sh docs/teacher-features 5 "expert replan" "paper sensed stall tremaux"
set -euo pipefail
out="${1:?usage: teacher_features.sh OUT [SEEDS] [TEACHERS] [FEATURES]}"
seeds="${2:-5}"
teachers="${3:-expert replan}"
features="${4:-paper sensed stall tremaux}"
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${LFDNAV_BIN:-$root/target/release/lfdnav}"
[ -x "$bin" ] || (cd "$root" && cargo build --release --quiet -p lfdnav-cli)
mkdir -p "$out"
for t in $teachers; do
  for f in $features; do
    for ((s = 0; s < seeds; s++)); do
      dir="$out/$t-$f/seed-$s"
      if [ -f "$dir/dagger.json" ]; then continue; fi   # a finished run is kept
      mkdir -p "$out/$t-$f"
      echo "== $t $f seed $s"
      "$bin" dagger --teacher "$t" --features "$f" --seed "$s" --out "$dir" --quiet
    done
  done
done
python3 "$root/scripts/teacher_features_summary.py" "$out"

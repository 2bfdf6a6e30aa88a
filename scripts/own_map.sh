#!/usr/bin/env bash
# Makes every figure and number of docs/your-own-map.md from the real Nav2 depot map:
#
#     bash scripts/own_map.sh            # uses target/debug/lfdnav (built if missing)
#
# Writes docs/own_map/ (renders, the 0.4 m map and its routes); the policy is trained in a
# temporary folder on the first 50 maps per category of the shipped training set.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
lfdnav="$root/target/debug/lfdnav"
[ -x "$lfdnav" ] || cargo build -q -p lfdnav-cli
map=crates/lfdnav-core/tests/data/ros/depot/depot.yaml
out=docs/own_map
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out/coarse" "$out/episodes"
set -x
# 1. The map, the robot's inflated band (radius 0.2 m) and the expert's paths of four routes in metres.
"$lfdnav" maps show "$map" --robot-radius 0.2m --routes "$out/routes_m.csv" --scale 2 --out "$out/depot_expert.png"
"$lfdnav" expert --map "$map" --robot-radius 0.2m --from-m 2,2 --to-m 27,12
"$lfdnav" expert --map "$map" --robot-radius 0.2m --from-m 0.2,2 --to-m 27,12 || true
# 2. The floor plan at the robot's scale: 0.4 m cells (one cell a robot, as the paper's maps).
"$lfdnav" maps resample "$map" --cell-size 0.4m --out "$out/coarse/depot_04.yaml" \
    --routes "$out/routes_m.csv" --routes-out "$out/coarse/routes.csv"
"$lfdnav" maps show "$out/coarse/depot_04.yaml" --routes "$out/coarse/routes.csv" --out "$work/coarse.png"
# 3. A policy trained on the paper's maps, driven on the floor plan.
"$lfdnav" maps generate --out "$work/gen" --train-maps 50 --train-routes 10 --quiet
"$lfdnav" demos --maps "$work/gen/train" --out "$work/demos.csv" --quiet
"$lfdnav" train --data "$work/demos.csv" --model rf --out "$work/rf.json" --quiet
rm -f "$out"/episodes/*.png
"$lfdnav" eval --model "$work/rf.json" --maps "$out/coarse" --render "$out/episodes" --render-on "$map" --quiet
# 4. The sensor-only baselines on the same floor plan.
"$lfdnav" eval --policy replan --maps "$out/coarse"
"$lfdnav" eval --policy bug2 --maps "$out/coarse"

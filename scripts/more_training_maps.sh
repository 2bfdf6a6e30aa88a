#!/usr/bin/env bash
# Builds a map folder for `lfdnav reproduce --maps OUT` whose training set is the union of the
# training sets generated from seeds 1..N (60 maps and 1,200 random routes each) and whose
# validation set is the shipped one (a link to maps/validation), to measure how TR grows with the
# number of training maps:
#
#     bash scripts/more_training_maps.sh 5 /tmp/maps300
#     cargo run --release -p lfdnav-cli -- reproduce --maps /tmp/maps300 --out /tmp/results300
#
# Map files are renamed s<seed>_<name> so the sets do not collide.
set -euo pipefail
n=${1:?usage: more_training_maps.sh N OUT}
out=${2:?usage: more_training_maps.sh N OUT}
root=$(cd "$(dirname "$0")/.." && pwd)
lfdnav="$root/target/release/lfdnav"
[ -x "$lfdnav" ] || cargo build --release -q -p lfdnav-cli --manifest-path "$root/Cargo.toml"
mkdir -p "$out/train"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "map,sx,sy,gx,gy,heading" > "$out/train/routes.csv.tmp"
for seed in $(seq 1 "$n"); do
    "$lfdnav" maps generate --seed "$seed" --out "$work/$seed" --quiet > /dev/null
    for f in "$work/$seed"/train/*.png; do
        cp "$f" "$out/train/s${seed}_$(basename "$f")"
    done
    tail -n +2 "$work/$seed/train/routes.csv" | sed "s/^/s${seed}_/" >> "$out/train/routes.csv.tmp"
done
mv "$out/train/routes.csv.tmp" "$out/train/routes.csv"
ln -sfn "$root/maps/validation" "$out/validation"
echo "$out: $(ls "$out"/train/*.png | wc -l) training maps, $(($(wc -l < "$out/train/routes.csv") - 1)) routes"

#!/usr/bin/env bash
# Without --out, a run writes to out/<scene name> under the current directory; two single-threaded runs
# write identical frames.
#   default_out_dir.sh RIVULET
set -euo pipefail
rivulet="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
"$rivulet" run dam_break_2d --until 0.02 --every 0.01 --format csv --threads 1 --set particle_spacing=0.0146 -q
[ -f out/dam_break_2d/stats.csv ] && [ -f out/dam_break_2d/frame_00002.csv ] || { echo "FAIL: no out/dam_break_2d"; exit 1; }
mv out/dam_break_2d first
"$rivulet" run dam_break_2d --until 0.02 --every 0.01 --format csv --threads 1 --set particle_spacing=0.0146 -q
cmp first/frame_00002.csv out/dam_break_2d/frame_00002.csv || { echo "FAIL: two serial runs differ"; exit 1; }
echo OK

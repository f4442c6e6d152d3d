#!/usr/bin/env bash
# A run that blows up (a density-error bound far below what the dam break reaches) must stop with exit
# code 3 and a message giving the simulated time and cause, keep the frames already written, write the
# last good state as last_good.vtp (readable by VTK), and end frames.pvd and stats.csv with it.
#   blowup.sh RIVULET
set -uo pipefail
rivulet="$1"
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
out="$tmp/out"
fail() { echo "FAIL: $*"; exit 1; }
"$rivulet" run dam_break_2d --until 0.3 --every 0.01 --out "$out" --threads 1 --set particle_spacing=0.0146 \
  --set solver.name=wcsph --set solver.blowup_density_error=0.003 >"$tmp/stdout" 2>"$tmp/stderr"
rc=$?
cat "$tmp/stderr" "$tmp/stdout"
[ "$rc" = 3 ] || fail "exit code $rc, expected 3"
grep -Eq "blew up at t = [0-9.e-]+ s.*density error" "$tmp/stderr" || fail "no message with the time and cause"
grep -q "^stopped: " "$tmp/stdout" || fail "no summary line"
[ -f "$out/frame_00000.vtp" ] || fail "frames written before the blow-up were not kept"
[ -f "$out/last_good.vtp" ] || fail "no last_good.vtp"
frames=$(ls "$out" | grep -c '^frame_.*\.vtp$')
rows=$(( $(wc -l < "$out/stats.csv") - 1 ))
[ "$rows" = $((frames + 1)) ] || fail "stats.csv has $rows rows for $frames frames + last_good"
grep -q 'file="last_good.vtp"' "$out/frames.pvd" || fail "frames.pvd does not end with last_good.vtp"
/usr/bin/python3 "$here/vtk_readback.py" "$out" || fail "VTK read-back"
echo OK

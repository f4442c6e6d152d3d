#!/usr/bin/env bash
# A short run in each frame format, checking the files of an output directory:
#   run_outputs.sh RIVULET FORMAT SCENE DIMENSION
# - exit code 0 and a summary line on stdout;
# - stats.csv: the documented header, one row per frame (end/interval + 1 rows), first row at t = 0, rows
#   at the output interval (frame k is the instant of stats row k);
# - csv: frame_00000.csv ... with the 2D or 3D header and one row per particle of stats.csv;
# - vtk: the VTK library reads every frame, frames.pvd and boundary.vtp back (vtk_readback.py);
# - scene.json is the effective scene (the --set value is in it) and loads again (`rivulet bench --steps 1`);
# - no temporary (.part) file is left.
set -euo pipefail
rivulet="$1" format="$2" scene="$3" dim="$4"
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
out="$tmp/out"
fail() { echo "FAIL: $*"; exit 1; }

# Leftovers of an earlier, longer run must not survive.
mkdir -p "$out" && touch "$out/frame_00099.csv" "$out/frame_00099.vtp" "$out/last_good.vtp"
spacing=0.0146; [ "$dim" = 3 ] && spacing=0.0292
"$rivulet" run "$scene" --until 0.05 --every 0.01 --format "$format" --out "$out" --threads 1 \
  --set particle_spacing=$spacing --set fluid.viscosity.alpha=0.05 >"$tmp/stdout" 2>"$tmp/stderr" \
  || { cat "$tmp/stderr"; fail "rivulet run exited with $?"; }
cat "$tmp/stdout"
grep -q "^done: .* steps in .*particles.*output in $out" "$tmp/stdout" || fail "no summary line on stdout"
[ ! -s "$tmp/stderr" ] || { cat "$tmp/stderr"; fail "stderr not empty (no terminal: no progress bar)"; }

header="time,step,dt,particles,density_error_avg,density_error_max,kinetic_energy,potential_energy,max_speed,solver_iterations,divergence_iterations"
[ "$(head -1 "$out/stats.csv")" = "$header" ] || fail "stats.csv header: $(head -1 "$out/stats.csv")"
rows=$(( $(wc -l < "$out/stats.csv") - 1 ))
[ "$rows" = 6 ] || fail "stats.csv has $rows rows, expected 6 (t = 0, 0.01, ..., 0.05)"
times="$(tail -n +2 "$out/stats.csv" | cut -d, -f1 | tr '\n' ' ')"
[ "$times" = "0 0.01 0.02 0.03 0.04 0.05 " ] || fail "stats.csv times are '$times'"
particles="$(sed -n 2p "$out/stats.csv" | cut -d, -f4)"
[ "$particles" -gt 0 ] || fail "no particles"

[ ! -e "$out/frame_00099.csv" ] && [ ! -e "$out/frame_00099.vtp" ] && [ ! -e "$out/last_good.vtp" ] \
  || fail "stale frame files of an earlier run were kept"
if [ "$format" = csv ]; then
  if [ "$dim" = 3 ]; then want="x,y,z,vx,vy,vz,density,pressure"; else want="x,y,vx,vy,density,pressure"; fi
  for k in 0 1 2 3 4 5; do
    f="$out/frame_0000$k.csv"
    [ -f "$f" ] || fail "missing $f"
    [ "$(head -1 "$f")" = "$want" ] || fail "$f header: $(head -1 "$f")"
    n=$(( $(wc -l < "$f") - 1 ))
    [ "$n" = "$particles" ] || fail "$f has $n rows, stats.csv says $particles particles"
  done
  [ ! -e "$out/frame_00006.csv" ] || fail "one frame too many"
  [ -f "$out/boundary.csv" ] || fail "missing boundary.csv"
  [ ! -e "$out/frames.pvd" ] || fail "frames.pvd written for csv"
elif [ "$format" = vtk ]; then
  /usr/bin/python3 "$here/vtk_readback.py" "$out" || fail "VTK read-back"
else
  [ -z "$(ls "$out" | grep -E '^frame_')" ] || fail "frames written with --format none"
fi
grep -q '"alpha": 0.05' "$out/scene.json" || fail "scene.json does not carry the --set value"
"$rivulet" bench "$out/scene.json" --steps 1 --warmup 0 --threads 1 >/dev/null || fail "scene.json does not load again"
[ -z "$(find "$out" -name '*.part')" ] || fail "temporary files left"
echo "OK"

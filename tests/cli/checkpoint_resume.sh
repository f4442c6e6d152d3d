#!/usr/bin/env bash
# A run killed with SIGKILL after its checkpoint, then resumed, writes the files of an uninterrupted run:
#   checkpoint_resume.sh RIVULET SOLVER
# - run A: the 2D dam break (coarse, serial, with probes) to 0.4 s, frames every 0.02 s;
# - run B: the same with --checkpoint-every 0.2, killed with SIGKILL once its checkpoint (t = 0.2 s, frame 10)
#   and the two frames after it are written. A FIFO in place of frame 13's temporary file (frame_00013.vtp.part, the
#   name io/atomic_file.cpp writes through) holds B there, so the kill lands at the same point every time;
# - `rivulet resume B` (no --until: the run's end time) drops B's rows and frames after the checkpoint and
#   continues: every frame, frames.pvd, stats.csv, probes.csv and scene.json are byte for byte A's.
set -euo pipefail
rivulet="$1" solver="$2"
tmp="$(mktemp -d)"
pid=""
trap '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

common=(dam_break_2d --until 0.4 --every 0.02 --format vtk --threads 1 --quiet
        --set particle_spacing=0.0146 --set solver.name="$solver"
        --set probes.0.name=P1 --set probes.0.position=[0.584,0.003]
        --set probes.1.name=H1 --set probes.1.kind=height --set probes.1.position=[0.3])
"$rivulet" run "${common[@]}" --out "$tmp/A" >/dev/null || fail "run A exited with $?"

mkdir "$tmp/B"
mkfifo "$tmp/B/frame_00013.vtp.part"
"$rivulet" run "${common[@]}" --out "$tmp/B" --checkpoint-every 0.2 >/dev/null 2>"$tmp/B.stderr" &
pid=$!
# Frame 12 is whole once its probes row, the last file written for it, is there.
probe_rows() { [ -f "$tmp/B/probes.csv" ] && echo $(( $(wc -l < "$tmp/B/probes.csv") - 1 )) || echo 0; }
for _ in $(seq 6000); do
  [ -f "$tmp/B/checkpoint/checkpoint.bin" ] && [ "$(probe_rows)" = 13 ] && break
  kill -0 "$pid" 2>/dev/null || { cat "$tmp/B.stderr"; fail "run B ended before its checkpoint"; }
  sleep 0.01
done
[ "$(probe_rows)" = 13 ] || fail "run B wrote no frame 12 in 60 s"
kill -KILL "$pid"
rc=0; wait "$pid" 2>/dev/null || rc=$?
pid=""
[ "$rc" = 137 ] || fail "run B exited with $rc, not killed by SIGKILL (137)"
rows=$(( $(wc -l < "$tmp/B/stats.csv") - 1 ))
[ "$rows" = 13 ] || fail "run B's stats.csv has $rows rows when killed, expected 13 (t = 0 to 0.24 s)"
rm "$tmp/B/frame_00013.vtp.part"

"$rivulet" resume "$tmp/B" --quiet >"$tmp/resume.stdout" 2>"$tmp/resume.stderr" \
  || { cat "$tmp/resume.stderr"; fail "rivulet resume exited with $?"; }
grep -q "^done: .*t = 0.4 s" "$tmp/resume.stdout" || { cat "$tmp/resume.stdout"; fail "no summary line at t = 0.4 s"; }

for f in stats.csv probes.csv frames.pvd scene.json boundary.vtp; do
  cmp "$tmp/A/$f" "$tmp/B/$f" || fail "$f differs from the uninterrupted run's"
done
for k in $(seq 0 20); do
  f="$(printf 'frame_%05d.vtp' "$k")"
  cmp "$tmp/A/$f" "$tmp/B/$f" || fail "$f differs from the uninterrupted run's"
done
[ ! -e "$tmp/B/frame_00021.vtp" ] || fail "a frame after the end"
[ -z "$(find "$tmp/B" -name '*.part')" ] || fail "temporary files left"
echo "OK: $solver resumed from t = 0.2 s gives the uninterrupted run's 21 frames and tables"

#!/usr/bin/env bash
# A run killed with SIGKILL while it writes a checkpoint leaves the previous one whole:
#   checkpoint_killed_mid_write.sh RIVULET
# - run A: the 2D dam break (coarse, serial) to 0.4 s, frames every 0.02 s;
# - run B: the same to 0.2 s with --checkpoint-every 0.2 (a checkpoint at 0.2 s), then `rivulet resume B
#   --until 0.4` with a FIFO in place of the checkpoint's temporary file (checkpoint.bin.part): the resumed
#   run writes its frames to 0.4 s and stops in the open() of the new checkpoint, where it is killed;
# - the checkpoint file is still the one of t = 0.2 s, and resuming from it gives A's files byte for byte.
set -euo pipefail
rivulet="$1"
tmp="$(mktemp -d)"
pid=""
trap '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

common=(dam_break_2d --every 0.02 --format csv --threads 1 --quiet --set particle_spacing=0.0146)
"$rivulet" run "${common[@]}" --until 0.4 --out "$tmp/A" >/dev/null || fail "run A exited with $?"
"$rivulet" run "${common[@]}" --until 0.2 --checkpoint-every 0.2 --out "$tmp/B" >/dev/null || fail "run B exited with $?"
ckpt="$tmp/B/checkpoint/checkpoint.bin"
before="$(md5sum < "$ckpt")"

mkfifo "$ckpt.part"
"$rivulet" resume "$tmp/B" --until 0.4 --quiet >/dev/null 2>"$tmp/resume.stderr" &
pid=$!
stats_rows() { echo $(( $(wc -l < "$tmp/B/stats.csv") - 1 )); }
for _ in $(seq 6000); do
  [ "$(stats_rows)" = 21 ] && break
  kill -0 "$pid" 2>/dev/null || { cat "$tmp/resume.stderr"; fail "the resumed run ended before its checkpoint"; }
  sleep 0.01
done
[ "$(stats_rows)" = 21 ] || fail "the resumed run did not reach 0.4 s in 60 s"
sleep 0.2  # on to the open() of the FIFO, which it cannot pass: still running means stopped there
kill -0 "$pid" 2>/dev/null || fail "the resumed run ended instead of stopping at its checkpoint"
kill -KILL "$pid"
rc=0; wait "$pid" 2>/dev/null || rc=$?
pid=""
[ "$rc" = 137 ] || fail "the resumed run exited with $rc, not killed by SIGKILL (137)"
rm "$ckpt.part"
[ "$(md5sum < "$ckpt")" = "$before" ] || fail "the checkpoint of t = 0.2 s changed"

# The directory now holds frames to 0.4 s; resuming from 0.2 s rewrites them and the tables.
rm "$tmp/B/frame_00020.csv"
"$rivulet" resume "$tmp/B" --until 0.4 --quiet >/dev/null 2>"$tmp/resume.stderr" \
  || { cat "$tmp/resume.stderr"; fail "rivulet resume exited with $?"; }
for f in stats.csv scene.json $(cd "$tmp/A" && ls frame_*.csv); do
  cmp "$tmp/A/$f" "$tmp/B/$f" || fail "$f differs from the uninterrupted run's"
done
echo "OK: killed while writing the checkpoint of t = 0.4 s, the one of t = 0.2 s stayed whole and resumed"

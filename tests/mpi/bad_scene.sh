#!/usr/bin/env bash
# A bad scene under mpirun -np 2: the message once (from rank 0), exit code 2 on every rank, nothing written.
# Usage: bad_scene.sh "MPIRUN ARGS" RIVULET SCENE WORKDIR
set -uo pipefail
mpirun=($1); rivulet=$2; scene=$3; work=$4
rm -rf "$work" && mkdir -p "$work"
"${mpirun[@]}" -np 2 bash -c "\"$rivulet\" run \"$scene\" --out \"$work/out\" -q 2>>\"$work/stderr\"; echo \$? > \"$work/exit_\$OMPI_COMM_WORLD_RANK\""
fail() { echo "FAIL: $*"; cat "$work/stderr"; exit 1; }
for r in 0 1; do
  [ "$(cat "$work/exit_$r" 2>/dev/null)" = 2 ] || fail "rank $r exited with $(cat "$work/exit_$r" 2>/dev/null), expected 2"
done
[ "$(grep -c "particle_spacing: expected a number in (0, 1\] m, got -0.004" "$work/stderr")" = 1 ] || fail "the message is not there exactly once"
[ "$(wc -l < "$work/stderr")" = 1 ] || fail "more than one line on stderr"
[ ! -e "$work/out" ] || fail "the output directory was created"
echo "ok: one message, exit code 2 on both ranks, nothing written"

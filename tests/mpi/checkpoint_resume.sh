#!/usr/bin/env bash
# Checkpoints of a distributed run: the 2D dam break (DFSPH, 8 mm, CSV frames every 10 ms) on two ranks to
# t = 0.06 s, uninterrupted, and to t = 0.04 s with a checkpoint at 0.03 s, then resumed to 0.06 s on two
# ranks and, from a copy of the directory, in one process. The resumed directories have the uninterrupted
# run's frames, stats.csv rows and times, and their last frame is within ten times the distance between the
# uninterrupted run on two ranks and in one process (the round-off of another partition; compare_frames.py).
# Usage: checkpoint_resume.sh "MPIRUN ARGS" RIVULET compare_frames.py WORKDIR
set -euo pipefail
mpirun=($1); rivulet=$2; compare=$3; work=$4
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
args=(dam_break_2d --set particle_spacing=0.008 --every 0.01 --format csv -q --threads 1)
"${mpirun[@]}" -np 2 "$rivulet" run "${args[@]}" --until 0.06 --checkpoint-every 0.03 --out "$work/ranks" >/dev/null
"$rivulet" run "${args[@]}" --until 0.06 --out "$work/single" >/dev/null
[ -f "$work/ranks/checkpoint/checkpoint.bin" ] || fail "the distributed run wrote no checkpoint"
"${mpirun[@]}" -np 2 "$rivulet" run "${args[@]}" --until 0.04 --checkpoint-every 0.03 --out "$work/resumed_ranks" >/dev/null
cp -r "$work/resumed_ranks" "$work/resumed_one"
"${mpirun[@]}" -np 2 "$rivulet" resume "$work/resumed_ranks" --until 0.06 -q >/dev/null
"$rivulet" resume "$work/resumed_one" --until 0.06 -q >/dev/null
/usr/bin/python3 "$compare" "$work/ranks" "$work/single" "$work/resumed_ranks" "$work/resumed_one"

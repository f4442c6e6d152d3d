#!/usr/bin/env bash
# A 2D dam break (WCSPH) under mpirun -np 2 with VTK output: frames.pvd lists .pvtp frames, and ParaView's
# reader reads each frame whole (read_pvtp.py), with as many points as the same run in one process.
# Usage: pvtp_frame.sh "MPIRUN ARGS" RIVULET read_pvtp.py WORKDIR
set -euo pipefail
mpirun=($1); rivulet=$2; reader=$3; work=$4
rm -rf "$work" && mkdir -p "$work"
args=(run dam_break_2d --set solver.name=wcsph --set particle_spacing=0.008 --until 0.01 --every 0.005 --format vtk -q)
"$rivulet" "${args[@]}" --out "$work/single" >/dev/null
"${mpirun[@]}" -np 2 "$rivulet" "${args[@]}" --out "$work/ranks" >/dev/null
/usr/bin/python3 "$reader" "$work/ranks" "$work/single"

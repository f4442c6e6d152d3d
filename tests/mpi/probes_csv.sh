#!/usr/bin/env bash
# probes.csv of a distributed run: the 2D dam break (DFSPH, 8 mm, to t = 0.05 s) with pressure probes on the
# left wall and in the column and height gauges through the column and its edge, under mpirun -np 2 and in one
# process, and in one process with gravity one float32 ulp stronger and weaker (the scale of round-off).
# probes.csv from rank 0 has the single run's header and rows at the same times, and each value within ten
# times the one-ulp runs' difference (tests/mpi/compare_probes.py).
# Usage: probes_csv.sh "MPIRUN ARGS" RIVULET compare_probes.py WORKDIR
set -euo pipefail
mpirun=($1); rivulet=$2; compare=$3; work=$4
rm -rf "$work" && mkdir -p "$work"
args=(run dam_break_2d --set particle_spacing=0.008 --until 0.05 --every 0.005 --format none -q --threads 1
      --set probes.0.name=Pfloor --set probes.0.position=[0,0.01]
      --set probes.1.name=Pmid --set probes.1.position=[0,0.146]
      --set probes.2.name=Pin --set probes.2.position=[0.07,0.1]
      --set probes.3.name=H0 --set probes.3.kind=height --set probes.3.position=[0.07]
      --set probes.4.name=H1 --set probes.4.kind=height --set probes.4.position=[0.14])
"$rivulet" "${args[@]}" --out "$work/single" >/dev/null
"$rivulet" "${args[@]}" --set 'gravity=[0,-9.810001373291016]' --out "$work/stronger" >/dev/null
"$rivulet" "${args[@]}" --set 'gravity=[0,-9.809999465942383]' --out "$work/weaker" >/dev/null
"${mpirun[@]}" -np 2 "$rivulet" "${args[@]}" --out "$work/ranks" >/dev/null
/usr/bin/python3 "$compare" "$work/ranks/probes.csv" "$work/single/probes.csv" "$work/stronger/probes.csv" \
    "$work/weaker/probes.csv"

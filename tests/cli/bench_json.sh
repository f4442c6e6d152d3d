#!/usr/bin/env bash
# `rivulet bench --json` ends with one JSON object carrying the documented keys (values are not judged:
# speed is measured in benchmarks, not tests).
#   bench_json.sh RIVULET
set -euo pipefail
rivulet="$1"
"$rivulet" bench dam_break_2d --set particle_spacing=0.0146 --steps 5 --warmup 2 --threads 1 --json | tail -1 |
/usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
for key in ("particles", "steps", "wall_seconds", "particle_steps_per_second", "ns_per_particle_step",
            "density_error_avg", "solver", "threads", "dimension", "memory_bytes"):
    assert key in j, key
assert j["particles"] == 200 and j["steps"] == 5 and j["threads"] == 1 and j["dimension"] == 2, j
assert j["solver"] == "dfsph", j  # the solver named by the scene (the default)
print("OK", j)
'
# --warmup-time: untimed steps until the simulated time reaches it, counted in "warmup"; the timed steps
# start there ("time_start").
"$rivulet" bench dam_break_2d --set particle_spacing=0.0146 --steps 3 --warmup 1 --warmup-time 0.05 --threads 1 --json | tail -1 |
/usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
assert j["time_start"] >= 0.05 and j["warmup"] > 1 and j["steps"] == 3, j
print("OK", j["warmup"], j["time_start"])
'

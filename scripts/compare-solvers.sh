#!/usr/bin/env bash
# Measures every registered pressure solver on the 2D dam break (~40k particles), the 3D dam break (~100k
# particles) and the original pressure-wave demo, with the command-line tool, and writes the numbers for
# docs/solvers.md: build/solver-comparison/results.csv (one row per solver and scene) and, through
# validation/plot_solvers.py, docs/images/solvers_density_error.png (density error against time on
# pressure_wave_2d.json) and docs/images/solvers_table.md (the table, as Markdown). This is a benchmark,
# not a test: timings depend on the machine and its load.
#
#   BUILD=build-s1 THREADS=2 bash scripts/compare-solvers.sh
#   UNTIL_2D=0.3 UNTIL_3D=0.2 SPACING_2D=0.00103 SPACING_3D=0.004 bash scripts/compare-solvers.sh
#   SOLVERS="wcsph iisph" bash scripts/compare-solvers.sh      # a subset
#
# Wall time per simulated second is the run's wall time (process start to end) / simulated time, from t = 0;
# the dam breaks are run for UNTIL_2D / UNTIL_3D simulated seconds (defaults 0.1 s: the collapse, where the
# speed, hence the CFL step of the incompressible solvers, is still below its maximum; longer runs give
# the incompressible solvers smaller steps and WCSPH nearly the same).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
cli="$build/bin/rivulet"
work="${COMPARE_WORK:-$build/solver-comparison}"
threads="${THREADS:-2}"
until_2d="${UNTIL_2D:-0.1}"
until_3d="${UNTIL_3D:-0.1}"
until_wave="${UNTIL_WAVE:-1.0}"
spacing_2d="${SPACING_2D:-0.00103}"   # 0.146 / 0.00103 = 142 x 283 = 40k particles
spacing_3d="${SPACING_3D:-0.00396}"   # 37 x 74 x 37 = 100k particles
# Longest step for the dam breaks: at ~1 mm spacing the incompressible solvers need dt_max below the
# default 2 ms while the column is still slow (docs/solvers.md, "Known gaps"); WCSPH's step is ~1e-5 s anyway.
dt_max="${DT_MAX:-0.0005}"
python=/usr/bin/python3               # Debian's numpy and matplotlib import under the system interpreter only

if [ ! -x "$cli" ]; then
  echo "compare-solvers: $cli not found; build first (cmake --build $build --target rivulet_cli)" >&2
  exit 1
fi
if [ -z "${SOLVERS:-}" ]; then
  # The registered names, from the parameter declaration of solver.name ("wcsph|pcisph|...").
  SOLVERS="$("$cli" params | awk '$1 == "solver.name" { for (i = 2; i <= NF; ++i) if ($i ~ /\|/) { gsub(/\|/, " ", $i); print $i; exit } }')"
fi
if [ -z "$SOLVERS" ]; then
  echo "compare-solvers: could not read the solver names from '$cli params'" >&2
  exit 1
fi
mkdir -p "$work"
results="$work/results.csv"
echo "scene,solver,particles,threads,simulated_s,steps,wall_s,wall_per_sim_s,mean_dt,iterations_per_step,density_error_avg,density_error_max,status" > "$results"

# run SCENE LABEL UNTIL EXTRA_SET...: one run, one row of results.csv. The summary line of `rivulet run`:
# "done: N steps in W s (...), P particles, t = T s, mean dt D s, I solver iterations/step, density error avg A% max M%"
run() {
  local scene="$1" label="$2" until="$3" solver="$4"
  shift 4
  local out="$work/$label-$solver"
  local log="$out.log"
  local status=ok
  local start end
  start=$(date +%s.%N)
  if ! "$cli" run "$scene" --until "$until" --format none --every 0.005 --out "$out" --threads "$threads" -q \
       --set solver.name="$solver" "$@" > "$log" 2>&1; then
    status=failed
  fi
  end=$(date +%s.%N)
  local line
  line="$(grep -E '^(done|blew up|stopped)' "$log" | tail -1 || true)"
  local steps wall particles t dt its avg max
  steps=$(sed -nE 's/.* ([0-9,]+) steps in .*/\1/p' <<< "$line" | tr -d ,)
  wall=$(sed -nE 's/.* steps in ([0-9.]+) s.*/\1/p' <<< "$line")
  particles=$(sed -nE 's/.* ([0-9,]+) particles.*/\1/p' <<< "$line" | tr -d ,)
  t=$(sed -nE 's/.* t = ([0-9.eE+-]+) s.*/\1/p' <<< "$line")
  dt=$(sed -nE 's/.*mean dt ([0-9.eE+-]+) s.*/\1/p' <<< "$line")
  its=$(sed -nE 's/.* ([0-9.]+) solver iterations\/step.*/\1/p' <<< "$line")
  avg=$(sed -nE 's/.*density error avg ([0-9.eE+-]+)%.*/\1/p' <<< "$line")
  max=$(sed -nE 's/.*density error avg [0-9.eE+-]+% max ([0-9.eE+-]+)%.*/\1/p' <<< "$line")
  wall=$(echo "$end - $start" | bc)  # measured here: the summary line rounds to 0.1 s
  local per="nan"
  if [ -n "$t" ] && [ -n "$wall" ]; then per=$(echo "scale=4; $wall / $t" | bc); fi
  echo "$label,$solver,${particles:-},$threads,${t:-},${steps:-},${wall:-},$per,${dt:-},${its:-0},${avg:-},${max:-},$status" >> "$results"
  echo "compare-solvers: $label $solver: ${line:-no summary line (see $log)}"
}

for solver in $SOLVERS; do
  run dam_break_2d dam_break_2d "$until_2d" "$solver" --set particle_spacing="$spacing_2d" --set solver.dt_max="$dt_max"
done
for solver in $SOLVERS; do
  run dam_break_3d dam_break_3d "$until_3d" "$solver" --set particle_spacing="$spacing_3d" --set solver.dt_max="$dt_max"
done
for solver in $SOLVERS; do
  run pressure_wave_2d pressure_wave_2d "$until_wave" "$solver"
done
# The same demo with the left block at rest density (a step in the free surface, no initial compression):
# the incompressible solvers cannot start from the original's 11% compression (docs/solvers.md).
for solver in $SOLVERS; do
  run pressure_wave_2d pressure_wave_2d_rest "$until_wave" "$solver" --set fluid_blocks.0.spacing_scale=1
done

mkdir -p "$root/docs/images"
"$python" "$root/validation/plot_solvers.py" --work "$work" --results "$results" \
  --plot "$root/docs/images/solvers_density_error.png" --table "$root/docs/images/solvers_table.md"
echo "compare-solvers: wrote $results, docs/images/solvers_density_error.png and docs/images/solvers_table.md"

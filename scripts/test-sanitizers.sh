#!/usr/bin/env bash
# The native tests under AddressSanitizer and UndefinedBehaviorSanitizer (the `asan` preset, build-asan/),
# then short `rivulet run`s of shipped scenes, then the scene-loader fuzzer for a bounded time
# (scripts/fuzz.sh). Any sanitizer report fails it: UBSan stops the process at its first report, and
# AddressSanitizer's reports (leaks included) go to files that must stay absent, so that one also counts in a
# process whose exit code a test ignores.
#
#   bash scripts/test-sanitizers.sh           # run by scripts/test.sh (RIVULET_SKIP_SANITIZERS=1 skips it)
#   RIVULET_FUZZ_SECONDS=0 bash scripts/test-sanitizers.sh   # without the fuzzer
#
# Left out of ctest here: the physics cases (every solver's cases of tests/test_solver_*.cpp, the long
# validation tests, the fine-resolution dam break and the Lobovsky script), 10-25x slower under the sanitizers and together over an hour on
# 2 cores, but for one tank at rest per solver; the release suite runs them all, and the runs below put every
# solver under the sanitizers. The Python tests are left out too: the interpreter is not built with the
# sanitizers, so it cannot load an instrumented module.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
build=build-asan

# ccache, when there is one, keeps a rebuild after a small change short.
launcher=(); command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset asan "${launcher[@]}" >/dev/null
cmake --build "$build" -j 2

# AddressSanitizer writes its reports to $reports/asan.PID; on exit, also a failed one, they are printed.
reports="$(mktemp -d)"
show_reports() {
  if compgen -G "$reports/asan.*" >/dev/null; then
    echo "test-sanitizers: sanitizer reports:" >&2
    cat "$reports"/asan.* >&2
  fi
  rm -rf "$reports"
}
trap show_reports EXIT
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:log_path=$reports/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
check_reports() {
  if compgen -G "$reports/asan.*" >/dev/null; then
    echo "test-sanitizers: a sanitizer reported during $1" >&2
    exit 1
  fi
}

long='^validation\.|^python\.|^mpi\.|^Solver[A-Za-z]+\.|^Solvers/|^FineResolution\.|'\
'^Validation(DamBreak|DamBreak3D|Energy|Hydrostatic)\.|'\
'^DensityDiffusion\.SmoothsThePressureWaveDemo$|^SurfaceTension\.ZeroGravitySquarePullsIntoCircle$'
ctest --test-dir "$build" --output-on-failure -j 2 -E "$long"
# Of the physics cases, one per solver: the tank at rest (10-55 s each under the sanitizers).
ctest --test-dir "$build" --output-on-failure -j 2 -R '^Solver[A-Za-z]+\.HydrostaticTankDensityAtRest$'
# The MPI tests on two ranks, which take every exchange and migration path, and the CLI's MPI cases; the
# runs on 1, 3 and 4 ranks and the validation cases (minutes each under the sanitizers) run in the release
# suite. Without the leak check: Open MPI's components leak at MPI_Finalize and are unloaded before the
# check, so their leaks have no stack to suppress by; AddressSanitizer's other checks stay on.
# (None without RIVULET_MPI.)
ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
  ctest --test-dir "$build" --output-on-failure -j 2 -R '^mpi\.(np2|cli\.)'
check_reports ctest

work="$reports/runs"
mkdir -p "$work"
run() {
  local scene="$1"; shift
  echo "test-sanitizers: rivulet run $scene $*"
  "$build/bin/rivulet" run "$scene" --quiet --out "$work/$scene" "$@" >/dev/null
}
run dam_break_2d --until 0.05 --every 0.01 --format vtk --threads 2 --set particle_spacing=0.0146
run obstacle_2d --until 0.05 --every 0.025 --format csv --threads 1 --set particle_spacing=0.01 --set solver.name=iisph
run dam_break_3d_small --until 0.02 --every 0.01 --format vtk --threads 2 --set particle_spacing=0.0292 \
  --set solver.name=pcisph
run pressure_wave_2d --until 0.01 --every 0.005 --format csv --threads 2 --set particle_spacing=0.01
run drop_zero_g_2d --until 0.02 --every 0.01 --format none --threads 2 --set particle_spacing=0.01 --set solver.name=pbf
rm -rf "$work"
check_reports "rivulet run"

seconds="${RIVULET_FUZZ_SECONDS:-60}"
if [ "$seconds" != 0 ]; then
  bash scripts/fuzz.sh "$seconds"
fi
echo "test-sanitizers: ok"

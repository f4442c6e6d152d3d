#!/usr/bin/env bash
# Builds the libFuzzer target of the scene loader and --set overrides (the `fuzz` preset: clang,
# AddressSanitizer, UndefinedBehaviorSanitizer) and runs it for a bounded time:
#
#   bash scripts/fuzz.sh            # 60 s, as CI runs it
#   bash scripts/fuzz.sh 1800       # longer; inputs found go on growing build-fuzz/corpus
#
# Seeds: the shipped scenes, the bad scenes of tests/cli/bad_scenes, and shipped scenes with --set
# overrides (fuzz/seeds/*.set). A crash, sanitizer report,
# leak or hang (over 10 s on one input) fails the run and leaves the input as build-fuzz/crash-* (or
# leak-*, timeout-*); reproduce it with build-fuzz/bin/rivulet_fuzz_scene FILE.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
seconds="${1:-60}"
build=build-fuzz

launcher=(); command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset fuzz "${launcher[@]}" >/dev/null
cmake --build "$build" -j 2 --target rivulet_fuzz_scene

seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds" "$build/corpus"
cp scenes/*.json "$seeds/"
for f in tests/cli/bad_scenes/*.json; do
  [ -e "$f" ] && cp "$f" "$seeds/bad_$(basename "$f")"
done
# fuzz/seeds/NAME.set: a shipped scene's name on the first line, then overrides; the seed is that scene's
# text, a "--set" line and the overrides (the harness's input format, fuzz/fuzz_scene.cpp).
for f in fuzz/seeds/*.set; do
  [ -e "$f" ] || continue
  scene="$(head -1 "$f")"
  { cat "scenes/$scene.json"; printf '\n--set\n'; tail -n +2 "$f"; } >"$seeds/$(basename "$f" .set).txt"
done

export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
cd "$build"
./bin/rivulet_fuzz_scene -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
  -dict="$root/fuzz/scene.dict" -print_final_stats=1 corpus seeds

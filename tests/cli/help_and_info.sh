#!/usr/bin/env bash
# --help documents every command and option; --version, `scenes` and `params` (text and JSON) work.
#   help_and_info.sh RIVULET
set -euo pipefail
rivulet="$1"
fail() { echo "FAIL: $*"; exit 1; }
top="$("$rivulet" --help)"
for word in run bench scenes params --version "Exit codes"; do
  grep -q -- "$word" <<<"$top" || fail "rivulet --help does not mention $word"
done
run_help="$("$rivulet" run --help)"
for opt in --until --out --every --format --set --threads --quiet; do
  grep -q -- "$opt" <<<"$run_help" || fail "rivulet run --help does not document $opt"
done
bench_help="$("$rivulet" bench --help)"
for opt in --set --steps --warmup --threads --json; do
  grep -q -- "$opt" <<<"$bench_help" || fail "rivulet bench --help does not document $opt"
done
# (outputs are captured first: with pipefail, grep -q closing the pipe early would fail the producer)
version="$("$rivulet" --version)"
grep -Eq '^rivulet [0-9]+\.[0-9]+\.[0-9]+' <<<"$version" || fail "--version"
scenes="$("$rivulet" scenes)"
for s in dam_break_2d dam_break_3d double_dam_break_2d drop_2d hydrostatic_2d pressure_wave_2d obstacle_2d; do
  grep -Eq "^$s +[A-Za-z0-9]" <<<"$scenes" || fail "rivulet scenes does not list $s with a description"
done
params="$("$rivulet" params)"
grep -Eq '^particle_spacing +m +0.01 +\(0, 1\]' <<<"$params" || fail "rivulet params: particle_spacing row"
params_json="$("$rivulet" params --json)"
/usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
paths = {p["path"] for p in j["parameters"]}
for need in ("particle_spacing", "fluid.viscosity.alpha", "solver.name", "output.format"):
    assert need in paths, need
spacing = next(p for p in j["parameters"] if p["path"] == "particle_spacing")
assert spacing["unit"] == "m" and spacing["min"] == 0 and spacing["min_exclusive"] and spacing["max"] == 1, spacing
' <<<"$params_json" || fail "rivulet params --json"
"$rivulet" 2>/dev/null && fail "no subcommand must be an error"
echo OK

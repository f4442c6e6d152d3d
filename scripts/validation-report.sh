#!/usr/bin/env bash
# Regenerates docs/validation.md and docs/images/*.png: runs the validation cases with the command-line tool,
# compares them with their references (Martin & Moyce 1952, rho g (H - y), energy conservation) and plots
# them. `make validation-report` builds first, then calls this. Exits non-zero when a case fails its criterion.
#
#   BUILD=build bash scripts/validation-report.sh     # build dir holding bin/rivulet (and bin/rivulet_tests)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-build}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
cli="$build/bin/rivulet"
tests="$build/bin/rivulet_tests"
work="${VALIDATION_WORK:-$build/validation}"

if [ ! -x "$cli" ]; then
  echo "validation-report: $cli not found; build first (make build)" >&2
  exit 1
fi
# Debian's numpy and matplotlib import under the system interpreter only.
python=/usr/bin/python3
if ! "$python" -c "import numpy, matplotlib" 2>/dev/null; then
  echo "validation-report: $python lacks numpy or matplotlib; run scripts/install-deps.sh" \
       "(Debian packages python3-numpy python3-matplotlib)" >&2
  exit 1
fi
args=(--rivulet "$cli" --work "$work" --docs "$root/docs")
if [ ! -x "$tests" ]; then
  echo "validation-report: $tests not found; build first (make build)" >&2
  exit 1
fi
args+=(--tests "$tests")
exec "$python" "$root/validation/report.py" "${args[@]}" "$@"

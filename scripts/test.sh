#!/usr/bin/env bash
# Runs every test: the lint of the tracked files, the native suite through ctest, then the browser tests
# when the web app is present.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
bash scripts/lint-making.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
if [ -x scripts/test-web.sh ]; then
  bash scripts/test-web.sh
fi
# The sanitizer build's tests, short runs and 60 s of fuzzing the scene loader (scripts/test-sanitizers.sh,
# several minutes); RIVULET_SKIP_SANITIZERS=1 skips them locally, CI runs them.
if [ "${RIVULET_SKIP_SANITIZERS:-0}" != 1 ]; then
  bash scripts/test-sanitizers.sh
fi

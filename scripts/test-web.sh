#!/usr/bin/env bash
# Browser tests (run by `make test` after ctest): builds the web app (incrementally; from scratch on a fresh
# machine), then runs the Node tests of the web API and the end-to-end tests in Debian's Chromium through
# playwright-core. Screenshots and numbers behind the tests go to build/test-artifacts/web/.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
chromium="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium" ] || { echo "test-web: $chromium not found; run scripts/install-deps.sh" >&2; exit 1; }
if [ ! -d web/node_modules/playwright-core ]; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi
bash scripts/build-web.sh
rm -rf build/test-artifacts/web
mkdir -p build/test-artifacts/web
echo "test-web: running the web API and browser tests"
start=$(date +%s)
node --test --test-concurrency=1 tests/web/url.test.mjs tests/web/api.test.mjs tests/web/e2e.test.mjs \
  tests/web/webgpu.test.mjs tests/web/presets.test.mjs
echo "test-web: passed in $(( $(date +%s) - start )) s; screenshots in build/test-artifacts/web/"

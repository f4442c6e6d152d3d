#!/usr/bin/env bash
# Serves build/web/ with the COOP/COEP headers (so the page runs the threaded build) on $PORT (default 8080)
# and prints the URL. Builds the app first if it is missing. Extra arguments go to web/server.mjs
# (e.g. --no-isolation to serve as a plain static host would; --host 0.0.0.0 to serve the local network).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
if [ ! -f build/web/index.html ]; then
  bash scripts/build-web.sh
fi
export PORT="${PORT:-8080}"
exec node web/server.mjs --root build/web "$@"

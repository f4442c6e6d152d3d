#!/usr/bin/env bash
# The main job (`make demo`, after set-up and the native build): runs the 2D dam break headless for half a
# simulated second with its progress bar and writes a ParaView series, then builds the browser app and
# serves it with COOP/COEP on $PORT (default 8080), printing the URL. Ctrl-C stops the server.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
bin="${RIVULET_BIN:-build/bin/rivulet}"
[ -x "$bin" ] || { echo "demo: $bin not found; run 'make build' first" >&2; exit 1; }

echo "== 1/3  Native: 2D dam break (Martin & Moyce 1952), 0.5 s simulated, ParaView output"
"$bin" run dam_break_2d --until 0.5 --out out/dam_break_2d --format vtk
echo "ParaView series: $root/out/dam_break_2d/frames.pvd   (paraview out/dam_break_2d/frames.pvd)"
echo "Stats table:     $root/out/dam_break_2d/stats.csv"
echo
echo "== 2/3  Browser app: building build/web/ (WebAssembly threads + single builds)"
bash scripts/build-web.sh
echo
echo "== 3/3  Serving the browser app (Ctrl-C to stop)"
export PORT="${PORT:-8080}"
echo "Open http://localhost:$PORT/ in a browser: the 2D dam break starts at once; drag on the liquid to stir it."
exec node web/server.mjs --root build/web --port "$PORT"

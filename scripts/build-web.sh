#!/usr/bin/env bash
# Builds the browser app into build/web/ (a static site any host can serve; see docs/web.md):
#   1. the C++ core + scene loader + bindings as WebAssembly, twice with Debian's emscripten:
#      build-wasm-threads/ (pthreads + SIMD) and build-wasm-single/ (no threads, for hosts without COOP/COEP);
#   2. the front end (web/index.html, web/js, web/css), its npm libraries (lil-gui, uPlot) and the shipped
#      scenes with an index.
# Environment: JOBS (parallel compile jobs, default 2), RIVULET_WEB_VARIANTS (default "threads single"),
# RIVULET_WEB_BUILD_PREFIX (the module build folders are PREFIX-threads and PREFIX-single; default
# build-wasm), RIVULET_WEB_OUT (the site; default build/web), RIVULET_WEB_CMAKE_ARGS (extra configure
# arguments for a fresh build folder, e.g. -DRIVULET_WEB_EXTRA_FLAGS=... for an experiment).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
export NODE_PATH="${NODE_PATH:-/usr/share/nodejs}"   # Debian's emscripten needs it to find its node modules
jobs="${JOBS:-2}"
variants="${RIVULET_WEB_VARIANTS:-threads single}"
prefix="${RIVULET_WEB_BUILD_PREFIX:-$root/build-wasm}"
out="${RIVULET_WEB_OUT:-$root/build/web}"

for tool in emcmake emcc node npm; do
  command -v "$tool" >/dev/null || { echo "build-web: '$tool' not found; run scripts/install-deps.sh" >&2; exit 1; }
done

for variant in $variants; do
  bdir="$prefix-$variant"
  threads=OFF; [ "$variant" = threads ] && threads=ON
  if [ ! -f "$bdir/CMakeCache.txt" ]; then
    echo "build-web: configuring $variant build in $bdir"
    emcmake cmake -S "$root" -B "$bdir" -DCMAKE_BUILD_TYPE=Release -DRIVULET_WEB_THREADS=$threads \
      ${RIVULET_WEB_CMAKE_ARGS:-} >/dev/null
  fi
  echo "build-web: compiling the $variant WebAssembly module"
  cmake --build "$bdir" -j "$jobs" --target rivulet_web
done

if [ ! -d web/node_modules/lil-gui ] || [ ! -d web/node_modules/uplot ]; then
  echo "build-web: installing the web app's npm packages"
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi

echo "build-web: assembling $out"
rm -rf "$out.tmp"
mkdir -p "$out.tmp/wasm" "$out.tmp/vendor" "$out.tmp/scenes"
for variant in $variants; do
  cp "$prefix-$variant/bin/rivulet-$variant.js" "$prefix-$variant/bin/rivulet-$variant.wasm" "$out.tmp/wasm/"
  if [ -f "$prefix-$variant/bin/rivulet-$variant.worker.js" ]; then
    cp "$prefix-$variant/bin/rivulet-$variant.worker.js" "$out.tmp/wasm/"
  fi
done
cp web/index.html web/bench.html "$out.tmp/"
cp -r web/js web/css "$out.tmp/"
cp web/node_modules/lil-gui/dist/lil-gui.esm.min.js "$out.tmp/vendor/lil-gui.esm.js"
cp web/node_modules/uplot/dist/uPlot.esm.js "$out.tmp/vendor/uPlot.esm.js"
cp web/node_modules/uplot/dist/uPlot.min.css "$out.tmp/vendor/uPlot.min.css"
cp scenes/*.json "$out.tmp/scenes/" 2>/dev/null || true
node web/tools/scene-index.mjs "$out.tmp/scenes" > "$out.tmp/scenes/index.json"
rm -rf "$out"
mv "$out.tmp" "$out"
echo "build-web: done: $out ($(du -sh "$out" | cut -f1)); serve it with 'make serve'"

#!/usr/bin/env bash
# Installs the Debian packages Rivulet needs that are missing (and the web app's npm packages).
# Safe to run repeatedly: does nothing when everything is there.
set -euo pipefail
packages=(cmake g++ make nlohmann-json3-dev libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
          python3-vtk9 python3-matplotlib python3-numpy emscripten chromium valgrind)
# The Python module (src/python) and its tests.
packages+=(pybind11-dev python3-dev python3-pytest)
packages+=(libassimp-dev)  # mesh obstacles (OBJ, STL)
packages+=(libopenmpi-dev openmpi-bin)  # distributed runs (mpirun -np N)
packages+=(clang-14 libclang-rt-14-dev libfuzzer-14-dev)  # the scene-loader fuzzer (scripts/fuzz.sh)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm: keep whatever node the machine has (e.g. a nodesource build that bundles npm);
# install Debian's only when there is none.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  echo "Installing missing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ -f "$root/web/package.json" ] && [ ! -d "$root/web/node_modules" ]; then
  echo "Installing the web app's npm packages"
  (cd "$root/web" && npm ci --no-audit --no-fund --loglevel=error)
fi

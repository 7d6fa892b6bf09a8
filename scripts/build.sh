#!/usr/bin/env bash
# Configures and builds PERI-VISCO with LAMMPS into ./build (or $PERI_VISCO_BUILD_DIR).
# Extra arguments go to cmake, e.g. -D LAMMPS_SOURCE_DIR=/path/to/lammps.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${PERI_VISCO_BUILD_DIR:-$top/build}
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$top" -B "$build" "${generator[@]}" -D CMAKE_BUILD_TYPE=Release "$@"
elif [ $# -gt 0 ]; then
  cmake -S "$top" -B "$build" "$@"
fi
cmake --build "$build" --parallel "$(nproc)"

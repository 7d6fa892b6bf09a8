#!/usr/bin/env bash
# Configures and builds PERI-VISCO with LAMMPS into ./build (or $PERI_VISCO_BUILD_DIR).
#   scripts/build.sh [cmake arguments] [--target NAME ...]
# cmake arguments, e.g. -D LAMMPS_VERSION=2021 (LAMMPS 4 Jul 2026 by default) or
# -D LAMMPS_SOURCE_DIR=/path/to/lammps, configure the build folder; one LAMMPS tree per folder.
# --target builds only what is named (main.sh: lmp); without it, everything (tests included).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${PERI_VISCO_BUILD_DIR:-$top/build}
cmake_args=() targets=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--target" ]; then
    targets+=(--target "${2:?--target needs a name}")
    shift 2
  else
    cmake_args+=("$1")
    shift
  fi
done
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$top" -B "$build" "${generator[@]}" -D CMAKE_BUILD_TYPE=Release "${cmake_args[@]}"
elif [ ${#cmake_args[@]} -gt 0 ]; then
  cmake -S "$top" -B "$build" "${cmake_args[@]}"
fi
cmake --build "$build" --parallel "$(nproc)" "${targets[@]}"

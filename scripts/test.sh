#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite (serial and 2 and 4 MPI ranks, the
# examples' smoke runs, the plugin in a stock LAMMPS, LAMMPS's own PERI tests).
#   scripts/test.sh [cmake arguments] [-- ctest arguments]
# e.g. PERI_VISCO_BUILD_DIR=build-2021 scripts/test.sh -D LAMMPS_VERSION=2021
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cmake_args=() ctest_args=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; ctest_args=("$@"); break; fi
  cmake_args+=("$1")
  shift
done
"$top/scripts/setup-debian.sh"
"$top/scripts/build.sh" "${cmake_args[@]}"
cd "${PERI_VISCO_BUILD_DIR:-$top/build}"
export GTEST_COLOR=no
ctest --output-on-failure "${ctest_args[@]}"

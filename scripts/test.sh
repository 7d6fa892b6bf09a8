#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite (serial and 2 and 4 MPI ranks).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/setup-debian.sh"
"$top/scripts/build.sh"
cd "${PERI_VISCO_BUILD_DIR:-$top/build}"
export GTEST_COLOR=no
ctest --output-on-failure "$@"

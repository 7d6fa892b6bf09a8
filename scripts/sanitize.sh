#!/usr/bin/env bash
# Builds LAMMPS and PERI-VISCO with AddressSanitizer/LeakSanitizer into build-asan/ (about 15
# minutes here) and runs the serial test suite under it. The three tests that compare with
# LAMMPS's own peri/lps and peri/ves are left out: those styles read an uninitialised array at
# their first setup (see doc/stability.md). Leaks of Open MPI and libc are suppressed.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${PERI_VISCO_ASAN_DIR:-$top/build-asan}
lammps=$(ls -d "$top"/build/_deps/lammps-debian/lammps-*/ 2>/dev/null | head -1 || true)
extra=()
[ -n "$lammps" ] && extra=(-D LAMMPS_SOURCE_DIR="$lammps")
flags="-fsanitize=address -fno-omit-frame-pointer"
cmake -S "$top" -B "$build" -G Ninja -D CMAKE_BUILD_TYPE=RelWithDebInfo -D CMAKE_CXX_FLAGS="$flags" \
  -D CMAKE_EXE_LINKER_FLAGS=-fsanitize=address -D CMAKE_SHARED_LINKER_FLAGS=-fsanitize=address \
  -D CMAKE_MODULE_LINKER_FLAGS=-fsanitize=address "${extra[@]}"
cmake --build "$build" --target peri_visco_tests
supp="$build/lsan.supp"
printf 'leak:libmpi\nleak:libopen-pal\nleak:libopen-rte\nleak:libhwloc\nleak:libevent\nleak:libpmix\nleak:mca_\nleak:ompi_\nleak:opal_\nleak:orte_\n' > "$supp"
cd "$build/unittest"
OMP_NUM_THREADS=1 LAMMPS_POTENTIALS="$top/potentials" ASAN_OPTIONS=detect_leaks=1 \
  LSAN_OPTIONS=suppressions="$supp" GTEST_COLOR=no \
  ../peri_visco_tests --gtest_filter='-PairPeriLPSTC.AgreesWithLammpsPeriLPS:PairPeriLPSVisco.EqualsPeriVesUnderUniformDilatation:PairPeriLPSVisco.ConservesMomentumWhereLammpsPeriVesDoesNot' \
  2>&1 | tee sanitize.log || true
echo "Leaks attributed to PERI-VISCO sources:"
grep -A16 '^Direct leak' sanitize.log | grep -c 'src/PERI-VISCO/' || true
grep -q 'ERROR: AddressSanitizer' sanitize.log && { echo 'invalid memory access found'; exit 1; }
grep -q '\[  PASSED  \]' sanitize.log

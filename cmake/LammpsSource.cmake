# Provides LAMMPS_SOURCE_DIR and PERI_VISCO_LAMMPS_VERSION (YYYYMMDD): the user's own tree if
# given (-D LAMMPS_SOURCE_DIR=<tree>), otherwise Debian's source package of the release that
# LAMMPS_VERSION names, fetched by scripts/fetch-lammps.sh into a cache shared by build folders:
#   2026 (default)  LAMMPS  4 Jul 2026, Debian unstable
#   2025            LAMMPS  4 Feb 2025, Debian testing
#   2021            LAMMPS 29 Sep 2021, Debian 12
include(LammpsVersion)

set(LAMMPS_SOURCE_DIR "" CACHE PATH "Your LAMMPS source tree (empty: Debian's, see LAMMPS_VERSION)")
set(LAMMPS_VERSION 2026 CACHE STRING
  "LAMMPS release fetched from Debian when LAMMPS_SOURCE_DIR is empty: 2026, 2025 or 2021")
set_property(CACHE LAMMPS_VERSION PROPERTY STRINGS 2026 2025 2021)
set(PERI_VISCO_CACHE "" CACHE PATH
  "Where fetched LAMMPS trees are kept (empty: \$PERI_VISCO_CACHE, else ~/.cache/peri-visco)")

if(LAMMPS_SOURCE_DIR)
  set(_tree ${LAMMPS_SOURCE_DIR})
else()
  if(NOT LAMMPS_VERSION MATCHES "^(2026|2025|2021)$")
    message(FATAL_ERROR "LAMMPS_VERSION=${LAMMPS_VERSION}: give 2026, 2025 or 2021, or "
      "-D LAMMPS_SOURCE_DIR=<your LAMMPS tree>")
  endif()
  execute_process(COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fetch-lammps.sh ${LAMMPS_VERSION}
      ${PERI_VISCO_CACHE}
    RESULT_VARIABLE _rc OUTPUT_VARIABLE _tree OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "Fetching LAMMPS ${LAMMPS_VERSION} from Debian's source archive failed "
      "(see above). Run scripts/setup-debian.sh, or pass -D LAMMPS_SOURCE_DIR=<your LAMMPS tree>.")
  endif()
endif()

if(NOT EXISTS ${_tree}/cmake/CMakeLists.txt OR NOT EXISTS ${_tree}/src/PERI)
  message(FATAL_ERROR "${_tree} is not a LAMMPS tree with src/PERI")
endif()
# LAMMPS's own configuration is cached in this build folder: one tree per folder
if(PERI_VISCO_CONFIGURED_TREE AND NOT PERI_VISCO_CONFIGURED_TREE STREQUAL _tree)
  message(FATAL_ERROR "This build folder was configured with the LAMMPS tree "
    "${PERI_VISCO_CONFIGURED_TREE}; use another build folder for ${_tree} "
    "(PERI_VISCO_BUILD_DIR=build-<version> scripts/build.sh ...)")
endif()
set(PERI_VISCO_CONFIGURED_TREE ${_tree} CACHE INTERNAL "the LAMMPS tree of this build folder")
set(LAMMPS_TREE ${_tree})

peri_visco_lammps_version(${LAMMPS_TREE} PERI_VISCO_LAMMPS_VERSION)
if(PERI_VISCO_LAMMPS_VERSION LESS 20210929)
  message(FATAL_ERROR "LAMMPS ${PERI_VISCO_LAMMPS_VERSION} in ${LAMMPS_TREE}: PERI-VISCO needs "
    "29 Sep 2021 or newer")
endif()
message(STATUS "LAMMPS source: ${LAMMPS_TREE} (version ${PERI_VISCO_LAMMPS_VERSION})")

# Provides LAMMPS_SOURCE_DIR: the user's own tree if given, otherwise Debian's source package of
# LAMMPS (29 Sep 2021, update 2) unpacked into the build tree with `apt-get source lammps`.
#
# apt-get source needs a deb-src entry: scripts/setup-debian.sh adds one derived from the machine's
# existing Debian entry (it needs root; the message below says what to run otherwise).

set(LAMMPS_SOURCE_DIR "" CACHE PATH "LAMMPS source tree (29 Sep 2021 or newer); empty: fetch Debian's")

if(NOT LAMMPS_SOURCE_DIR)
  set(_fetch_dir ${CMAKE_BINARY_DIR}/_deps/lammps-debian)
  file(GLOB _unpacked LIST_DIRECTORIES true "${_fetch_dir}/lammps-*")
  list(FILTER _unpacked EXCLUDE REGEX "\\.(tar|dsc|xz|gz)")
  if(NOT _unpacked)
    find_program(APT_GET apt-get)
    find_program(DPKG_SOURCE dpkg-source)
    if(NOT APT_GET OR NOT DPKG_SOURCE)
      message(FATAL_ERROR "No LAMMPS source tree given and apt-get/dpkg-source are missing.\n"
        "Either pass -D LAMMPS_SOURCE_DIR=<lammps tree>, or on Debian run (as root):\n"
        "  scripts/setup-debian.sh")
    endif()
    file(MAKE_DIRECTORY ${_fetch_dir})
    message(STATUS "Fetching Debian's LAMMPS source package into ${_fetch_dir}")
    execute_process(COMMAND ${APT_GET} source lammps
      WORKING_DIRECTORY ${_fetch_dir}
      RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    file(GLOB _unpacked LIST_DIRECTORIES true "${_fetch_dir}/lammps-*")
    list(FILTER _unpacked EXCLUDE REGEX "\\.(tar|dsc|xz|gz)")
    if(NOT _rc EQUAL 0 OR NOT _unpacked)
      message(FATAL_ERROR "`apt-get source lammps` failed:\n${_err}\n"
        "It needs a deb-src entry next to the Debian 'deb' entry. As root, run:\n"
        "  scripts/setup-debian.sh\n"
        "or pass -D LAMMPS_SOURCE_DIR=<your LAMMPS tree>.")
    endif()
  endif()
  list(GET _unpacked 0 _tree)
  set(LAMMPS_SOURCE_DIR ${_tree} CACHE PATH
    "LAMMPS source tree (29 Sep 2021 or newer); empty: fetch Debian's" FORCE)
endif()

if(NOT EXISTS ${LAMMPS_SOURCE_DIR}/cmake/CMakeLists.txt OR NOT EXISTS ${LAMMPS_SOURCE_DIR}/src/PERI)
  message(FATAL_ERROR "LAMMPS_SOURCE_DIR=${LAMMPS_SOURCE_DIR} is not a LAMMPS tree with src/PERI")
endif()

# LAMMPS_VERSION_NUMBER (YYYYMMDD) for source guards: newer trees define it in version.h,
# 29 Sep 2021 does not, so derive it from the LAMMPS_VERSION string.
file(STRINGS ${LAMMPS_SOURCE_DIR}/src/version.h _version_line REGEX "define LAMMPS_VERSION ")
string(REGEX MATCH "\"([0-9]+) ([A-Za-z]+) ([0-9]+)\"" _m "${_version_line}")
set(_day ${CMAKE_MATCH_1})
set(_mon ${CMAKE_MATCH_2})
set(_year ${CMAKE_MATCH_3})
set(_months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)
list(FIND _months ${_mon} _mi)
math(EXPR _mi "${_mi} + 1")
if(_mi LESS 10)
  set(_mi "0${_mi}")
endif()
if(_day LESS 10)
  set(_day "0${_day}")
endif()
set(PERI_VISCO_LAMMPS_VERSION "${_year}${_mi}${_day}")
message(STATUS "LAMMPS source: ${LAMMPS_SOURCE_DIR} (version ${PERI_VISCO_LAMMPS_VERSION})")

# PERI-VISCO: ordinary state-based peridynamics for laminated glass under impact, as a LAMMPS package.
#
# Builds LAMMPS (PERI, PLUGIN, OPENMP, MPI) as a shared library with the PERI-VISCO styles
# registered in it (so `lmp` knows them without `plugin load`), the same sources again as a
# plugin (plugin/CMakeLists.txt: `plugin load peri-visco-plugin.so`, or LAMMPS_PLUGIN_PATH) for
# other LAMMPS builds of the same version, and the tests. The LAMMPS tree: cmake/LammpsSource.cmake
# (LAMMPS 4 Jul 2026 by default, -D LAMMPS_VERSION=2025|2021, or -D LAMMPS_SOURCE_DIR=<tree>).
cmake_minimum_required(VERSION 3.18)
project(peri-visco CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(PERI_VISCO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PERI_VISCO_BUILD_PLUGIN "Build the plugin shared object" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LammpsSource)

# ---- LAMMPS, with only what the scenes need -------------------------------------------------
set(BUILD_SHARED_LIBS ON CACHE BOOL "" FORCE)
set(BUILD_MPI ON CACHE BOOL "" FORCE)
set(BUILD_OMP ON CACHE BOOL "" FORCE)
set(LAMMPS_EXCEPTIONS ON CACHE BOOL "" FORCE)
set(PKG_PERI ON CACHE BOOL "" FORCE)
set(PKG_PLUGIN ON CACHE BOOL "" FORCE)
set(PKG_OPENMP ON CACHE BOOL "" FORCE)
# dump image: in LAMMPS's core up to 2025, its own GRAPHICS package since
if(EXISTS ${LAMMPS_TREE}/src/GRAPHICS)
  set(PKG_GRAPHICS ON CACHE BOOL "" FORCE)
endif()
set(WITH_PNG ON CACHE BOOL "" FORCE)
set(WITH_JPEG ON CACHE BOOL "" FORCE)
set(WITH_FFMPEG OFF CACHE BOOL "" FORCE)
set(BUILD_TOOLS OFF CACHE BOOL "" FORCE)
set(BUILD_DOC OFF CACHE BOOL "" FORCE)
set(ENABLE_TESTING OFF CACHE BOOL "" FORCE)
set(FFT KISS CACHE STRING "" FORCE)   # no style here uses an FFT

set(PERI_VISCO_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/PERI-VISCO)
file(GLOB PERI_VISCO_SOURCES CONFIGURE_DEPENDS ${PERI_VISCO_SOURCE_DIR}/[^.]*.cpp)
list(FILTER PERI_VISCO_SOURCES EXCLUDE REGEX "peri_visco_plugin\\.cpp$")
file(GLOB PERI_VISCO_HEADERS CONFIGURE_DEPENDS ${PERI_VISCO_SOURCE_DIR}/[^.]*.h)

# Register our style headers in LAMMPS's global style lists before its CMakeLists generates
# style_*.h; this is the same global property its RegisterStyles() appends to.
foreach(_h ${PERI_VISCO_HEADERS})
  file(STRINGS ${_h} _is_pair LIMIT_COUNT 1 REGEX "PairStyle\\(")
  file(STRINGS ${_h} _is_fix LIMIT_COUNT 1 REGEX "FixStyle\\(")
  file(STRINGS ${_h} _is_compute LIMIT_COUNT 1 REGEX "ComputeStyle\\(")
  if(_is_pair)
    set_property(GLOBAL APPEND PROPERTY PAIR ${_h})
  endif()
  if(_is_fix)
    set_property(GLOBAL APPEND PROPERTY FIX ${_h})
  endif()
  if(_is_compute)
    set_property(GLOBAL APPEND PROPERTY COMPUTE ${_h})
  endif()
endforeach()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_subdirectory(${LAMMPS_TREE}/cmake ${CMAKE_BINARY_DIR}/lammps EXCLUDE_FROM_ALL)

target_sources(lammps PRIVATE ${PERI_VISCO_SOURCES})
target_include_directories(lammps PRIVATE ${PERI_VISCO_SOURCE_DIR})
target_compile_definitions(lammps PRIVATE PERI_VISCO_LAMMPS_VERSION=${PERI_VISCO_LAMMPS_VERSION}
  PERI_VISCO_POTENTIALS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/potentials")

add_custom_target(peri-visco-lmp ALL DEPENDS lmp lammps)

# the bond loops' square roots and divisions as SIMD loops: math functions need not set errno,
# and selects on floating-point compares may be evaluated on both sides (no trap handlers);
# no multiply-add contracted to FMA (the SIMD clones for AVX-512 and the baseline must give the
# same bits). None changes a result (no reassociation, no fast-math); these sources only.
set(PERI_VISCO_MATH_OPTIONS "")
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(PERI_VISCO_MATH_OPTIONS -fno-math-errno -fno-trapping-math -ffp-contract=off)
endif()
set_source_files_properties(${PERI_VISCO_SOURCES} TARGET_DIRECTORY lammps
  PROPERTIES COMPILE_OPTIONS "${PERI_VISCO_MATH_OPTIONS}")

# ---- the plugin: the same sources, loaded with `plugin load` ---------------------------------
if(PERI_VISCO_BUILD_PLUGIN)
  add_subdirectory(plugin)
endif()

# ---- tests -----------------------------------------------------------------------------------
if(PERI_VISCO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(unittest)
endif()

# PERI-VISCO as a LAMMPS plugin alone, for a LAMMPS you already have (built with PERI and PLUGIN):
#
#   cmake -S plugin -B build-plugin -D LAMMPS_SOURCE_DIR=<your LAMMPS tree, or its src folder>
#   cmake --build build-plugin
#   lmp -in case.in    with    plugin load build-plugin/peri-visco-plugin.so
#                      or      LAMMPS_PLUGIN_PATH=build-plugin lmp -in case.in
#
# Modelled on LAMMPS's own plugin template (examples/plugins/CMakeLists.txt): only the LAMMPS
# headers of the tree are used (the symbols come from the lmp that loads the plugin), C++17, MPI
# (or the STUBS of a serial LAMMPS with -D BUILD_MPI=off), OpenMP for the /omp styles. The tree
# must be the one the loading LAMMPS was built from (LAMMPS warns when the versions differ), with
# the same integer sizes (LAMMPS_SIZES). The project's own CMakeLists.txt builds the plugin
# through this file too.
cmake_minimum_required(VERSION 3.18)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(peri-visco-plugin CXX)
  if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
    message(FATAL_ERROR "Build the plugin in a build folder: cmake -S plugin -B build-plugin ...")
  endif()
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/../cmake)
  include(LammpsVersion)
  set(LAMMPS_SOURCE_DIR "" CACHE PATH "The LAMMPS tree (or its src folder) of the loading lmp")
  if(NOT LAMMPS_SOURCE_DIR)
    message(FATAL_ERROR "Give the LAMMPS tree the plugin is for: -D LAMMPS_SOURCE_DIR=<tree>")
  endif()
  if(EXISTS ${LAMMPS_SOURCE_DIR}/src/version.h)
    set(LAMMPS_TREE ${LAMMPS_SOURCE_DIR})
  elseif(EXISTS ${LAMMPS_SOURCE_DIR}/version.h)
    get_filename_component(LAMMPS_TREE ${LAMMPS_SOURCE_DIR}/.. ABSOLUTE)
  else()
    message(FATAL_ERROR "LAMMPS_SOURCE_DIR=${LAMMPS_SOURCE_DIR} holds no version.h or src/version.h")
  endif()
  peri_visco_lammps_version(${LAMMPS_TREE} PERI_VISCO_LAMMPS_VERSION)
  set(LAMMPS_SIZES smallbig CACHE STRING "LAMMPS integer sizes of the loading lmp")
  option(BUILD_MPI "The loading lmp uses MPI (off: LAMMPS's serial STUBS)" ON)
  set(PERI_VISCO_TOP ${CMAKE_CURRENT_SOURCE_DIR}/..)
  message(STATUS "PERI-VISCO plugin for LAMMPS ${PERI_VISCO_LAMMPS_VERSION} in ${LAMMPS_TREE}")
else()
  # inside the project's build: its tree and options
  set(LAMMPS_SIZES smallbig)
  set(BUILD_MPI ON)
  set(PERI_VISCO_TOP ${CMAKE_SOURCE_DIR})
endif()

set(PERI_VISCO_SOURCE_DIR ${PERI_VISCO_TOP}/src/PERI-VISCO)
file(GLOB PERI_VISCO_PLUGIN_SOURCES CONFIGURE_DEPENDS ${PERI_VISCO_SOURCE_DIR}/[^.]*.cpp)

add_library(peri-visco-plugin MODULE ${PERI_VISCO_PLUGIN_SOURCES})
# LAMMPS 2025 and later need C++17; older trees take it as well
set_target_properties(peri-visco-plugin PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  CXX_EXTENSIONS OFF PREFIX "" OUTPUT_NAME peri-visco-plugin SUFFIX ".so"
  CXX_VISIBILITY_PRESET hidden)
target_include_directories(peri-visco-plugin PRIVATE ${PERI_VISCO_SOURCE_DIR}
  ${LAMMPS_TREE}/src ${LAMMPS_TREE}/src/PERI ${LAMMPS_TREE}/src/PLUGIN)
string(TOUPPER ${LAMMPS_SIZES} _sizes)
# material files: as given, in $LAMMPS_POTENTIALS, in this source tree's potentials folder
target_compile_definitions(peri-visco-plugin PRIVATE LAMMPS_${_sizes} LAMMPS_EXCEPTIONS
  PERI_VISCO_LAMMPS_VERSION=${PERI_VISCO_LAMMPS_VERSION}
  PERI_VISCO_POTENTIALS_DIR="${PERI_VISCO_TOP}/potentials")
if(BUILD_MPI)
  set(MPI_CXX_SKIP_MPICXX TRUE)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(peri-visco-plugin PRIVATE MPI::MPI_CXX)
else()
  target_include_directories(peri-visco-plugin PRIVATE ${LAMMPS_TREE}/src/STUBS)
endif()
# the /omp styles' threads
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(peri-visco-plugin PRIVATE OpenMP::OpenMP_CXX)
endif()
# the bond loops' floating-point options (see the project's CMakeLists.txt): none changes a result
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(peri-visco-plugin PRIVATE -fno-math-errno -fno-trapping-math
    -ffp-contract=off)
endif()
# symbols come from the LAMMPS that loads the plugin
if(APPLE)
  target_link_options(peri-visco-plugin PRIVATE -undefined dynamic_lookup)
endif()
# LAMMPS_PLUGIN_PATH loads the files whose names end in plugin.so; `plugin load` takes any name,
# and peri-visco.so is the name of earlier releases of this package
add_custom_command(TARGET peri-visco-plugin POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink peri-visco-plugin.so
          $<TARGET_FILE_DIR:peri-visco-plugin>/peri-visco.so)
include(GNUInstallDirs)
install(TARGETS peri-visco-plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/lammps/plugins)

# PERI-VISCO tests: GoogleTest executables linked to the LAMMPS library built alongside, run by
# ctest serially and under mpirun with 2 and 4 ranks.
find_package(GTest REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)

set(PERI_TEST_INCLUDES ${LAMMPS_TREE}/src ${LAMMPS_TREE}/src/PERI
    ${PERI_VISCO_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
set(PERI_TEST_DEFINES LAMMPS_SMALLBIG LAMMPS_EXCEPTIONS
    PERI_VISCO_LAMMPS_VERSION=${PERI_VISCO_LAMMPS_VERSION})

function(peri_test_executable name)
  add_executable(${name} ${ARGN} test_main.cpp)
  target_include_directories(${name} PRIVATE ${PERI_TEST_INCLUDES})
  target_compile_definitions(${name} PRIVATE ${PERI_TEST_DEFINES})
  target_link_libraries(${name} PRIVATE lammps GTest::GTest MPI::MPI_CXX)
  # LAMMPS 2025 and later need C++17 in their headers
  set_target_properties(${name} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  add_dependencies(peri-visco-tests ${name})
endfunction()

add_custom_target(peri-visco-tests ALL)

peri_test_executable(peri_visco_tests
  test_pair_peri_lps_tc.cpp
  test_bad_input.cpp
  test_material_file.cpp
  test_pair_peri_lps_visco.cpp
  test_fix_peri_damage.cpp
  test_fix_peri_adhesion.cpp
  test_fix_peri_impactor.cpp
  test_stability.cpp
  test_pair_search.cpp
  test_surface_correction.cpp)

peri_test_executable(peri_visco_plugin_tests test_plugin.cpp)
target_compile_definitions(peri_visco_plugin_tests PRIVATE
  PERI_VISCO_PLUGIN_PATH="$<TARGET_FILE:peri-visco-plugin>")
add_dependencies(peri_visco_plugin_tests peri-visco-plugin)

# Open MPI refuses root and more ranks than cores unless told
set(PERI_MPI_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1
    LAMMPS_POTENTIALS=${CMAKE_SOURCE_DIR}/potentials)

foreach(np 1 2 4)
  add_test(NAME peri_visco_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${MPIEXEC_PREFLAGS}
            $<TARGET_FILE:peri_visco_tests> ${MPIEXEC_POSTFLAGS}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(peri_visco_np${np} PROPERTIES ENVIRONMENT "${PERI_MPI_ENV}"
    PROCESSORS ${np} TIMEOUT 400)
endforeach()

add_test(NAME peri_visco_plugin COMMAND peri_visco_plugin_tests
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(peri_visco_plugin PROPERTIES ENVIRONMENT "${PERI_MPI_ENV}")

# ---- the plugin route a LAMMPS user takes --------------------------------------------------
# A stock LAMMPS built by its own CMake from the same tree (PERI and PLUGIN, none of our
# sources) loads the plugin with `plugin load` and, through LAMMPS_PLUGIN_PATH, by itself
# (LAMMPS 2022 and later), and runs the laminated scene to the same final state, bit for bit,
# as the lmp this project builds.
if(PERI_VISCO_LAMMPS_VERSION GREATER_EQUAL 20220623)
  set(_stock_default ON)
else()
  set(_stock_default OFF)    # no plugin autoload; `plugin load` is tested by peri_visco_plugin
endif()
option(PERI_VISCO_STOCK_LAMMPS_TESTS
  "Build a stock LAMMPS of the same tree and test the plugin route with it" ${_stock_default})
set(PERI_LAMINATE ${CMAKE_CURRENT_SOURCE_DIR}/inputs/in.laminate)
set(PERI_RUNS ${CMAKE_CURRENT_BINARY_DIR}/runs)
set(PERI_PLUGIN_FILE $<TARGET_FILE:peri-visco-plugin>)
set(PERI_PLUGIN_DIR $<TARGET_FILE_DIR:peri-visco-plugin>)

add_test(NAME laminate_builtin_run
  COMMAND ${CMAKE_COMMAND} -E env ${PERI_MPI_ENV} $<TARGET_FILE:lmp> -in ${PERI_LAMINATE}
          -log none -var out ${PERI_RUNS}/builtin)
if(PERI_VISCO_STOCK_LAMMPS_TESTS)
  include(ExternalProject)
  set(STOCK_LMP ${CMAKE_BINARY_DIR}/stock-lammps/lmp)
  ExternalProject_Add(stock-lammps
    SOURCE_DIR ${LAMMPS_TREE}/cmake
    BINARY_DIR ${CMAKE_BINARY_DIR}/stock-lammps
    CMAKE_ARGS -D PKG_PERI=on -D PKG_PLUGIN=on -D CMAKE_BUILD_TYPE=Release
               -D CMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
               -D CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    BUILD_BYPRODUCTS ${STOCK_LMP}
    INSTALL_COMMAND ""
    USES_TERMINAL_BUILD ON)
  add_dependencies(peri-visco-tests stock-lammps)

  add_test(NAME stock_lmp_loads_plugin
    COMMAND ${STOCK_LMP} -in ${CMAKE_CURRENT_SOURCE_DIR}/inputs/in.plugin-list -log none
            -var load "plugin load ${PERI_PLUGIN_FILE}")
  add_test(NAME stock_lmp_autoloads_plugin
    COMMAND ${CMAKE_COMMAND} -E env LAMMPS_PLUGIN_PATH=${PERI_PLUGIN_DIR}
            ${STOCK_LMP} -in ${CMAKE_CURRENT_SOURCE_DIR}/inputs/in.plugin-list -log none)
  set_tests_properties(stock_lmp_loads_plugin stock_lmp_autoloads_plugin PROPERTIES
    PASS_REGULAR_EXPRESSION
    "pair style plugin peri/lps-visco.*fix style plugin PERI_NEIGH/VISCO.*fix style plugin peri/impactor"
    FAIL_REGULAR_EXPRESSION "ERROR")
  add_test(NAME laminate_plugin_run
    COMMAND ${CMAKE_COMMAND} -E env ${PERI_MPI_ENV} ${STOCK_LMP} -in ${PERI_LAMINATE}
            -log none -var out ${PERI_RUNS}/plugin -var load "plugin load ${PERI_PLUGIN_FILE}")
  add_test(NAME laminate_autoload_run
    COMMAND ${CMAKE_COMMAND} -E env ${PERI_MPI_ENV} LAMMPS_PLUGIN_PATH=${PERI_PLUGIN_DIR}
            ${STOCK_LMP} -in ${PERI_LAMINATE} -log none -var out ${PERI_RUNS}/autoload)
  # the plugin as a user builds it alone (plugin/CMakeLists.txt, README), loaded by the stock lmp
  set(_standalone ${CMAKE_BINARY_DIR}/standalone-plugin)
  add_test(NAME standalone_plugin_build
    COMMAND sh -c "${CMAKE_COMMAND} -S ${CMAKE_SOURCE_DIR}/plugin -B ${_standalone} -G '${CMAKE_GENERATOR}' -D LAMMPS_SOURCE_DIR=${LAMMPS_TREE}/src -D CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} > ${_standalone}.log 2>&1 && ${CMAKE_COMMAND} --build ${_standalone} >> ${_standalone}.log 2>&1 || { tail -30 ${_standalone}.log; exit 1; }")
  set_tests_properties(standalone_plugin_build PROPERTIES FIXTURES_SETUP standalone_plugin
    TIMEOUT 900)
  add_test(NAME laminate_standalone_run
    COMMAND ${CMAKE_COMMAND} -E env ${PERI_MPI_ENV} ${STOCK_LMP} -in ${PERI_LAMINATE}
            -log none -var out ${PERI_RUNS}/standalone
            -var load "plugin load ${_standalone}/peri-visco-plugin.so")
  foreach(route plugin autoload standalone)
    add_test(NAME laminate_${route}_equals_builtin
      COMMAND ${CMAKE_COMMAND} -E compare_files ${PERI_RUNS}/builtin/final.dump
              ${PERI_RUNS}/${route}/final.dump)
    set_tests_properties(laminate_${route}_equals_builtin PROPERTIES
      FIXTURES_REQUIRED "laminate_builtin;laminate_${route}")
    set(_needs laminate_folders)
    if(route STREQUAL "standalone")
      list(APPEND _needs standalone_plugin)
    endif()
    set_tests_properties(laminate_${route}_run PROPERTIES FIXTURES_SETUP laminate_${route}
      FIXTURES_REQUIRED "${_needs}" PASS_REGULAR_EXPRESSION "Total wall time"
      FAIL_REGULAR_EXPRESSION "ERROR|WARNING")
  endforeach()
endif()
add_test(NAME laminate_folders COMMAND ${CMAKE_COMMAND} -E make_directory ${PERI_RUNS}/builtin
  ${PERI_RUNS}/plugin ${PERI_RUNS}/autoload ${PERI_RUNS}/standalone)
set_tests_properties(laminate_folders PROPERTIES FIXTURES_SETUP laminate_folders)
set_tests_properties(laminate_builtin_run PROPERTIES FIXTURES_SETUP laminate_builtin
  FIXTURES_REQUIRED laminate_folders PASS_REGULAR_EXPRESSION "Total wall time"
  FAIL_REGULAR_EXPRESSION "ERROR|WARNING")

# ---- LAMMPS's own PERI tests with our styles registered ------------------------------------
# (LAMMPS 2026 ships unittest/force-styles/test_pair_peri.cpp: peri/pmb, peri/lps, peri/ves,
# peri/eps, their /omp variants); built against the lammps library of this project, the one
# whose lmp lists our styles (lmp_lists_styles)
set(_lammps_peri_test ${LAMMPS_TREE}/unittest/force-styles/test_pair_peri.cpp)
if(EXISTS ${_lammps_peri_test})
  add_executable(lammps_test_pair_peri ${_lammps_peri_test})
  target_include_directories(lammps_test_pair_peri PRIVATE ${LAMMPS_TREE}/src)
  target_compile_definitions(lammps_test_pair_peri PRIVATE LAMMPS_SMALLBIG)
  target_link_libraries(lammps_test_pair_peri PRIVATE lammps GTest::gmock MPI::MPI_CXX)
  set_target_properties(lammps_test_pair_peri PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  add_dependencies(peri-visco-tests lammps_test_pair_peri)
  add_test(NAME lammps_peri_tests COMMAND lammps_test_pair_peri)
  set_tests_properties(lammps_peri_tests PROPERTIES ENVIRONMENT "${PERI_MPI_ENV}")
endif()

# ---- an unstable run stops with our message, in the screen file and the log -----------------
# the laminated scene at 7.9 times its stable time step (1e-6 s; the bonds' bound is 1.27e-7 s)
foreach(np 1 2)
  add_test(NAME unstable_run_message_np${np}
    COMMAND ${CMAKE_COMMAND} -E env ${PERI_MPI_ENV} sh ${CMAKE_CURRENT_SOURCE_DIR}/unstable_run.sh
            $<TARGET_FILE:lmp> ${np} ${PERI_RUNS}/unstable-np${np} ${PERI_LAMINATE} 1.0e-6)
  set_tests_properties(unstable_run_message_np${np} PROPERTIES PROCESSORS ${np})
endforeach()

# `lmp -h` of the binary this project builds lists the new styles
add_test(NAME lmp_lists_styles COMMAND $<TARGET_FILE:lmp> -h)
set_tests_properties(lmp_lists_styles PROPERTIES
  PASS_REGULAR_EXPRESSION "peri/lps-tc.*peri/lps-visco|peri/lps-visco.*peri/lps-tc")

# the examples run (short, coarse versions) and write their outputs; a check reads them back
# (Debian's python3 with numpy, from python3-matplotlib)
find_program(PERI_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(PERI_EXAMPLES ${CMAKE_SOURCE_DIR}/examples)
set(PERI_SMOKE ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set(PERI_EXAMPLE_ENV "OMP_NUM_THREADS=1;LMP=$<TARGET_FILE:lmp>")

# fresh output folders for the smoke runs
add_test(NAME example_smoke_folders COMMAND ${CMAKE_COMMAND} -E
  rm -rf ${PERI_SMOKE})
add_test(NAME example_smoke_folders_made COMMAND ${CMAKE_COMMAND} -E make_directory
  ${PERI_SMOKE}/lg-beam ${PERI_SMOKE}/lg-beam-pals-theta ${PERI_SMOKE}/lg-plate ${PERI_SMOKE}/sweeps
  ${PERI_SMOKE}/creep-plate)
set_tests_properties(example_smoke_folders PROPERTIES FIXTURES_SETUP smoke_folders_gone)
set_tests_properties(example_smoke_folders_made PROPERTIES FIXTURES_SETUP smoke_folders
  FIXTURES_REQUIRED smoke_folders_gone)

# the coarse runs are defined once, in examples/results_check.py (scripts/results.py --run makes
# the same runs and stores what they give in doc/results/coarse/)
set(PERI_RESULTS_CHECK ${PERI_EXAMPLES}/results_check.py)
add_test(NAME example_lg_beam_smoke
  COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} run lg-beam ${PERI_SMOKE}/lg-beam)
add_test(NAME example_lg_beam_pals_theta_smoke
  COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} run lg-beam-pals-theta
          ${PERI_SMOKE}/lg-beam-pals-theta)
add_test(NAME example_lg_plate_smoke
  COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} run lg-plate ${PERI_SMOKE}/lg-plate)
add_test(NAME example_lg_beam_sweeps_smoke
  COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} run lg-beam-sweeps ${PERI_SMOKE}/sweeps)
foreach(case lg_beam lg_beam_pals_theta lg_plate lg_beam_sweeps)
  set_tests_properties(example_${case}_smoke PROPERTIES ENVIRONMENT "${PERI_EXAMPLE_ENV}"
    FIXTURES_SETUP ${case}_outputs FIXTURES_REQUIRED smoke_folders
    PASS_REGULAR_EXPRESSION "Total wall time"
    FAIL_REGULAR_EXPRESSION "ERROR|WARNING|nan|inf ")
endforeach()
# the creep plate's driver runs 2 ms of the strip and compares it with the analytic solution
add_test(NAME example_creep_plate_smoke
  COMMAND ${PERI_PYTHON3} creep.py --quick --force --runs ${PERI_SMOKE}/creep-plate
  WORKING_DIRECTORY ${PERI_EXAMPLES}/creep-plate)
set_tests_properties(example_creep_plate_smoke PROPERTIES ENVIRONMENT "${PERI_EXAMPLE_ENV}"
  FIXTURES_REQUIRED smoke_folders FIXTURES_SETUP creep_plate_outputs
  PASS_REGULAR_EXPRESSION "creep-plate smoke run: sane")
# the thin plates' energy study (issue 23's measure): its harness on a 2-layer plate
add_test(NAME example_plate_energy_smoke
  COMMAND ${PERI_PYTHON3} plate_energy.py --quick --runs ${PERI_SMOKE}/plate-energy
  WORKING_DIRECTORY ${PERI_EXAMPLES}/plate-energy)
set_tests_properties(example_plate_energy_smoke PROPERTIES ENVIRONMENT "${PERI_EXAMPLE_ENV}"
  FIXTURES_REQUIRED smoke_folders FIXTURES_SETUP plate_energy_outputs
  PASS_REGULAR_EXPRESSION "plate-energy smoke run: sane")
# the same plate with the surface correction (pair_style ... surface pals-theta)
add_test(NAME example_plate_energy_pals_theta_smoke
  COMMAND ${PERI_PYTHON3} plate_energy.py --quick --surface "surface pals-theta"
          --runs ${PERI_SMOKE}/plate-energy
  WORKING_DIRECTORY ${PERI_EXAMPLES}/plate-energy)
set_tests_properties(example_plate_energy_pals_theta_smoke PROPERTIES
  ENVIRONMENT "${PERI_EXAMPLE_ENV}" FIXTURES_REQUIRED smoke_folders
  FIXTURES_SETUP plate_energy_outputs PASS_REGULAR_EXPRESSION "plate-energy smoke run: sane")
# an independent model of those plates' energies (numpy) reproduces peri/lps-tc's on the
# 2-layer plate, whose every family is cut by its faces, without a correction and with
# pals-theta (its dilatation influence functions solved per particle, its own cross sum in
# the force state); with the other corrections it compares
add_test(NAME example_plate_energy_model_agrees
  COMMAND ${PERI_PYTHON3} corrections.py --layers 2 --check ${PERI_SMOKE}/plate-energy
  WORKING_DIRECTORY ${PERI_EXAMPLES}/plate-energy)
set_tests_properties(example_plate_energy_model_agrees PROPERTIES
  FIXTURES_REQUIRED plate_energy_outputs PASS_REGULAR_EXPRESSION "corrections: sane")
# the laminated beam in quasi-static three-point bending (issue 23's check 3): the all-glass
# beam and the layered end (PVB 0.01 MPa) at rest within 2 % of beam theory with the plies'
# LPS stiffness from that model (about 50 s)
add_test(NAME example_lg_beam_bending_agrees
  COMMAND ${PERI_PYTHON3} bending.py --quick --force --runs ${PERI_SMOKE}/lg-beam-bending
  WORKING_DIRECTORY ${PERI_EXAMPLES}/lg-beam-bending)
set_tests_properties(example_lg_beam_bending_agrees PROPERTIES ENVIRONMENT "${PERI_EXAMPLE_ENV}"
  FIXTURES_REQUIRED smoke_folders PASS_REGULAR_EXPRESSION "lg-beam-bending quick run: agrees")

# what the coarse runs give against what doc/results/coarse/ stores (3 %): a change that moves
# the physics fails here until scripts/results.py --run has regenerated the stored results
foreach(case lg-beam lg-beam-pals-theta lg-plate lg-beam-sweeps creep-plate)
  string(REPLACE "-" "_" _fixture ${case})
  set(_folder ${case})
  if(case STREQUAL "lg-beam-sweeps")
    set(_folder sweeps)
  endif()
  add_test(NAME example_${_fixture}_gives_stored_results
    COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} check ${case} ${PERI_SMOKE}/${_folder})
  set_tests_properties(example_${_fixture}_gives_stored_results PROPERTIES
    FIXTURES_REQUIRED ${_fixture}_outputs)
endforeach()
# the paper's beam at its resolution (case 3.3, dx 1.5 mm, 300 us, about 40 s): its crack starts
# and force peak against the report's headline beam, doc/results/lg-beam/beam.json
add_test(NAME example_lg_beam_paper_run
  COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} run lg-beam-paper ${PERI_SMOKE}/lg-beam-paper)
set_tests_properties(example_lg_beam_paper_run PROPERTIES ENVIRONMENT "${PERI_EXAMPLE_ENV}"
  FIXTURES_SETUP lg_beam_paper_outputs FIXTURES_REQUIRED smoke_folders
  PASS_REGULAR_EXPRESSION "Total wall time" FAIL_REGULAR_EXPRESSION "ERROR")
add_test(NAME example_lg_beam_paper_gives_stored_results
  COMMAND ${PERI_PYTHON3} ${PERI_RESULTS_CHECK} check lg-beam-paper ${PERI_SMOKE}/lg-beam-paper)
set_tests_properties(example_lg_beam_paper_gives_stored_results PROPERTIES
  FIXTURES_REQUIRED lg_beam_paper_outputs)

add_test(NAME example_lg_beam_outputs
  COMMAND ${PERI_PYTHON3} ${PERI_EXAMPLES}/smoke_check.py ${PERI_SMOKE}/lg-beam 3.13 10e-3 10e-3 3e-3
          damage-1300.png dump.lg-beam.1500)
set_tests_properties(example_lg_beam_outputs PROPERTIES FIXTURES_REQUIRED lg_beam_outputs)
add_test(NAME example_lg_plate_outputs
  COMMAND ${PERI_PYTHON3} ${PERI_EXAMPLES}/smoke_check.py ${PERI_SMOKE}/lg-plate 6.78 2e-3 3e-3 2e-3
          bottom-150.png top-150.png dump.lg-plate.150)
set_tests_properties(example_lg_plate_outputs PROPERTIES FIXTURES_REQUIRED lg_plate_outputs)
set(_sweep_checks "")
foreach(run pvb-2mm pvb-3mm pvb-4mm pvb-5mm pvb-6mm top-6mm top-8mm top-10mm top-12mm top-14mm)
  string(REGEX MATCH "[0-9]+" _mm ${run})
  if(run MATCHES "^top")
    math(EXPR _top "${_mm}")
  else()
    set(_top 10)
  endif()
  add_test(NAME example_lg_beam_sweeps_outputs_${run}
    COMMAND ${PERI_PYTHON3} ${PERI_EXAMPLES}/smoke_check.py ${PERI_SMOKE}/sweeps/${run}
            3.13 ${_top}e-3 10e-3 3e-3)
  set_tests_properties(example_lg_beam_sweeps_outputs_${run} PROPERTIES
    FIXTURES_REQUIRED lg_beam_sweeps_outputs)
endforeach()

add_test(NAME example_glass_impact_smoke
  COMMAND $<TARGET_FILE:lmp> -in in.glass-impact -log none -var steps 200
          -var out ${CMAKE_CURRENT_BINARY_DIR}
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/examples/glass-impact)
set_tests_properties(example_glass_impact_smoke PROPERTIES PASS_REGULAR_EXPRESSION "Total wall time"
  FAIL_REGULAR_EXPRESSION "ERROR")

# the material-file parser against bad input: a replay of the corpus of bad files (always), and
# a libFuzzer run with AddressSanitizer for 20 s when clang with libFuzzer is there
add_executable(material_file_replay fuzz_material_file.cpp ${PERI_VISCO_SOURCE_DIR}/peri_material.cpp)
target_include_directories(material_file_replay PRIVATE ${PERI_VISCO_SOURCE_DIR})
add_dependencies(peri-visco-tests material_file_replay)
file(GLOB PERI_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus/*)
add_test(NAME material_file_corpus COMMAND material_file_replay ${PERI_FUZZ_CORPUS})

find_program(CLANGXX_FOR_FUZZING NAMES clang++ clang++-14)
if(CLANGXX_FOR_FUZZING)
  set(_probe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
  file(WRITE ${_probe} "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t *, size_t) { return 0; }\n")
  execute_process(COMMAND ${CLANGXX_FOR_FUZZING} -fsanitize=fuzzer,address ${_probe} -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
                  RESULT_VARIABLE _fuzz_rc OUTPUT_QUIET ERROR_QUIET)
  if(_fuzz_rc EQUAL 0)
    set(_fuzzer ${CMAKE_CURRENT_BINARY_DIR}/material_file_fuzzer)
    add_custom_command(OUTPUT ${_fuzzer}
      COMMAND ${CLANGXX_FOR_FUZZING} -std=c++17 -O1 -g -fsanitize=fuzzer,address -DPERI_VISCO_LIBFUZZER
              -I${PERI_VISCO_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_material_file.cpp
              ${PERI_VISCO_SOURCE_DIR}/peri_material.cpp -o ${_fuzzer}
      DEPENDS fuzz_material_file.cpp ${PERI_VISCO_SOURCE_DIR}/peri_material.cpp
              ${PERI_VISCO_SOURCE_DIR}/peri_material.h)
    add_custom_target(peri_material_fuzzer ALL DEPENDS ${_fuzzer})
    add_test(NAME material_file_fuzz
      COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
              sh -c "rm -rf fuzz_work && mkdir fuzz_work && cp ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus/* fuzz_work/ && ${_fuzzer} -max_total_time=20 -max_len=2048 fuzz_work"
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  else()
    message(STATUS "clang++ without libFuzzer: the material-file fuzz test is left out")
  endif()
endif()

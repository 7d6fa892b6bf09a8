# PERI-VISCO tests: GoogleTest executables linked to the LAMMPS library built alongside, run by
# ctest serially and under mpirun with 2 and 4 ranks.
find_package(GTest REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)

set(PERI_TEST_INCLUDES ${LAMMPS_SOURCE_DIR}/src ${LAMMPS_SOURCE_DIR}/src/PERI
    ${PERI_VISCO_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
set(PERI_TEST_DEFINES LAMMPS_SMALLBIG LAMMPS_EXCEPTIONS
    PERI_VISCO_LAMMPS_VERSION=${PERI_VISCO_LAMMPS_VERSION})

function(peri_test_executable name)
  add_executable(${name} ${ARGN} test_main.cpp)
  target_include_directories(${name} PRIVATE ${PERI_TEST_INCLUDES})
  target_compile_definitions(${name} PRIVATE ${PERI_TEST_DEFINES})
  target_link_libraries(${name} PRIVATE lammps GTest::GTest MPI::MPI_CXX)
  add_dependencies(peri-visco-lmp ${name})
endfunction()

peri_test_executable(peri_visco_tests
  test_pair_peri_lps_tc.cpp
  test_bad_input.cpp
  test_material_file.cpp
  test_pair_peri_lps_visco.cpp
  test_fix_peri_damage.cpp
  test_fix_peri_adhesion.cpp
  test_fix_peri_impactor.cpp
  test_stability.cpp)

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

# `lmp -h` of the binary this project builds lists the new styles
add_test(NAME lmp_lists_styles COMMAND $<TARGET_FILE:lmp> -h)
set_tests_properties(lmp_lists_styles PROPERTIES
  PASS_REGULAR_EXPRESSION "peri/lps-tc.*peri/lps-visco|peri/lps-visco.*peri/lps-tc")

# the examples run (short, coarse versions) and write their outputs
add_test(NAME example_lg_beam_smoke
  COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1 $<TARGET_FILE:lmp> -in in.lg-beam -log none
          -var dx 3.0e-3 -var tend 60.0e-6 -var out ${CMAKE_CURRENT_BINARY_DIR}
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/examples/lg-beam)
set_tests_properties(example_lg_beam_smoke PROPERTIES PASS_REGULAR_EXPRESSION "Total wall time"
  FAIL_REGULAR_EXPRESSION "ERROR|nan|inf ")
add_test(NAME example_lg_beam_outputs
  COMMAND ${CMAKE_COMMAND} -E cat ${CMAKE_CURRENT_BINARY_DIR}/history.dat
          ${CMAKE_CURRENT_BINARY_DIR}/damage-1300.png ${CMAKE_CURRENT_BINARY_DIR}/dump.lg-beam.1500)
set_tests_properties(example_lg_beam_outputs PROPERTIES DEPENDS example_lg_beam_smoke)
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
add_dependencies(peri-visco-lmp material_file_replay)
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

# Fuzz targets (README "Reliability"): the run-file reader and the command line / parameter table.
# With SPSPH_FUZZ (clang++): libFuzzer binaries, run by `pipelines/bootstrap fuzz`. Otherwise the same entry
# points with replay_main.cpp, and ctest replays the committed corpus (with every crash found so far) through them.
set(SPSPH_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
foreach(target run_file parameters)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  if(SPSPH_FUZZ)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${target}.replay COMMAND fuzz_${target} -runs=0 ${SPSPH_FUZZ_CORPUS}/${target})
  else()
    target_sources(fuzz_${target} PRIVATE replay_main.cpp)
    add_test(NAME fuzz.${target}.replay COMMAND fuzz_${target} ${SPSPH_FUZZ_CORPUS}/${target})
  endif()
  set_tests_properties(fuzz.${target}.replay PROPERTIES LABELS cpp)
endforeach()
target_link_libraries(fuzz_run_file PRIVATE spsph_io spsph_warnings)
target_link_libraries(fuzz_parameters PRIVATE spsph_command_line spsph_warnings)

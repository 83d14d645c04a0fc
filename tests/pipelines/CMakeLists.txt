# Python pipeline tests: one ctest test per tests/pipelines/test_*.py, run by SPSPH_PYTHON (tests/CMakeLists.txt).
# SPSPH_SOLVER points at the built solver, so the end-to-end tests run (they skip only without it).
file(GLOB spsph_pipeline_test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)

foreach(test_file IN LISTS spsph_pipeline_test_files)
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME pipelines.${test_name}
           COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(pipelines.${test_name} PROPERTIES
                       LABELS python
                       ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines;SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
set_tests_properties(pipelines.test_end_to_end PROPERTIES TIMEOUT 600)

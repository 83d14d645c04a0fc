# Python pipeline tests, laid out as the package (pipelines/spsph: scene/, analysis/, studies/ and the modules
# at its top): one ctest test per test_*.py, named pipelines[.<folder>].<file>, run by SPSPH_PYTHON
# (tests/CMakeLists.txt). SPSPH_SOLVER points at the built solver, so the end-to-end tests run (they skip only
# without it). conftest.py (the fixtures) and the fake solver serve every folder.
file(GLOB_RECURSE spsph_pipeline_test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)

foreach(test_file IN LISTS spsph_pipeline_test_files)
  file(RELATIVE_PATH test_path ${CMAKE_CURRENT_SOURCE_DIR} ${test_file})
  string(REGEX REPLACE "\\.py$" "" test_name ${test_path})
  string(REPLACE "/" "." test_name ${test_name})
  add_test(NAME pipelines.${test_name}
           COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(pipelines.${test_name} PROPERTIES
                       LABELS python
                       ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines:${CMAKE_SOURCE_DIR}/tests/support;SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
set_tests_properties(pipelines.test_end_to_end PROPERTIES TIMEOUT 600)

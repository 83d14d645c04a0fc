# The solver binary end to end: command line, run files (incl. SWIFT's layout), restart, exit codes.
add_test(NAME app.solver_cli
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_solver_cli.py)
set_tests_properties(app.solver_cli PROPERTIES LABELS python
                     ENVIRONMENT "SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines:${CMAKE_SOURCE_DIR}/tests/support")
# --describe: the pipeline's snapshot and the fake solver equal it, the checks use its ranges, no list repeats it.
add_test(NAME app.describe
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_describe.py)
set_tests_properties(app.describe PROPERTIES LABELS python
                     ENVIRONMENT "SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines;PYTHONDONTWRITEBYTECODE=1")

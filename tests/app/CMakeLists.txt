# The solver binary end to end: command line, run files (incl. SWIFT's layout), restart, exit codes.
add_test(NAME app.solver_cli
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_solver_cli.py)
set_tests_properties(app.solver_cli PROPERTIES LABELS python
                     ENVIRONMENT "SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines")

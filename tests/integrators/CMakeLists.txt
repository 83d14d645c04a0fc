spsph_add_gtest(test_integrators test_gravity.cpp test_individual_steps.cpp test_smoothing_length_prediction.cpp
                test_time_step.cpp)
# Individual time steps end to end: threads, restarts, conservation, updates (the solver on a small Sedov blast).
add_test(NAME integrators.individual_steps
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_individual_steps.py)
set_tests_properties(integrators.individual_steps PROPERTIES LABELS python
                     ENVIRONMENT "SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines:${CMAKE_SOURCE_DIR}/tests/reliability:${CMAKE_SOURCE_DIR}/tests/support")

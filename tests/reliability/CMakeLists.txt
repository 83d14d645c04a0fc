# Reliability (README "Reliability"): the bad-input catalogue, killed and resumed runs, instability causes.
add_test(NAME reliability.bad_inputs
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_inputs.py)
add_test(NAME reliability.interruptions
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_interruptions.py)
add_test(NAME reliability.instabilities
         COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_instabilities.py)
set_tests_properties(reliability.bad_inputs reliability.interruptions reliability.instabilities PROPERTIES
                     LABELS python
                     ENVIRONMENT "SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines:${CMAKE_CURRENT_SOURCE_DIR}:${CMAKE_SOURCE_DIR}/tests/support")

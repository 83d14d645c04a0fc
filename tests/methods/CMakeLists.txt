spsph_add_gtest(test_methods test_density.cpp test_conservation.cpp test_spsph_diffusion.cpp test_disph_general_eos.cpp test_walls.cpp test_wcsph_contact.cpp)

# Physics end to end through the Python pipeline and the built solver (pytest). The seed's square takes
# ~25 s of CPU per method, so each method is its own ctest test (ctest -j runs them side by side).
function(spsph_add_methods_pytest name pytest_target)
  add_test(NAME ${name} COMMAND ${SPSPH_PYTHON} -m pytest -q -p no:cacheprovider ${pytest_target}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS python TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${CMAKE_SOURCE_DIR}/pipelines;SPSPH_SOLVER=$<TARGET_FILE:spsph-solver>;PYTHONDONTWRITEBYTECODE=1")
endfunction()
set(spsph_seed_square ${CMAKE_CURRENT_SOURCE_DIR}/test_seed_square.py)
spsph_add_methods_pytest(methods.seed_square.ssph "${spsph_seed_square}::test_ssph_loses_the_corners")
spsph_add_methods_pytest(methods.seed_square.disph "${spsph_seed_square}::test_method_holds_the_square[disph]")
spsph_add_methods_pytest(methods.seed_square.spsph "${spsph_seed_square}::test_method_holds_the_square[spsph]")
spsph_add_methods_pytest(methods.kelvin_helmholtz ${CMAKE_CURRENT_SOURCE_DIR}/test_kelvin_helmholtz.py)

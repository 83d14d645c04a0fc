spsph_add_gtest(test_io test_run_file.cpp test_vtu_writer.cpp test_text_outputs.cpp)
target_compile_definitions(test_io PRIVATE SPSPH_RUN_FILE_CORPUS="${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/run_file")

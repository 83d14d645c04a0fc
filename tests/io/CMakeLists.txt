spsph_add_gtest(test_io test_run_file.cpp test_vtu_writer.cpp test_text_outputs.cpp)

spsph_add_gtest(test_kernels test_kernels.cpp)

spsph_add_gtest(test_eos test_eos.cpp)

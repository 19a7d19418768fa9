veinlight_add_gtest(structured_light_test
    SOURCES gray_code_pattern_test.cpp
    LIBS veinlight_pipeline)

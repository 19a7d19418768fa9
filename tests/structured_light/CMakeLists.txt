veinlight_add_gtest(structured_light_test
    SOURCES gray_code_pattern_test.cpp
            gray_code_decoder_test.cpp
            opencv_gray_code_test.cpp
            skin_reconstructor_test.cpp
            skin_model_test.cpp
    LIBS veinlight_pipeline structured_light_synthetic)

# Renders synthetic Gray-code captures with an exact truth (test helper, not product code).
add_library(structured_light_synthetic STATIC synthetic_scan.cpp)
veinlight_target(structured_light_synthetic)
target_link_libraries(structured_light_synthetic PUBLIC veinlight_pipeline)

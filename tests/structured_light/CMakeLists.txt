veinlight_add_gtest(structured_light_test
    SOURCES gray_code_pattern_test.cpp
            gray_code_decoder_test.cpp
            opencv_gray_code_test.cpp
            skin_reconstructor_test.cpp
            skin_model_test.cpp
            skin_shading_test.cpp
    LIBS veinlight_pipeline structured_light_synthetic)

# Renders synthetic Gray-code captures with an exact truth (test helper, not product code).
add_library(structured_light_synthetic STATIC synthetic_scan.cpp)
veinlight_target(structured_light_synthetic)
target_link_libraries(structured_light_synthetic PUBLIC veinlight_pipeline)

# `veinlight process` in-process on simulated captures (hal/sim renders them).
veinlight_add_gtest(structured_light_cli_test
    SOURCES process_command_test.cpp
    LIBS veinlight_cli
    LABELS integration)

veinlight_add_gtest(structured_light_io_test
    SOURCES ply_file_test.cpp
    LIBS veinlight_hal)

# Real captures: ../shared/data/procam_graycode_kamino410 against OpenCV's decoder.
add_library(structured_light_kamino STATIC kamino410.cpp)
veinlight_target(structured_light_kamino)
target_link_libraries(structured_light_kamino PUBLIC veinlight_pipeline)
veinlight_add_gtest(structured_light_data_test
    SOURCES kamino410_test.cpp
    LIBS structured_light_kamino
    LABELS data)

# Full-size simulated captures with ground truth: plane tilts and a hand (minutes).
veinlight_add_gtest(structured_light_accuracy_test
    SOURCES skin_accuracy_test.cpp
    LIBS veinlight_hal
    LABELS slow
    TIMEOUT 1200)

# Replaces operator new to count allocations: a binary of its own.
veinlight_add_gtest(structured_light_alloc_test
    SOURCES scan_allocation_test.cpp
    LIBS veinlight_pipeline structured_light_synthetic veinlight_allocation_counter)

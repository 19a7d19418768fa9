# Calibration: unit tests on synthetic corners, real-image accuracy (data), the CLI (integration).
# Board corners projected through known cameras (test helper, not product code).
add_library(calibration_synthetic STATIC synthetic_views.cpp)
veinlight_target(calibration_synthetic)
target_link_libraries(calibration_synthetic PUBLIC veinlight_pipeline)

veinlight_add_gtest(calibration_test
    SOURCES chessboard_test.cpp
            camera_calibration_test.cpp
            stereo_calibration_test.cpp
    LIBS veinlight_pipeline calibration_synthetic)

veinlight_add_gtest(calibration_data_test
    SOURCES opencv_stereo_test.cpp
    LIBS veinlight_pipeline
    LABELS data
    TIMEOUT 600)

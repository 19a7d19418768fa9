# Calibration: unit tests on synthetic corners, real-image accuracy (data), the CLI (integration).
# Board corners projected through known cameras (test helper, not product code).
add_library(calibration_synthetic STATIC synthetic_views.cpp)
veinlight_target(calibration_synthetic)
target_link_libraries(calibration_synthetic PUBLIC veinlight_pipeline)

veinlight_add_gtest(calibration_test
    SOURCES chessboard_test.cpp
            camera_calibration_test.cpp
            stereo_calibration_test.cpp
            projector_calibration_test.cpp
            calibration_check_test.cpp
    LIBS veinlight_pipeline calibration_synthetic)

veinlight_add_gtest(calibration_data_test
    SOURCES opencv_stereo_test.cpp
            kamino_projector_test.cpp
    LIBS veinlight_pipeline
    LABELS data
    TIMEOUT 600)

# A tiny calibration capture in the spec layout (test helper).
add_library(calibration_fake_capture STATIC fake_calibration_capture.cpp)
veinlight_target(calibration_fake_capture)
target_link_libraries(calibration_fake_capture PUBLIC veinlight_hal)

veinlight_add_gtest(calibration_io_test
    SOURCES calibration_capture_test.cpp
    LIBS veinlight_hal calibration_fake_capture)

# The CLI, run as a process (it needs the binary built first).
add_library(calibration_cli_runner STATIC cli_runner.cpp)
veinlight_target(calibration_cli_runner)
target_link_libraries(calibration_cli_runner PUBLIC veinlight_test_support)
veinlight_add_gtest(calibration_cli_test
    SOURCES calibrate_cameras_cli_test.cpp
            calibrate_projector_cli_test.cpp
    LIBS veinlight_hal calibration_cli_runner calibration_fake_capture
         nlohmann_json::nlohmann_json
    LABELS data # runs the binary on ../shared/data (veinlight_add_gtest keeps one label only)
    TIMEOUT 900)
add_dependencies(calibration_cli_test veinlight)

# Simulated rigs with ground truth (hal/sim): the accuracy limits of issue 6. Slow: each seed
# renders a calibration capture of 8 poses.
veinlight_add_gtest(calibration_sim_test
    SOURCES simulated_rig_test.cpp
    LIBS veinlight_hal calibration_cli_runner calibration_synthetic nlohmann_json::nlohmann_json
    LABELS slow
    TIMEOUT 1800)
add_dependencies(calibration_sim_test veinlight)

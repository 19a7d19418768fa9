# The simulated rig: scenes, renders, ground truth, the live SimRig, `veinlight simulate`.
add_library(sim_checks STATIC sim_checks.cpp)
veinlight_target(sim_checks)
target_include_directories(sim_checks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_checks PUBLIC veinlight_hal veinlight_test_support GTest::gtest)

# `render`: these render scenes (seconds each natively, minutes under qemu), so the emulated
# aarch64 run leaves them out (toolchain/test.d/cross.sh); the renderer is plain C++ and OpenCV.
veinlight_add_gtest(sim_test
    SOURCES sim_capture_test.cpp sim_scene_test.cpp sim_live_test.cpp sim_rest_maps_test.cpp
            sim_cli_test.cpp sim_calib_test.cpp
    LIBS sim_checks veinlight_cli
    LABELS unit render)

veinlight_add_gtest(sim_motion_test
    SOURCES sim_motion_test.cpp
    LIBS veinlight_hal)

# Replaces the global operator new to count allocations, so it gets a binary of its own.
veinlight_add_gtest(sim_alloc_test
    SOURCES sim_alloc_test.cpp
    LIBS veinlight_hal veinlight_allocation_counter
    LABELS unit render)

# Full-size captures: the figures of docs/simulator.md at the real resolution.
veinlight_add_gtest(sim_full_test
    SOURCES sim_full_test.cpp
    LIBS sim_checks
    LABELS slow
    TIMEOUT 900)

# Not a test: writes the README figure (docs/images/sim_nir_pair.png), run by hand.
add_executable(sim_figure sim_figure.cpp)
veinlight_target(sim_figure)
target_link_libraries(sim_figure PRIVATE veinlight_hal)

# The simulated rig: scenes, renders, ground truth, the live SimRig, `veinlight simulate`.
add_library(sim_checks STATIC sim_checks.cpp)
veinlight_target(sim_checks)
target_include_directories(sim_checks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_checks PUBLIC veinlight_hal veinlight_test_support GTest::gtest)

veinlight_add_gtest(sim_test
    SOURCES sim_capture_test.cpp sim_scene_test.cpp sim_live_test.cpp sim_cli_test.cpp
            sim_calib_test.cpp
    LIBS sim_checks veinlight_cli)

# Replaces the global operator new to count allocations, so it gets a binary of its own.
veinlight_add_gtest(sim_alloc_test
    SOURCES sim_alloc_test.cpp
    LIBS veinlight_hal)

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

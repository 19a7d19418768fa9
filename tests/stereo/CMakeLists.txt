# Stereo: 3D veins (matching, triangulation, fitting), projection, tracking, `veinlight process`.
# Scoring against the simulator's ground truth (tests and the stereo_eval tool).
add_library(veinlight_stereo_eval STATIC stereo_metrics.cpp truth_graphs.cpp synthetic_hand.cpp
    simulated_capture.cpp)
veinlight_target(veinlight_stereo_eval)
target_link_libraries(veinlight_stereo_eval PUBLIC veinlight_hal veinlight_test_support)

add_executable(stereo_eval stereo_eval.cpp)
veinlight_target(stereo_eval)
target_link_libraries(stereo_eval PRIVATE veinlight_stereo_eval)

# What the daemon projects while a hand moves (tracked 3D veins, or the 2D overlay), frame by
# frame on simulated sequences.
add_library(veinlight_sequence_replay STATIC sequence_replay.cpp)
veinlight_target(veinlight_sequence_replay)
target_link_libraries(veinlight_sequence_replay PUBLIC veinlight_stereo_eval veinlight_core)
add_executable(track_eval track_eval.cpp)
veinlight_target(track_eval)
target_link_libraries(track_eval PRIVATE veinlight_sequence_replay)

# The same on short simulated sequences rendered by the tests, a moving and a still hand
# (~30 s each: slow).
veinlight_add_gtest(moving_hand_test
    SOURCES moving_hand_test.cpp still_hand_test.cpp
    LIBS veinlight_sequence_replay
    LABELS slow
    TIMEOUT 600)

# The stages on exact geometry and simulated hands without rendering (fast).
veinlight_add_gtest(stereo_test
    SOURCES stereo_test.cpp
    LIBS veinlight_stereo_eval)

# The projector renderer on exact geometry, the 2D overlay's band, the steady vote (fast).
veinlight_add_gtest(vein_projection_test
    SOURCES vein_projection_test.cpp centerline_band_test.cpp steady_overlay_test.cpp
    LIBS veinlight_stereo_eval)

# The daemon's 3D overlay with its 2D fallback, on the synthetic hand (fast).
veinlight_add_gtest(stereo_overlay_test
    SOURCES stereo_overlay_test.cpp
    LIBS veinlight_stereo_eval veinlight_core)

# `veinlight process` in-process on small simulated captures (outputs, --frame/--all, bad input).
veinlight_add_gtest(stereo_process_test
    SOURCES process_test.cpp
    LIBS veinlight_cli
    LABELS integration)

# Segmentation: unit tests per stage and of the whole segmenter on synthetic images (fast,
# default run), the allocation count (its own binary: it replaces operator new and malloc),
# the CLI, real-data accuracy (DRIVE, NIR forearms: labels data and slow), simulated hands
# (rendered from seeds: slow), and the evaluation tool used for tuning and reports.
add_library(veinlight_segmentation_eval STATIC
    segmentation_metrics.cpp eval_data.cpp synthetic_images.cpp)
veinlight_target(veinlight_segmentation_eval)
target_link_libraries(veinlight_segmentation_eval PUBLIC veinlight_test_support veinlight_pipeline)

veinlight_add_gtest(segmentation_test
    SOURCES stage_test.cpp segmenter_test.cpp vessel_classifier_test.cpp classifier_file_test.cpp
    LIBS veinlight_segmentation_eval veinlight_core)
veinlight_add_gtest(segmentation_alloc_test
    SOURCES allocation_test.cpp
    LIBS veinlight_segmentation_eval)
veinlight_add_gtest(segment_command_test
    SOURCES segment_command_test.cpp
    LIBS veinlight_segmentation_eval veinlight_cli)
veinlight_add_gtest(segmentation_data_test
    SOURCES drive_test.cpp nir_forearm_test.cpp
    LIBS veinlight_segmentation_eval veinlight_core
    LABELS data slow
    TIMEOUT 900)
veinlight_add_gtest(segmentation_sim_test
    SOURCES sim_hand_test.cpp scan_shading.cpp
    LIBS veinlight_segmentation_eval veinlight_core
    LABELS slow
    TIMEOUT 900)

add_executable(segmentation_eval segmentation_eval.cpp scan_shading.cpp)
veinlight_target(segmentation_eval)
target_link_libraries(segmentation_eval PRIVATE veinlight_segmentation_eval veinlight_core)

# Trains the supervised vessel classifier on the DRIVE training images (config/drive.toml's
# model file; see vessel_classifier_train.cpp).
add_executable(vessel_classifier_train vessel_classifier_train.cpp)
veinlight_target(vessel_classifier_train)
target_link_libraries(vessel_classifier_train PRIVATE veinlight_segmentation_eval veinlight_core)

# Segmentation: unit tests per stage (fast, default run), real-data accuracy (label data;
# the whole-data-set suites also slow), and the evaluation tool used for tuning and reports.
add_library(veinlight_segmentation_eval STATIC segmentation_metrics.cpp eval_data.cpp)
veinlight_target(veinlight_segmentation_eval)
target_link_libraries(veinlight_segmentation_eval PUBLIC veinlight_test_support veinlight_pipeline)

add_executable(segmentation_eval segmentation_eval.cpp)
veinlight_target(segmentation_eval)
target_link_libraries(segmentation_eval PRIVATE veinlight_segmentation_eval veinlight_core)

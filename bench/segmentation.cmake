# Segmentation speed: one 1280x1024 NIR frame of the simulated hand, all stages, with the
# per-stage split as counters.   ./bench/segmentation_bench --benchmark_repetitions=10
veinlight_add_benchmark(segmentation_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/segmentation_bench.cpp
            # the shading map from a capture's skin scan, shared with the segmentation's tests
            ${PROJECT_SOURCE_DIR}/tests/segmentation/scan_shading.cpp
    LIBS veinlight_hal veinlight_pipeline)

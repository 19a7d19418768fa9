# Stereo speed: one simulated 1280x1024 hand pair, per stage (segmentation of both views,
# matching + triangulation + fitting, projector rendering) and the whole per-frame path on one
# and two threads.   ./bench/stereo_bench --benchmark_repetitions=5
veinlight_add_benchmark(stereo_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/stereo_bench.cpp
    LIBS veinlight_core veinlight_hal veinlight_pipeline)

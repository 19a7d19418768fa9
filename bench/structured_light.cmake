# Skin scan speed: decode + triangulate a 1280x1024 stereo capture of the simulated hand (target
# <= 100 ms), its stages, the skin model's queries, and our decoder beside OpenCV's
# GrayCodePattern on the real kamino410 captures (correct pixels as counters).
#   ./bench/structured_light_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
veinlight_add_benchmark(structured_light_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/structured_light_bench.cpp
            ${PROJECT_SOURCE_DIR}/tests/structured_light/kamino410.cpp
    LIBS veinlight_hal veinlight_pipeline)

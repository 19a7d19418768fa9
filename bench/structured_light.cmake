# Skin scan speed: decode + triangulate a 1280x1024 stereo capture of the simulated hand (target
# <= 100 ms: BM_ScanStereoParallel, SkinScanner::scan(left, right, 2); BM_ScanStereo is one
# thread), its stages (BM_Reconstruct on 1 and 2 threads), the skin model's queries, and our
# decoder beside OpenCV's GrayCodePattern on the real kamino410 captures (correct pixels as
# counters), and what the daemon builds from each scan's model for the worker (BM_SkinState:
# the warps and the shading maps, on 1 and 2 threads). Two-thread figures need two idle cores:
# on a loaded machine they can be slower than one thread (each phase waits for the other half).
#   ./bench/structured_light_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
veinlight_add_benchmark(structured_light_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/structured_light_bench.cpp
            ${PROJECT_SOURCE_DIR}/tests/structured_light/kamino410.cpp
    LIBS veinlight_core veinlight_hal veinlight_pipeline)

# Simulator speed: the live SimRig (one view, a stereo pair, with motion and with projector
# light) and a full capture directory (one NIR pair + the whole Gray-code set, ground truth).
#   ./bench/sim_bench --benchmark_repetitions=5
veinlight_add_benchmark(sim_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_bench.cpp
    LIBS veinlight_hal)

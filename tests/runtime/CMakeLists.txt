# The runtime's building blocks. runtime_test is also rebuilt under TSan and ASan/UBSan by
# toolchain/test.sh (the rings and threads are where data races would hide).
veinlight_add_gtest(runtime_test
    SOURCES spsc_ring_test.cpp stereo_pairer_test.cpp mode_scheduler_test.cpp
            latency_histogram_test.cpp light_timeline_test.cpp scan_collector_test.cpp
            threads_test.cpp sim_loop_test.cpp free_running_test.cpp fake_devices.cpp
            segmentation_thread_test.cpp skin_fit_test.cpp scan_processor_test.cpp
            sim_rest_threads_test.cpp global_motion_test.cpp skin_state_builder_test.cpp
            lucas_kanade_test.cpp worker_scan_pair_test.cpp
    LIBS veinlight_core structured_light_synthetic)
# Counts heap allocations over many frames of the running capture -> worker -> output path;
# its own binary because it replaces the global operator new.
veinlight_add_gtest(runtime_alloc_test
    SOURCES allocation_test.cpp fake_devices.cpp
    LIBS veinlight_core veinlight_allocation_counter)

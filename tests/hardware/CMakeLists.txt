# The hardware backends' logic that needs no device: format conversion and mapping, mode
# choice, trigger tagging, atomic request packing, and the errors a config naming absent
# devices gets. (On real drivers: tests/hil.)
veinlight_add_gtest(hardware_test
    SOURCES gray_converter_test.cpp formats_test.cpp drm_mode_test.cpp trigger_history_test.cpp
            atomic_request_test.cpp missing_devices_test.cpp
    LIBS veinlight_core veinlight_hal)
add_dependencies(hardware_test veinlight)

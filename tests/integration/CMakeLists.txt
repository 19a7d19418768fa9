# veinlightd as a process on the simulated rig (config/demo.toml), as a user would run it.
veinlight_add_gtest(daemon_integration_test
    SOURCES daemon_test.cpp
    LIBS veinlight_hal
    LABELS integration
    TIMEOUT 180)
add_dependencies(daemon_integration_test veinlightd veinlight)

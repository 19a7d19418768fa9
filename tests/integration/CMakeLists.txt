# veinlightd as a process on the simulated rig (config/demo.toml), as a user would run it.
# One daemon at a time: each renders the simulated rig on both cores, and two at once under
# ctest -j2 made the rescan test miss its rests once in seven runs (stop 19).
veinlight_add_gtest(daemon_integration_test
    SOURCES daemon_test.cpp
    LIBS veinlight_hal
    LABELS integration
    TIMEOUT 180
    RESOURCE_LOCK veinlightd)
add_dependencies(daemon_integration_test veinlightd veinlight)

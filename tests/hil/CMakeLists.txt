# Tests on real kernel drivers (vivid, vimc, gpio-sim, vkms) inside the VM of run-in-vm.sh.
# Label hil: the default ctest run leaves them out; outside the VM each one skips and says why.
# Run them with toolchain/test.d/hil.sh, or
#   tests/hil/run-in-vm.sh 'ctest --test-dir build -L hil --output-on-failure'
add_library(veinlight_hil_env STATIC hil_env.cpp camera_checks.cpp)
veinlight_target(veinlight_hil_env)
target_include_directories(veinlight_hil_env PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(veinlight_hil_env PUBLIC veinlight_hal GTest::gtest)

veinlight_add_gtest(hil_v4l2_test
    SOURCES v4l2_hil_test.cpp
    LIBS veinlight_hil_env veinlight_hal
    LABELS hil
    TIMEOUT 120)

veinlight_add_gtest(hil_libcamera_test
    SOURCES libcamera_hil_test.cpp
    LIBS veinlight_hil_env veinlight_hal
    LABELS hil
    TIMEOUT 120)

veinlight_add_gtest(hil_gpiod_test
    SOURCES gpiod_hil_test.cpp
    LIBS veinlight_hil_env veinlight_hal
    LABELS hil
    TIMEOUT 60)

veinlight_add_gtest(hil_kms_test
    SOURCES kms_hil_test.cpp
    LIBS veinlight_hil_env veinlight_hal
    LABELS hil
    TIMEOUT 120)

veinlight_add_gtest(hil_daemon_test
    SOURCES daemon_hil_test.cpp
    LIBS veinlight_hil_env veinlight_hal nlohmann_json::nlohmann_json
    LABELS hil
    TIMEOUT 240)
add_dependencies(hil_daemon_test veinlightd veinlight)

# Replaces operator new to count allocations: its own binary.
veinlight_add_gtest(hil_alloc_test
    SOURCES alloc_hil_test.cpp
    LIBS veinlight_hil_env veinlight_hal
    LABELS hil
    TIMEOUT 120)

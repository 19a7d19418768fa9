# Tests: GoogleTest via CTest. Labels:
#   unit         fast, per module (the default run includes every label but hil)
#   integration  runs veinlightd / veinlight as processes on the simulated rig
#   data         reads ../shared/data (skips, saying why, where it is absent)
#   slow         longer accuracy suites (still run by .ci/run)
#   render       the simulator's renders (with unit; left out of the emulated aarch64 run)
#   sanitize     the runtime tests rebuilt under ASan/UBSan or TSan (toolchain/test.sh)
#   hil          real kernel drivers in a VM (tests/hil)
add_library(veinlight_test_support STATIC support/test_support.cpp support/process.cpp support/notify_socket.cpp)
veinlight_target(veinlight_test_support)
target_include_directories(veinlight_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(veinlight_test_support PUBLIC veinlight_pipeline GTest::gtest)
target_compile_definitions(veinlight_test_support PRIVATE
    VEINLIGHT_DATA_DIR_DEFAULT="${VEINLIGHT_DATA_DIR}"
    VEINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VEINLIGHT_BINARY_DIR="${PROJECT_BINARY_DIR}")

# Every test binary's main(): gtest's, plus a listener that makes a failed SetUpTestSuite fail
# its tests instead of letting ctest count them as skipped (support/gtest_main.cpp).
add_library(veinlight_gtest_main STATIC support/gtest_main.cpp)
veinlight_target(veinlight_gtest_main)
target_link_libraries(veinlight_gtest_main PUBLIC GTest::gtest)

# Replaces the global operator new to count its calls (support/allocation_counter.h): link it
# into a test binary of its own. An object library, so that the replacement is always linked.
add_library(veinlight_allocation_counter OBJECT support/allocation_counter.cpp)
veinlight_target(veinlight_allocation_counter)
target_include_directories(veinlight_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})

# veinlight_add_gtest(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
function(veinlight_add_gtest name)
    # RESOURCE_LOCK: tests holding the same lock never run at the same time (ctest -j).
    cmake_parse_arguments(T "" "TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS;LABELS" ${ARGN})
    if(NOT T_LABELS)
        set(T_LABELS unit)
    endif()
    if(NOT T_TIMEOUT)
        set(T_TIMEOUT 300)
    endif()
    add_executable(${name} ${T_SOURCES})
    veinlight_target(${name})
    target_link_libraries(${name} PRIVATE veinlight_test_support ${T_LIBS}
        GTest::gtest GTest::gmock veinlight_gtest_main)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
        TEST_LIST ${name}_TESTS PROPERTIES TIMEOUT ${T_TIMEOUT})
    # The labels come from a file of our own that ctest includes after the discovered tests
    # (which leave their names in ${name}_TESTS). Passed through gtest_discover_tests (CMake
    # 3.25), a list value loses its escaping on the way into the tests file: a second label
    # became a property name ("LABELS data slow TIMEOUT 900": no `slow`, no 900 s timeout).
    set(label_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    set(lock "")
    if(T_RESOURCE_LOCK)
        set(lock " RESOURCE_LOCK \"${T_RESOURCE_LOCK}\"")
    endif()
    file(WRITE ${label_file}
        "if(DEFINED ${name}_TESTS)\n"
        "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\"${lock})\n"
        "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_file})
endfunction()

# A test binary whose suite set-up fails, run by support/gtest_main_test.cpp (not a test itself).
add_executable(gtest_main_probe support/gtest_main_probe.cpp)
veinlight_target(gtest_main_probe)
target_link_libraries(gtest_main_probe PRIVATE veinlight_gtest_main)
veinlight_add_gtest(gtest_main_test SOURCES support/gtest_main_test.cpp)
add_dependencies(gtest_main_test gtest_main_probe)

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()

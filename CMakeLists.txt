cmake_minimum_required(VERSION 3.25)
project(veinlight VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Near-infrared vein projector: stereo vein reconstruction and skin projection")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(cmake/VeinlightOptions.cmake)

option(VEINLIGHT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VEINLIGHT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Real data (DRIVE, NIR forearms, stereo boards, Gray-code captures) for tests and benchmarks.
# The environment variable VEINLIGHT_DATA_DIR overrides this at run time.
set(VEINLIGHT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared real data sets (tests skip where it is absent)")

# --- third-party dependencies: all Debian 12 packages (toolchain/install-deps.sh) ---
find_package(OpenCV 4.6 REQUIRED COMPONENTS
    core imgproc imgcodecs features2d calib3d video ximgproc structured_light)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED) # the support bundle's .tar.gz
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)

# OpenCV's imported targets carry their include dirs; mark them SYSTEM so that its headers'
# C++20 deprecation warnings do not trip -Werror in our code.
add_library(veinlight_opencv INTERFACE)
target_include_directories(veinlight_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(veinlight_opencv INTERFACE ${OpenCV_LIBS})

add_subdirectory(pipeline)
add_subdirectory(hal)
add_subdirectory(daemon)

if(VEINLIGHT_BUILD_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    include(GoogleTest)
    add_subdirectory(tests)
endif()
if(VEINLIGHT_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
    add_subdirectory(bench)
endif()

# The device's files outside the prefix go where Debian keeps them (absolute on purpose: the
# package installs /usr/bin/veinlightd with /etc/veinlight/veinlight.toml, not /usr/etc).
# `DESTDIR=/tmp/stage cmake --install build` stages them without touching the host.
install(FILES config/veinlight.toml DESTINATION /etc/veinlight)
install(FILES systemd/veinlight.service DESTINATION /lib/systemd/system)
install(FILES packaging/udev/60-veinlight.rules DESTINATION /lib/udev/rules.d)
install(DIRECTORY DESTINATION /var/lib/veinlight)
install(DIRECTORY DESTINATION /var/log/veinlight)
# The unit's Documentation= points here.
install(FILES docs/deployment.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/veinlight RENAME README.md)

include(cmake/Packaging.cmake)

# aarch64-sysroot.cmake - cross-compiles veinlight for the board (Debian 12 arm64) with the
# host's aarch64-linux-gnu GCC 12 against the sysroot that toolchain/make-sysroot.sh builds.
# Used by the `aarch64` preset; toolchain/cross-build.sh does everything in one command.
#
# The sysroot is $VEINLIGHT_SYSROOT (cache variable or environment), by default
# /var/cache/veinlight/sysroot-bookworm-arm64.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

if(NOT VEINLIGHT_SYSROOT)
    if(DEFINED ENV{VEINLIGHT_SYSROOT})
        set(VEINLIGHT_SYSROOT "$ENV{VEINLIGHT_SYSROOT}")
    else()
        set(VEINLIGHT_SYSROOT /var/cache/veinlight/sysroot-bookworm-arm64)
    endif()
endif()
set(VEINLIGHT_SYSROOT "${VEINLIGHT_SYSROOT}" CACHE PATH "Debian 12 arm64 sysroot (toolchain/make-sysroot.sh)")
# try_compile() projects re-read this file in a fresh scope: hand the path on to them.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES VEINLIGHT_SYSROOT)
if(NOT EXISTS "${VEINLIGHT_SYSROOT}/usr/lib/aarch64-linux-gnu/libc.so")
    message(FATAL_ERROR "aarch64 sysroot ${VEINLIGHT_SYSROOT} is missing or incomplete: "
                        "run toolchain/make-sysroot.sh (or toolchain/cross-build.sh)")
endif()

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_SYSROOT "${VEINLIGHT_SYSROOT}")

# Libraries, headers and CMake package configs come from the sysroot only (never the host's
# amd64 ones); programs (pkg-config, protoc...) from the host.
set(CMAKE_FIND_ROOT_PATH "${VEINLIGHT_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (libsystemd, libcamera, libgpiod, libdrm): the sysroot's .pc files, with their
# -I/-L paths prefixed by the sysroot.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${VEINLIGHT_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${VEINLIGHT_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${VEINLIGHT_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Test binaries (and gtest_discover_tests) run under qemu-user with the sysroot as the
# dynamic loader's root. Children a test spawns (veinlightd in the integration tests) go
# through binfmt_misc instead, which reads QEMU_LD_PREFIX: cross.sh exports it.
find_program(VEINLIGHT_QEMU_AARCH64 qemu-aarch64-static qemu-aarch64 NO_CMAKE_FIND_ROOT_PATH)
if(VEINLIGHT_QEMU_AARCH64)
    set(CMAKE_CROSSCOMPILING_EMULATOR "${VEINLIGHT_QEMU_AARCH64};-L;${VEINLIGHT_SYSROOT}")
endif()


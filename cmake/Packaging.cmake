# Packaging.cmake - the Debian package of the device (CPack DEB): `cpack --config
# <build>/CPackConfig.cmake` in a native build makes veinlight_<version>_amd64.deb, in the
# aarch64 cross-build veinlight_<version>_arm64.deb. What it installs and does at install:
# docs/deployment.md. Included once from the top level, after every install() rule.

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME veinlight)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "veinlightd captures two near-infrared cameras, finds the veins of the hand and projects\n"
    "them back onto the skin; veinlight is the service engineer's command-line tool.\n"
    "The service starts at boot (systemd unit veinlight.service).")
string(REPLACE ";" "" CPACK_PACKAGE_DESCRIPTION "${CPACK_PACKAGE_DESCRIPTION}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "veinlight team <veinlight@localhost>")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The binaries are RelWithDebInfo; the device needs no debug info (tens of MB).
set(CPACK_STRIP_FILES ON)

if(CMAKE_CROSSCOMPILING)
    if(NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
        message(FATAL_ERROR "Packaging: no Debian architecture known for ${CMAKE_SYSTEM_PROCESSOR}")
    endif()
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
else()
    execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE _vl_arch
                    OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _vl_rc)
    if(_vl_rc EQUAL 0)
        set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "${_vl_arch}")
    endif()
endif()

# Runtime dependencies: the libraries' packages from dpkg-shlibdeps, plus passwd for the
# maintainer scripts' useradd/groupadd (init-system-helpers, for deb-systemd-helper, is
# essential) and procps for the unit's ExecReload=/bin/kill (not in a minimal Debian;
# systemd-analyze verify flagged it). systemd and udev are what make it a device but are not
# needed to unpack it.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "passwd, procps")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd, udev")
if(CMAKE_CROSSCOMPILING)
    # The host's dpkg database knows no arm64 libraries: resolve them through the sysroot.
    configure_file(${PROJECT_SOURCE_DIR}/cmake/CPackCross.cmake.in
                   ${PROJECT_BINARY_DIR}/CPackCross.cmake @ONLY)
    set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_BINARY_DIR}/CPackCross.cmake)
endif()

set(_vl_deb ${PROJECT_SOURCE_DIR}/packaging/deb)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${_vl_deb}/postinst ${_vl_deb}/prerm ${_vl_deb}/postrm ${_vl_deb}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

include(CPack)

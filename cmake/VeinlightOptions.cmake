# Project-wide compile options, sanitizers and helpers. Included once from the top level.

option(VEINLIGHT_WERROR "Treat warnings as errors on veinlight's own code" ON)
set(VEINLIGHT_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")
set_property(CACHE VEINLIGHT_SANITIZE PROPERTY STRINGS "" address thread)

# Warnings apply to our targets only; third-party headers come in as SYSTEM includes
# (OpenCV's imported targets and the pkg-config targets below are SYSTEM by default).
add_library(veinlight_warnings INTERFACE)
target_compile_options(veinlight_warnings INTERFACE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough -Wformat=2
    $<$<BOOL:${VEINLIGHT_WERROR}>:-Werror>)

add_library(veinlight_sanitizers INTERFACE)
if(VEINLIGHT_SANITIZE STREQUAL "address")
    target_compile_options(veinlight_sanitizers INTERFACE
        -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(veinlight_sanitizers INTERFACE -fsanitize=address,undefined)
elseif(VEINLIGHT_SANITIZE STREQUAL "thread")
    # GCC 12 with -fsanitize=thread reports -Wnull-dereference in third-party code inlined into
    # ours (nlohmann::json's value(), a false positive the normal build does not see); the
    # default build keeps the warning.
    target_compile_options(veinlight_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer
        -Wno-null-dereference)
    target_link_options(veinlight_sanitizers INTERFACE -fsanitize=thread)
elseif(NOT VEINLIGHT_SANITIZE STREQUAL "")
    message(FATAL_ERROR "VEINLIGHT_SANITIZE must be '', 'address' or 'thread', not '${VEINLIGHT_SANITIZE}'")
endif()

# veinlight_target(<target>): our warnings and sanitizers, C++20, include root = repo root.
function(veinlight_target target)
    target_compile_features(${target} PUBLIC cxx_std_20)
    target_link_libraries(${target} PRIVATE veinlight_warnings)
    target_link_libraries(${target} PUBLIC veinlight_sanitizers)
endfunction()

# Link only the shared libraries a binary really uses. OpenCV's package config hands every
# module to the linker (viz, dnn, ...), and Debian's GCC does not default to --as-needed, so
# without this veinlightd would record libopencv_viz (VTK, MPI) as NEEDED and the .deb would
# depend on them (cmake/Packaging.cmake derives Depends from NEEDED).
add_link_options(LINKER:--as-needed)

# DRM/KMS display backend (display.backend = "kms"): libdrm.
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/atomic_request.cpp
    ${CMAKE_CURRENT_LIST_DIR}/drm_card_list.cpp
    ${CMAKE_CURRENT_LIST_DIR}/dumb_buffer.cpp
    ${CMAKE_CURRENT_LIST_DIR}/kms_display.cpp)
list(APPEND VL_HAL_LIBS PkgConfig::LIBDRM spdlog::spdlog)

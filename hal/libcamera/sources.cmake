# libcamera camera backend (camera.backend = "libcamera"): libcamera 0.0.3.
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/libcamera_camera.cpp
    ${CMAKE_CURRENT_LIST_DIR}/libcamera_formats.cpp
    ${CMAKE_CURRENT_LIST_DIR}/libcamera_manager.cpp)
list(APPEND VL_HAL_LIBS PkgConfig::LIBCAMERA spdlog::spdlog)

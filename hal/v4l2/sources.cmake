# V4L2 camera backend (camera.backend = "v4l2"): the kernel's uAPI headers only.
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/v4l2_camera.cpp
    ${CMAKE_CURRENT_LIST_DIR}/v4l2_device_list.cpp
    ${CMAKE_CURRENT_LIST_DIR}/v4l2_formats.cpp)
list(APPEND VL_HAL_LIBS spdlog::spdlog)

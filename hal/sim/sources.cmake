# The simulated rig: the daemon-facing backends here, the scene/renderer/ground truth in
# renderer_sources.cmake.
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/light_timeline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/sim_camera.cpp
    ${CMAKE_CURRENT_LIST_DIR}/sim_gpio.cpp)
include(${CMAKE_CURRENT_LIST_DIR}/renderer_sources.cmake)

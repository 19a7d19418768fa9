# The simulated rig. The scene/renderer sources are listed in renderer_sources.cmake (owned by
# the simulator's author); the daemon-facing backends are here.
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/light_timeline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/sim_camera.cpp
    ${CMAKE_CURRENT_LIST_DIR}/sim_gpio.cpp)
if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/renderer_sources.cmake)
    include(${CMAKE_CURRENT_LIST_DIR}/renderer_sources.cmake)
else()
    # No renderer in this tree: the sim camera backend says so at start-up.
    list(APPEND VL_HAL_SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_rig_unavailable.cpp)
endif()

# veinlight_hal: the world outside the process behind small interfaces (camera, gpio, display,
# clock), their backends, and the on-disk formats (io/). May use pipeline/, never daemon/.
# Each backend folder lists its sources in <folder>/sources.cmake.
set(VL_HAL_SOURCES "")
set(VL_HAL_LIBS "")
foreach(part io core sim replay file null libcamera v4l2 gpiod drm)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/sources.cmake)
        include(${part}/sources.cmake)
    endif()
endforeach()

add_library(veinlight_hal STATIC ${VL_HAL_SOURCES})
veinlight_target(veinlight_hal)
target_include_directories(veinlight_hal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(veinlight_hal PUBLIC veinlight_pipeline Threads::Threads ${VL_HAL_LIBS})

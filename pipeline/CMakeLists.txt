# veinlight_pipeline: pure computation on images and geometry. No threads of its own (a stage
# may split its work over a std::jthread scoped inside one call, joined before it returns, with
# the same result on any thread count), no I/O, no globals; nothing here includes hal/ or
# daemon/ (tests/layering_test checks it).
#
# Each module lists its own sources in <module>/sources.cmake (so that modules grow
# independently); this file only collects them.
set(VL_PIPELINE_SOURCES "")
foreach(module base geometry structured_light segmentation stereo calibration render tracking)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
        include(${module}/sources.cmake)
    endif()
endforeach()

add_library(veinlight_pipeline STATIC ${VL_PIPELINE_SOURCES})
veinlight_target(veinlight_pipeline)
target_include_directories(veinlight_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(veinlight_pipeline PUBLIC veinlight_opencv Eigen3::Eigen Threads::Threads)

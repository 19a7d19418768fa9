list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/plane_warp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/surface_warp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_projection.cpp)

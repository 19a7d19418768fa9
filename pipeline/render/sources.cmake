list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/centerline_band.cpp
    ${CMAKE_CURRENT_LIST_DIR}/grid_map.cpp
    ${CMAKE_CURRENT_LIST_DIR}/plane_warp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/steady_overlay.cpp
    ${CMAKE_CURRENT_LIST_DIR}/surface_warp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_projection.cpp)
# The 2D overlay's per-frame loops (the mask's block occupancy, a byte-wise OR over the frame)
# and the steady overlay's vote need the vectoriser, which -O2 in GCC 12 runs only on loops of known trip count (see
# pipeline/segmentation/sources.cmake).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/plane_warp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/steady_overlay.cpp PROPERTIES COMPILE_OPTIONS
    "$<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O3>")

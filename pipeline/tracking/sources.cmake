list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/global_motion.cpp
    ${CMAKE_CURRENT_LIST_DIR}/image_pyramid.cpp
    ${CMAKE_CURRENT_LIST_DIR}/lucas_kanade.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_tracker.cpp)
# The tracker's per-frame loops (the pyramid's box filter and gradients, the Lucas-Kanade
# window rows) are written for the vectoriser, which -O2 in GCC 12 runs only on loops of known
# trip count (see pipeline/segmentation/sources.cmake).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/image_pyramid.cpp
    ${CMAKE_CURRENT_LIST_DIR}/lucas_kanade.cpp PROPERTIES COMPILE_OPTIONS
    "$<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O3>")

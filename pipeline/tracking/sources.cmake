list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/global_motion.cpp
    ${CMAKE_CURRENT_LIST_DIR}/image_pyramid.cpp
    ${CMAKE_CURRENT_LIST_DIR}/lucas_kanade.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_tracker.cpp)

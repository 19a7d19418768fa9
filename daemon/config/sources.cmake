list(APPEND VL_CORE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/schema.cpp
    ${CMAKE_CURRENT_LIST_DIR}/config_schema.cpp
    ${CMAKE_CURRENT_LIST_DIR}/segmentation_section.cpp
    ${CMAKE_CURRENT_LIST_DIR}/structured_light_section.cpp
    ${CMAKE_CURRENT_LIST_DIR}/stereo_section.cpp
    ${CMAKE_CURRENT_LIST_DIR}/config_loader.cpp)

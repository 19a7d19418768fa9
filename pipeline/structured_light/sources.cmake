list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/gray_code_pattern.cpp)

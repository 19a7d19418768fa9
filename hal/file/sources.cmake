list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/png_display.cpp)

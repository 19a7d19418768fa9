list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/clock.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gray_converter.cpp)

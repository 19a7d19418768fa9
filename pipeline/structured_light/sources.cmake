list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/gray_code_pattern.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gray_code_decoder.cpp
    ${CMAKE_CURRENT_LIST_DIR}/opencv_gray_code.cpp
    ${CMAKE_CURRENT_LIST_DIR}/ray_table.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_model.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_model_builder.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_reconstructor.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_scanner.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_shading.cpp)

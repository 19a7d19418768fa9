list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calib_file.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibration_capture.cpp
    ${CMAKE_CURRENT_LIST_DIR}/capture_dir.cpp
    ${CMAKE_CURRENT_LIST_DIR}/classifier_file.cpp
    ${CMAKE_CURRENT_LIST_DIR}/file_bytes.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_ply.cpp
    ${CMAKE_CURRENT_LIST_DIR}/ply_file.cpp
    ${CMAKE_CURRENT_LIST_DIR}/png_chunks.cpp
    ${CMAKE_CURRENT_LIST_DIR}/veins_json.cpp
    ${CMAKE_CURRENT_LIST_DIR}/yaml_file.cpp)

list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/calibration_check.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibration_types.cpp
    ${CMAKE_CURRENT_LIST_DIR}/camera_calibration.cpp
    ${CMAKE_CURRENT_LIST_DIR}/chessboard.cpp
    ${CMAKE_CURRENT_LIST_DIR}/corner_detector.cpp
    ${CMAKE_CURRENT_LIST_DIR}/cross_validation.cpp
    ${CMAKE_CURRENT_LIST_DIR}/epipolar_error.cpp
    ${CMAKE_CURRENT_LIST_DIR}/error_stats.cpp
    ${CMAKE_CURRENT_LIST_DIR}/levenberg_marquardt.cpp
    ${CMAKE_CURRENT_LIST_DIR}/procam_refinement.cpp
    ${CMAKE_CURRENT_LIST_DIR}/projector_calibration.cpp
    ${CMAKE_CURRENT_LIST_DIR}/projector_corners.cpp
    ${CMAKE_CURRENT_LIST_DIR}/stereo_calibration.cpp)

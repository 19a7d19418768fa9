# 3D veins from the two views (IAS paper section 3.2): see vein_reconstructor.h for the stages.
list(APPEND VL_PIPELINE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/centerline_matcher.cpp
    ${CMAKE_CURRENT_LIST_DIR}/feature_homography.cpp
    ${CMAKE_CURRENT_LIST_DIR}/smoothing_spline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/stereo_geometry.cpp
    ${CMAKE_CURRENT_LIST_DIR}/transfer_model.cpp
    ${CMAKE_CURRENT_LIST_DIR}/transfer_prior.cpp
    ${CMAKE_CURRENT_LIST_DIR}/triangulator.cpp
    ${CMAKE_CURRENT_LIST_DIR}/tube_mesh.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_fitter.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_reconstructor.cpp)

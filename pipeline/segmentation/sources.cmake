# Vein segmentation (IAS paper section 3.1): see segmenter.h for the stages.
set(VL_SEGMENTATION_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/branch_spline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gap_repair.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gaussian_matched_filter.cpp
    ${CMAKE_CURRENT_LIST_DIR}/hand_mask.cpp
    ${CMAKE_CURRENT_LIST_DIR}/hessian_features.cpp
    ${CMAKE_CURRENT_LIST_DIR}/image_kernels.cpp
    ${CMAKE_CURRENT_LIST_DIR}/iuwt.cpp
    ${CMAKE_CURRENT_LIST_DIR}/line_profile.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mask_refiner.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mlp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/pixel_features.cpp
    ${CMAKE_CURRENT_LIST_DIR}/segmenter.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skeleton_tracer.cpp
    ${CMAKE_CURRENT_LIST_DIR}/thinning.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vessel_classifier.cpp)
list(APPEND VL_PIPELINE_SOURCES ${VL_SEGMENTATION_SOURCES})
# The per-frame kernels are plain loops written for the vectoriser; GCC's -O2 only vectorises
# loops whose trip count is known, so optimised builds use -O3 here. -fno-math-errno lets
# sqrt/log vectorise (errno is never read); -fno-trapping-math lets loops with selects around
# a division or square root vectorise (nothing here reads floating-point exception flags; the
# values are unchanged).
set_source_files_properties(${VL_SEGMENTATION_SOURCES} PROPERTIES COMPILE_OPTIONS
    "$<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O3;-fno-math-errno;-fno-trapping-math>")

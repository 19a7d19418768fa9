# hal/sim renderer: scene generator, renderer, ground truth, capture renderer and the live
# SimRig (included from sources.cmake, which lists the daemon-facing backends).
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/board_poses.cpp
    ${CMAKE_CURRENT_LIST_DIR}/capture_renderer.cpp
    ${CMAKE_CURRENT_LIST_DIR}/frame_composer.cpp
    ${CMAKE_CURRENT_LIST_DIR}/frame_truth.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gradient_noise.cpp
    ${CMAKE_CURRENT_LIST_DIR}/ground_truth.cpp
    ${CMAKE_CURRENT_LIST_DIR}/hand_shape.cpp
    ${CMAKE_CURRENT_LIST_DIR}/height_field.cpp
    ${CMAKE_CURRENT_LIST_DIR}/led_ring.cpp
    ${CMAKE_CURRENT_LIST_DIR}/live_sim_rig.cpp
    ${CMAKE_CURRENT_LIST_DIR}/materials.cpp
    ${CMAKE_CURRENT_LIST_DIR}/motion_script.cpp
    ${CMAKE_CURRENT_LIST_DIR}/rest_maps.cpp
    ${CMAKE_CURRENT_LIST_DIR}/rest_maps_prefetcher.cpp
    ${CMAKE_CURRENT_LIST_DIR}/rig_generator.cpp
    ${CMAKE_CURRENT_LIST_DIR}/scene.cpp
    ${CMAKE_CURRENT_LIST_DIR}/scene_ablation.cpp
    ${CMAKE_CURRENT_LIST_DIR}/scene_intersector.cpp
    ${CMAKE_CURRENT_LIST_DIR}/sim_rig.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_marks.cpp
    ${CMAKE_CURRENT_LIST_DIR}/truth_files.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vein_tree.cpp
    ${CMAKE_CURRENT_LIST_DIR}/view_maps.cpp)
list(APPEND VL_HAL_LIBS nlohmann_json::nlohmann_json)
# The live render's per-pixel loops: let them vectorise (-O2 of GCC 12 rarely does), and keep
# sqrt inline (no errno).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/frame_composer.cpp
    PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")

# The layering rule of DESIGN.md, checked on the source tree: pipeline/ includes nothing from
# hal/ or daemon/, hal/ nothing from daemon/.
add_test(NAME layering.pipeline_is_pure
    COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(layering.pipeline_is_pure PROPERTIES LABELS unit)

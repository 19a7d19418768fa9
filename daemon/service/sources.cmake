list(APPEND VL_CORE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/calibration_monitor.cpp
    ${CMAKE_CURRENT_LIST_DIR}/capture_thread.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mode_scheduler.cpp
    ${CMAKE_CURRENT_LIST_DIR}/notifier.cpp
    ${CMAKE_CURRENT_LIST_DIR}/output_thread.cpp
    ${CMAKE_CURRENT_LIST_DIR}/overlay_pipeline_factory.cpp
    ${CMAKE_CURRENT_LIST_DIR}/plane_overlay_pipeline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/scan_collector.cpp
    ${CMAKE_CURRENT_LIST_DIR}/scan_processor.cpp
    ${CMAKE_CURRENT_LIST_DIR}/segmentation_thread.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_fit.cpp
    ${CMAKE_CURRENT_LIST_DIR}/skin_state_builder.cpp
    ${CMAKE_CURRENT_LIST_DIR}/stereo_overlay_pipeline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/stereo_pairer.cpp
    ${CMAKE_CURRENT_LIST_DIR}/worker.cpp)
list(APPEND VL_CORE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/backends.cpp
    ${CMAKE_CURRENT_LIST_DIR}/metrics_reporter.cpp
    ${CMAKE_CURRENT_LIST_DIR}/runtime.cpp
    ${CMAKE_CURRENT_LIST_DIR}/runtime_factory.cpp
    ${CMAKE_CURRENT_LIST_DIR}/service.cpp)

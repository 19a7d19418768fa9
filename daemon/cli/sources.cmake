list(APPEND VL_CLI_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/arg_parser.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_check.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_projector.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_support.cpp
    ${CMAKE_CURRENT_LIST_DIR}/command_errors.cpp
    ${CMAKE_CURRENT_LIST_DIR}/command_table.cpp
    ${CMAKE_CURRENT_LIST_DIR}/list_devices_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/process_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/simulate_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/status_command.cpp)

# support-bundle and the archive writer it uses.
list(APPEND VL_CLI_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/support_bundle.cpp
    ${CMAKE_CURRENT_LIST_DIR}/support_bundle_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/tar_gz_writer.cpp)

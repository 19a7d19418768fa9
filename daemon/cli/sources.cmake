list(APPEND VL_CLI_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/arg_parser.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_check.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_projector.cpp
    ${CMAKE_CURRENT_LIST_DIR}/calibrate_support.cpp
    ${CMAKE_CURRENT_LIST_DIR}/command_table.cpp
    ${CMAKE_CURRENT_LIST_DIR}/process_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/simulate_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/status_command.cpp)

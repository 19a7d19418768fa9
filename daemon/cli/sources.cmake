list(APPEND VL_CLI_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/arg_parser.cpp
    ${CMAKE_CURRENT_LIST_DIR}/command_table.cpp
    ${CMAKE_CURRENT_LIST_DIR}/process_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/simulate_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/segment_command.cpp
    ${CMAKE_CURRENT_LIST_DIR}/status_command.cpp)

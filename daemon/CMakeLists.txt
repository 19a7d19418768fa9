# daemon/: the service (veinlightd) and the engineer's CLI (veinlight) over one core library.
set(VL_CORE_SOURCES "")
set(VL_CLI_SOURCES "")
foreach(part config logging service cli)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/sources.cmake)
        include(${part}/sources.cmake)
    endif()
endforeach()

# veinlight_core: config, logging, metrics, rings, threads, scheduler - everything of the
# service except main(), so that the tests drive it in-process.
add_library(veinlight_core STATIC ${VL_CORE_SOURCES})
veinlight_target(veinlight_core)
target_include_directories(veinlight_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(veinlight_core PUBLIC VEINLIGHT_VERSION="${PROJECT_VERSION}")
target_link_libraries(veinlight_core PUBLIC
    veinlight_hal veinlight_pipeline tomlplusplus::tomlplusplus spdlog::spdlog fmt::fmt
    nlohmann_json::nlohmann_json PkgConfig::SYSTEMD Threads::Threads)

# The CLI commands live in a library too, so that tests can call them in-process.
add_library(veinlight_cli STATIC ${VL_CLI_SOURCES})
veinlight_target(veinlight_cli)
target_link_libraries(veinlight_cli PUBLIC veinlight_core PRIVATE ZLIB::ZLIB)

add_executable(veinlight cli/main.cpp)
veinlight_target(veinlight)
target_link_libraries(veinlight PRIVATE veinlight_cli)

add_executable(veinlightd veinlightd_main.cpp)
veinlight_target(veinlightd)
target_link_libraries(veinlightd PRIVATE veinlight_cli veinlight_core)

install(TARGETS veinlight veinlightd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Benchmarks (Google Benchmark). Each module adds its own bench program here:
#   veinlight_add_benchmark(<name> SOURCES ... LIBS ...)
# Run them from the build tree, e.g. ./bench/segmentation_bench --benchmark_repetitions=10
function(veinlight_add_benchmark name)
    cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${B_SOURCES})
    veinlight_target(${name})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE VEINLIGHT_DATA_DIR_DEFAULT="${VEINLIGHT_DATA_DIR}")
    target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
endfunction()

file(GLOB bench_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${bench_parts})
    include(${part})
endforeach()

# Target benchmarks (docs/PERFORMANCE.md, "DLS IK step" and "Target RT loop").
if(NOT COVERBAL_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

add_executable(ik_bench ik_bench.cpp)
target_include_directories(ik_bench SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(ik_bench PRIVATE coverbal_ik coverbal_config ${orocos_kdl_LIBRARIES}
                      benchmark::benchmark coverbal_flags)
add_test(NAME ik_bench_smoke COMMAND ik_bench --benchmark_min_time=0.01
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(ik_bench_smoke PROPERTIES LABELS "bench;no-sanitizer" TIMEOUT 300)

add_executable(rt_loop_bench rt_loop_bench.cpp)
target_include_directories(rt_loop_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rt_loop_bench PRIVATE coverbal_target_rt coverbal_cia402 coverbal_config
                      benchmark::benchmark coverbal_flags)
# Smoke: a short tick run and 2 x 200 ticks of wake-up latency.
add_test(NAME rt_loop_bench_smoke
         COMMAND rt_loop_bench --latency_ticks=200 --latency_blocks=2 --benchmark_min_time=0.01
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(rt_loop_bench_smoke PROPERTIES LABELS "bench;no-sanitizer" TIMEOUT 300)

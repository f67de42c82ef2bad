# Host -> target frame latency over DDS (docs/PERFORMANCE.md, "DDS frame latency").
if(NOT COVERBAL_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(frame_latency_bench frame_latency_bench.cpp)
target_include_directories(frame_latency_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(frame_latency_bench PRIVATE coverbal_host_dds coverbal_target_dds benchmark::benchmark
                      coverbal_flags)
add_test(NAME frame_latency_bench_smoke
         COMMAND frame_latency_bench --benchmark_min_time=0.01 --ddsperf_seconds=3
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(frame_latency_bench_smoke PROPERTIES LABELS "bench;no-sanitizer;dds" TIMEOUT 300)

# Request -> first frame at the target over DDS (docs/PERFORMANCE.md, "Request to first frame"):
# this host process against a spawned coverbal-target (--sim and --virtual-can).
if(TARGET coverbal-target AND TARGET coverbal_perform)
  add_executable(first_frame_bench first_frame_bench.cpp)
  target_include_directories(first_frame_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(first_frame_bench PRIVATE coverbal_perform coverbal_host_dds
                        benchmark::benchmark coverbal_flags)
  target_compile_definitions(first_frame_bench PRIVATE
                             COVERBAL_TARGET_BIN="$<TARGET_FILE:coverbal-target>")
  add_dependencies(first_frame_bench coverbal-target)
  add_test(NAME first_frame_bench_smoke
           COMMAND first_frame_bench --first_frame_reps=2
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(first_frame_bench_smoke PROPERTIES LABELS "bench;no-sanitizer;dds"
                       TIMEOUT 600)
endif()

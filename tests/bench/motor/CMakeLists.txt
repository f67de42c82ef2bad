# Motor planning + frame sampling of a 3-chunk utterance (docs/PERFORMANCE.md, "Motor planning").
if(NOT COVERBAL_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(motor_bench motor_bench.cpp)
target_link_libraries(motor_bench PRIVATE coverbal_scheduler coverbal_motor coverbal_murml
                      coverbal_speech coverbal_conditions coverbal_config coverbal_model
                      benchmark::benchmark coverbal_flags)
# The kitchen scenario's 3-chunk instructions (examples/kitchen).
target_compile_definitions(motor_bench PRIVATE COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME motor_bench_smoke COMMAND motor_bench --benchmark_min_time=0.01
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(motor_bench_smoke PROPERTIES LABELS "bench;no-sanitizer" TIMEOUT 300)

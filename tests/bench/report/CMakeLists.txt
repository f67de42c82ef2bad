# The benchmark suite's table (docs/PERFORMANCE.md, "Benchmark suite"): bench_report reads the
# results of tests/bench/run. The quick suite runs every benchmark once (smoke) and the report;
# it fails only if a benchmark or the runner breaks, never on timing.
if(NOT COVERBAL_BUILD_BENCHMARKS)
  return()
endif()
add_executable(bench_report bench_report.cpp)
target_link_libraries(bench_report PRIVATE coverbal_util coverbal_flags)
add_test(NAME bench_suite_quick
         COMMAND ${PROJECT_SOURCE_DIR}/tests/bench/run --quick --no-build
                 --build-dir ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_suite_quick PROPERTIES LABELS "bench;no-sanitizer;dds" TIMEOUT 900)

# Speech–gesture sync across plants and bodies (docs/PERFORMANCE.md, "Sync across plants and
# bodies"; issue 20 item 5): a plain program, run by tests/bench/run (full, or --quick).
if(NOT COVERBAL_BUILD_BENCHMARKS)
  return()
endif()
add_executable(sync_bench sync_bench.cpp)
target_link_libraries(sync_bench PRIVATE coverbal_calibrate coverbal_perform coverbal_scheduler
                      coverbal_conditions coverbal_murml coverbal_sim_config coverbal_config
                      coverbal_model coverbal_flags)
# The examples, kitchen files, plant and body fixtures and the 16-chunk utterance.
target_compile_definitions(sync_bench PRIVATE COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME sync_bench_smoke COMMAND sync_bench --quick WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(sync_bench_smoke PROPERTIES LABELS "bench;no-sanitizer" TIMEOUT 300)

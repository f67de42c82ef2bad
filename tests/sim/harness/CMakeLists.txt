coverbal_add_test(NAME sim_harness_test SOURCES sim_harness_test.cpp
                  LIBS coverbal_sim_harness coverbal_sim_controllers LABELS unit)
# The sim stack on the reference body scaled by 0.3 and 1.5 (tests/fixtures/bodies).
coverbal_add_test(NAME sim_scaled_body_test SOURCES scaled_body_test.cpp
                  LIBS coverbal_sim_harness coverbal_sim_controllers LABELS unit)
target_compile_definitions(sim_scaled_body_test PRIVATE
                           COVERBAL_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")

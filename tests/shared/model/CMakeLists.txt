coverbal_add_test(NAME robot_model_test SOURCES robot_model_test.cpp
                  LIBS coverbal_model coverbal_config LABELS unit)
# The reference body scaled by 0.3 and 1.5 (tests/fixtures/bodies).
coverbal_add_test(NAME scaled_body_test SOURCES scaled_body_test.cpp
                  LIBS coverbal_model coverbal_config coverbal_ik LABELS unit)
target_compile_definitions(scaled_body_test PRIVATE
                           COVERBAL_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")
# Mesh-only, box and collision-free bodies (tests/fixtures/bodies/mesh_only; issue 21 item 5).
coverbal_add_test(NAME mesh_body_test SOURCES mesh_body_test.cpp
                  LIBS coverbal_model coverbal_config coverbal_ik LABELS unit)
target_compile_definitions(mesh_body_test PRIVATE
                           COVERBAL_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")

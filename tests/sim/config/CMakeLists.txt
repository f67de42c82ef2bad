coverbal_add_test(NAME sim_config_test SOURCES sim_config_test.cpp LIBS coverbal_sim_config LABELS unit)
# The plant-variant sim configs under tests/fixtures/plants.
coverbal_add_test(NAME sim_plant_fixtures_test SOURCES plant_fixtures_test.cpp
                  LIBS coverbal_sim_config coverbal_util LABELS unit)
target_compile_definitions(sim_plant_fixtures_test PRIVATE
                           COVERBAL_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")

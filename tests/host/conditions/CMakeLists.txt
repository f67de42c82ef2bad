# The scenario, the condition transforms and the place bindings (host/conditions). The test
# names keep their study_ prefix, as before the code moved out of host/study.
coverbal_add_test(NAME study_scenario_test SOURCES scenario_test.cpp
                  LIBS coverbal_conditions coverbal_util LABELS unit)
coverbal_add_test(NAME study_conditions_test SOURCES conditions_test.cpp
                  LIBS coverbal_conditions LABELS unit)
coverbal_add_test(NAME study_kitchen_murml_test SOURCES kitchen_murml_test.cpp
                  LIBS coverbal_conditions coverbal_murml coverbal_config LABELS unit)

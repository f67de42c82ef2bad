coverbal_add_test(NAME target_sim_controller_test SOURCES target_sim_controller_test.cpp
                  LIBS coverbal_sim_controllers coverbal_sim_harness LABELS unit)

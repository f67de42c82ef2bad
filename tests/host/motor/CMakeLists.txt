coverbal_add_test(NAME motor_test
  SOURCES trajectory_test.cpp planner_test.cpp keyframe_test.cpp sampler_test.cpp joint_move_test.cpp
          ik_feasibility_test.cpp
  LIBS coverbal_motor coverbal_config coverbal_model LABELS unit)

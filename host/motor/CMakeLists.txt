# The motor layer: local motor programs, motor control programs, trajectories, keyframes,
# feasibility and frame sampling (ACE's motor level). Host only.
add_library(coverbal_motor
  hand_orientation.cpp time_law.cpp stroke_path.cpp symmetry.cpp virtual_human.cpp
  motor_program.cpp joint_move.cpp feasibility.cpp ik_feasibility.cpp motor_planner.cpp frame_sampler.cpp)
add_library(coverbal::motor ALIAS coverbal_motor)
target_include_directories(coverbal_motor PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverbal_motor PRIVATE COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coverbal_motor
  PUBLIC coverbal_model coverbal_config coverbal_frames coverbal_ik Eigen3::Eigen
  PRIVATE coverbal_limits coverbal_util coverbal_host_util coverbal_flags)

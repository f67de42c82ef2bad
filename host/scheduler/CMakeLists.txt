add_library(coverbal_scheduler blackboard.cpp calibration.cpp chunk_timing.cpp forward_model.cpp gesture_form.cpp servo_model.cpp
            runtime_scheduler.cpp stroke_fit.cpp utterance_planner.cpp)
target_include_directories(coverbal_scheduler PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_scheduler PUBLIC coverbal_model coverbal_config coverbal_murml coverbal_motor
                      coverbal_speech coverbal_ik coverbal_host_util PRIVATE coverbal_util coverbal_flags)

# `coverbal plan`
add_library(coverbal_scheduler_cli OBJECT plan_command.cpp)
target_include_directories(coverbal_scheduler_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_scheduler_cli PRIVATE coverbal_scheduler coverbal_calibrate coverbal_conditions
                      coverbal_flags)
target_link_libraries(coverbal PRIVATE coverbal_scheduler_cli coverbal_scheduler)

# The target's RT loop: frame store and interpolation, safety supervisor (joint limits:
# shared/limits),
# controller tick, clocks and the RT thread runner.
add_library(coverbal_target_rt STATIC clock.cpp frame_buffer.cpp controller.cpp rt_thread.cpp)
add_library(coverbal::target_rt ALIAS coverbal_target_rt)
target_include_directories(coverbal_target_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_target_rt
  PUBLIC coverbal_ik coverbal_limits coverbal_rt coverbal_config coverbal_drives coverbal_frames coverbal_msgs Threads::Threads
  PRIVATE coverbal_flags)

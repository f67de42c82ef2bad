# Joint limit enforcement of the commanded positions: the target's RT loop applies it every tick,
# and the host's planner runs the same code where it predicts what the target commands.
add_library(coverbal_limits joint_limiter.cpp)
add_library(coverbal::limits ALIAS coverbal_limits)
target_include_directories(coverbal_limits PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_limits PUBLIC coverbal_model PRIVATE coverbal_flags)

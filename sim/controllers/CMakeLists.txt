# The control loops the sim runs: the target's real controller (the default) and a stand-in used
# where a test must command the drives directly (e.g. past the joint limits).
add_library(coverbal_sim_controllers target_sim_controller.cpp stand_in_controller.cpp)
target_include_directories(coverbal_sim_controllers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_sim_controllers PUBLIC coverbal_sim_harness coverbal_target_rt
                      PRIVATE coverbal_flags)

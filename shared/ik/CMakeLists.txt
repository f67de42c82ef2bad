# Damped-least-squares IK and the tracking tick, shared by the target's RT loop and the host's
# feasibility checks and emulation of that loop.
add_library(coverbal_ik dls_ik.cpp tracking_step.cpp)
add_library(coverbal::ik ALIAS coverbal_ik)
target_include_directories(coverbal_ik PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_ik PUBLIC coverbal_model coverbal_frames Eigen3::Eigen PRIVATE coverbal_flags)

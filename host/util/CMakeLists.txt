# Host-side utilities (threads allowed; never linked into the target's RT loop).
find_package(Threads REQUIRED)
add_library(coverbal_host_util job_runner.cpp)
target_include_directories(coverbal_host_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_host_util PUBLIC Threads::Threads PRIVATE coverbal_flags)

# `coverbal calibrate`: the forward model's figures measured on a robot (sim or coverbal-target),
# and the choice of calibration file every run makes.
add_library(coverbal_calibrate STATIC calibrate.cpp calibration_lookup.cpp)
target_include_directories(coverbal_calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverbal_calibrate PRIVATE COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coverbal_calibrate
  PUBLIC coverbal_perform coverbal_scheduler
  PRIVATE coverbal_murml coverbal_sim_config coverbal_config coverbal_util coverbal_flags)

add_library(coverbal_calibrate_cli OBJECT calibrate_command.cpp)
target_include_directories(coverbal_calibrate_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_calibrate_cli PRIVATE coverbal_calibrate coverbal_flags)
# host/cli (which defines `coverbal`) is added after this folder: link once it exists.
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR}
               CALL target_link_libraries coverbal PRIVATE coverbal_calibrate_cli coverbal_calibrate)

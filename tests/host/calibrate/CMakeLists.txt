# coverbal calibrate on the simulated plant, and the choice of calibration file.
coverbal_add_test(NAME calibrate_test SOURCES calibrate_test.cpp
                  LIBS coverbal_calibrate coverbal_config LABELS "sim" TIMEOUT 900)
target_compile_definitions(calibrate_test PRIVATE
                           COVERBAL_CALIBRATE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
# The full test moves on whole plants: seconds in release, many minutes under a sanitizer.
coverbal_add_test(NAME calibrate_plant_test SOURCES calibrate_plant_test.cpp
                  LIBS coverbal_calibrate coverbal_config LABELS "sim;sanitizer-slow" TIMEOUT 900)
target_compile_definitions(calibrate_plant_test PRIVATE
                           COVERBAL_CALIBRATE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out-plant")
# coverbal calibrate --target against a running coverbal-target (virtual CAN) over DDS.
include(CoverbalDds)
coverbal_add_dds_test(NAME dds_calibrate_target_test SOURCES calibrate_target_dds_test.cpp
                      LIBS coverbal_util coverbal_msgs LABELS integration no-sanitizer TIMEOUT 600)
target_compile_definitions(dds_calibrate_target_test PRIVATE
                           COVERBAL_TARGET_BIN="$<TARGET_FILE:coverbal-target>"
                           COVERBAL_BIN="$<TARGET_FILE:coverbal>"
                           COVERBAL_CALIBRATE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(dds_calibrate_target_test coverbal-target coverbal)

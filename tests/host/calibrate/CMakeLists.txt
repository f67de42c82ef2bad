# coverbal calibrate on the simulated plant, and the choice of calibration file.
coverbal_add_test(NAME calibrate_test SOURCES calibrate_test.cpp
                  LIBS coverbal_calibrate coverbal_config LABELS "sim" TIMEOUT 900)
target_compile_definitions(calibrate_test PRIVATE
                           COVERBAL_CALIBRATE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")

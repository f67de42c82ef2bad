coverbal_add_test(NAME joint_limiter_test SOURCES joint_limiter_test.cpp
                  LIBS coverbal_limits coverbal_config LABELS unit)

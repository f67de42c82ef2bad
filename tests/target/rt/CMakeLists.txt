coverbal_add_test(NAME joint_limiter_test SOURCES joint_limiter_test.cpp
                  LIBS coverbal_target_rt coverbal_config LABELS unit)
coverbal_add_test(NAME frame_buffer_test SOURCES frame_buffer_test.cpp
                  LIBS coverbal_target_rt coverbal_config LABELS unit)
# 10^5 hostile frames take seconds in release and ~6 min under ASan+UBSan at -O0: a longer
# timeout there, so the sanitizer preset judges behaviour, not speed.
if(COVERBAL_SANITIZE)
  set(_controller_test_timeout 1200)
else()
  set(_controller_test_timeout 300)
endif()
coverbal_add_test(NAME controller_test SOURCES controller_test.cpp
                  LIBS coverbal_target_rt coverbal_ideal_drives coverbal_config LABELS unit
                  TIMEOUT ${_controller_test_timeout})
coverbal_add_test(NAME rt_thread_test SOURCES rt_thread_test.cpp
                  LIBS coverbal_target_rt LABELS unit)
# Counts heap allocations with an interposed operator new / malloc: not under sanitizers.
coverbal_add_test(NAME controller_alloc_test SOURCES controller_alloc_test.cpp
                  LIBS coverbal_target_rt coverbal_ideal_drives coverbal_config LABELS "unit;no-sanitizer")
coverbal_add_test(NAME controller_first_frame_test SOURCES controller_first_frame_test.cpp
                  LIBS coverbal_target_rt coverbal_ideal_drives coverbal_config LABELS unit)

coverbal_add_test(NAME joint_limiter_test SOURCES joint_limiter_test.cpp
                  LIBS coverbal_target_rt coverbal_config LABELS unit)
coverbal_add_test(NAME frame_buffer_test SOURCES frame_buffer_test.cpp
                  LIBS coverbal_target_rt coverbal_config LABELS unit)
# HostileFramesNeverViolateLimits runs 10^5 frames in release (seconds) and 10^4 under the
# sanitizer presets (COVERBAL_SANITIZE, where 10^5 took > 11 min at -O0), so the default timeout
# holds for both.
coverbal_add_test(NAME controller_test SOURCES controller_test.cpp
                  LIBS coverbal_target_rt coverbal_ideal_drives coverbal_config LABELS unit)
coverbal_add_test(NAME rt_thread_test SOURCES rt_thread_test.cpp
                  LIBS coverbal_target_rt LABELS unit)
# Counts heap allocations with an interposed operator new / malloc: not under sanitizers.
coverbal_add_test(NAME controller_alloc_test SOURCES controller_alloc_test.cpp
                  LIBS coverbal_target_rt coverbal_ideal_drives coverbal_config LABELS "unit;no-sanitizer")

coverbal_add_test(NAME frame_buffer_test SOURCES frame_buffer_test.cpp
                  LIBS coverbal_target_rt coverbal_config LABELS unit)
# HostileFramesNeverViolateLimits runs 10^5 frames in release (~3 s) and 5 000 under the sanitizer
# presets (COVERBAL_SANITIZE; 10^5 took > 11 min there at -O0, 5 000 take 39-143 s, load 3-7
# on 2 cores): twice the default timeout there, for the loaded machine.
if(COVERBAL_SANITIZE)
  set(_controller_test_timeout 600)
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

coverbal_add_test(NAME scheduler_test SOURCES chunk_timing_test.cpp
                  LIBS coverbal_scheduler coverbal_config LABELS unit)
coverbal_add_test(NAME utterance_planner_test SOURCES utterance_planner_test.cpp head_keyframes_test.cpp
                  LIBS coverbal_scheduler coverbal_murml coverbal_speech coverbal_config coverbal_util LABELS unit)
coverbal_add_test(NAME stroke_fit_test SOURCES stroke_fit_test.cpp
                  LIBS coverbal_scheduler coverbal_murml coverbal_config coverbal_util LABELS unit)
coverbal_add_test(NAME calibration_file_test SOURCES calibration_test.cpp
                  LIBS coverbal_scheduler coverbal_util LABELS unit)
coverbal_add_test(NAME runtime_scheduler_test SOURCES runtime_scheduler_test.cpp
                  LIBS coverbal_scheduler coverbal_murml coverbal_speech coverbal_config coverbal_util LABELS unit)

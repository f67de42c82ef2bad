coverbal_add_test(NAME speech_espeak_test SOURCES espeak_synthesizer_test.cpp test_util.cpp
  LIBS coverbal_speech LABELS unit)
coverbal_add_test(NAME speech_external_durations_test SOURCES external_durations_test.cpp test_util.cpp
  LIBS coverbal_speech LABELS unit)
coverbal_add_test(NAME speech_pause_insertion_test SOURCES pause_insertion_test.cpp test_util.cpp
  LIBS coverbal_speech LABELS unit)
coverbal_add_test(NAME speech_audio_out_test SOURCES audio_out_test.cpp test_util.cpp
  LIBS coverbal_speech LABELS unit)
coverbal_add_test(NAME speech_source_test SOURCES speech_source_test.cpp test_util.cpp
  LIBS coverbal_speech LABELS unit)
coverbal_add_test(NAME speech_worker_protocol_test SOURCES worker_protocol_test.cpp
  LIBS coverbal_speech LABELS unit)

# `coverbal say` end to end: timeline printed, WAV written; --play on a machine without a sound
# device says so and still succeeds.
add_test(NAME speech_say_cli
  COMMAND coverbal say "Put the cup {t1} over there, {c1|} then wave." --out ${CMAKE_CURRENT_BINARY_DIR}/say.wav --play)
set_tests_properties(speech_say_cli PROPERTIES LABELS unit
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  PASS_REGULAR_EXPRESSION "marker +[0-9.]+ +t1.*marker +[0-9.]+ +c1 \\(chunk border\\).*wrote .*say.wav.*(no sound device|played)")

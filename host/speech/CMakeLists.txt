# Speech: text-to-speech with phoneme timing (espeak-ng through a worker process, or externally
# realised durations), WAV and live ALSA output, pause insertion.
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)

# The synthesis worker: one espeak-ng synthesis per process (see espeak_worker_main.cpp).
add_executable(coverbal-tts-worker espeak_worker_main.cpp worker_protocol.cpp)
target_include_directories(coverbal-tts-worker PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal-tts-worker PRIVATE PkgConfig::ESPEAK_NG coverbal_flags)
set_target_properties(coverbal-tts-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS coverbal-tts-worker RUNTIME DESTINATION bin)

add_library(coverbal_speech
  speech_input.cpp utterance.cpp worker_protocol.cpp child_process.cpp synthesis_zygote.cpp espeak_synthesizer.cpp
  external_durations.cpp pause_insertion.cpp wav_io.cpp live_playback.cpp speech_source.cpp)
add_library(coverbal::speech ALIAS coverbal_speech)
target_include_directories(coverbal_speech PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_speech PRIVATE PkgConfig::SNDFILE PkgConfig::ALSA coverbal_flags)
# The library spawns the worker; make sure it is built with it and can be found in the tree.
add_dependencies(coverbal_speech coverbal-tts-worker)
target_compile_definitions(coverbal_speech PRIVATE
  COVERBAL_TTS_WORKER_BUILD_PATH="$<TARGET_FILE:coverbal-tts-worker>")

# `coverbal say`
add_library(coverbal_speech_cli STATIC say_command.cpp)
target_link_libraries(coverbal_speech_cli PRIVATE coverbal_speech coverbal_flags)
target_include_directories(coverbal_speech_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal PRIVATE coverbal_speech_cli coverbal_speech)

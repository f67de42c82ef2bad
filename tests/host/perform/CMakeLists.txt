# coverbal perform: unit tests of its parts, and the sim-in-loop runs of every example (issue #10
# and #9's executed-sync check on the plant).
coverbal_add_test(NAME perform_unit_test SOURCES perform_unit_test.cpp
                  LIBS coverbal_perform LibXml2::LibXml2 LABELS unit)
coverbal_add_test(NAME perform_sim_test SOURCES perform_sim_test.cpp
                  LIBS coverbal_perform coverbal_util LibXml2::LibXml2 LABELS "sim" TIMEOUT 600)
target_compile_definitions(perform_sim_test PRIVATE
                           COVERBAL_PERFORM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")

# The CLI: exit codes and messages (see perform_cli.cmake).
function(perform_cli_test name args rc regex)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DCOVERBAL=$<TARGET_FILE:coverbal> "-DARGS=${args}"
                   -DEXPECT_RC=${rc} "-DEXPECT_REGEX=${regex}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/perform_cli.cmake)
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} LABELS unit)
endfunction()
set(_out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
perform_cli_test(perform_cli_help "perform --help" 0 "usage: coverbal perform FILE.murml")
perform_cli_test(perform_cli_missing "perform /nonexistent.murml --quiet --out ${_out}/missing" 1
                 "/nonexistent.murml:0:0: error: cannot open")
perform_cli_test(perform_cli_malformed
                 "perform tests/host/perform/fixtures/malformed.murml --quiet --out ${_out}/malformed" 1
                 "tests/host/perform/fixtures/malformed.murml:7:[0-9]+: error: not well-formed XML")
perform_cli_test(perform_cli_bad_affiliate
                 "perform tests/host/perform/fixtures/bad_affiliate.murml --quiet --out ${_out}/bad" 1
                 "bad_affiliate.murml:7:[0-9]+: error: affiliate onset 't9'")
perform_cli_test(perform_cli_usage "perform --bogus" 2 "unknown option --bogus")
perform_cli_test(perform_cli_no_file "perform" 2 "FILE.murml is required")
perform_cli_test(perform_cli_incongruent_needs_scenario
                 "perform examples/bathroom.murml --condition incongruent --out ${_out}/inc" 2
                 "needs the study scenario")
perform_cli_test(perform_cli_json
                 "perform examples/beat.murml --json --quiet --out ${_out}/beat" 0
                 "\"stroke_onset_error_ms\": (-?[0-9]|null).*\"path_lag_ms\": -?[0-9].*\"stroke_end_error_ms\": -?[0-9].*\"stroke_rms_mm\": [0-9].*\"stroke\": {\"planned_start_ms\"")
# A body whose URDF has only mesh collision geometry performs, and says which links' capsules
# were guessed (issue 21 item 5).
set(_mesh ${PROJECT_SOURCE_DIR}/tests/fixtures/bodies/mesh_only/coverbal_upper_body_mesh_only)
perform_cli_test(perform_cli_mesh_only_body
                 "perform examples/beat.murml --urdf ${_mesh}.urdf --hardware ${_mesh}.hardware.json --calibration none --quiet --out ${_out}/mesh_only" 0
                 "mesh_only.urdf:[0-9]+: warning: link 'l_forearm' has only mesh collision geometry")
# Real MURML by others performs as given (issue 22 item 1): ACE's gesture-only .us files (absolute
# <timing>, no speech) and ASAP's bare <murml-description> gestures (no timing: as soon as
# prepared). The corpus is third-party data beside the repository, read where it lies.
set(_corpus ${PROJECT_SOURCE_DIR}/../shared/murml-corpus)
foreach(_f 01_fo_reissverschluss 03_bae_pfeffermuehle 20_saluzafo_erde)
  perform_cli_test(perform_cli_corpus_${_f} "perform ${_corpus}/${_f}.us --json --quiet --out ${_out}/corpus_${_f}" 0
                   "\"audio_s\": 0[,.].*\"onset_goal\": \"timing\", \"affiliate_onset_ms\": [0-9]")
endforeach()
foreach(_f 09_geloro_giesskanne.us gestures_Ok.xml gestures_voila_center.xml gestures_single-wave.xml
        gestures_offerInformationRight.xml)
  perform_cli_test(perform_cli_corpus_${_f} "perform ${_corpus}/${_f} --json --quiet --out ${_out}/corpus_${_f}" 0
                   "\"onset_goal\": \"none\", \"affiliate_onset_ms\": [0-9]")
endforeach()
perform_cli_test(perform_cli_corpus_placeholders_bound
                 "perform ${_corpus}/gestures_Pnt-LocDir.xml --bind refdir=DirR --bind 'refloc=LocShoulder LocCCenterRight LocFar' --json --quiet --out ${_out}/corpus_pnt" 0
                 "\"id\": \"gestures_Pnt-LocDir\", \"effectors\": \"right arm \\+ head\", \"onset_goal\": \"none\"")
perform_cli_test(perform_cli_corpus_placeholder_unbound
                 "perform ${_corpus}/gestures_Pnt-LocDir.xml --quiet --out ${_out}/corpus_pnt_unbound" 1
                 "gestures_Pnt-LocDir.xml:5:43: error: placeholder '\\$refdir' is not bound: give it a direction value with --bind refdir=VALUE")
perform_cli_test(plan_cli_corpus_timing "plan ${_corpus}/01_fo_reissverschluss.us" 0
                 "audio 0.000 s.*gesture reissverschluss +prep +[0-9.]+ +stroke +1\\.[0-9]+")
# One truth for errors (issue 22 item 4): plan stops at the same file:line:col as check.
perform_cli_test(plan_cli_movement_without_path "plan tests/host/murml/fixtures/linear_without_end.murml" 1
                 "tests/host/murml/fixtures/linear_without_end.murml:10:9: error: a linear movement needs an end, or a direction and a distance")
perform_cli_test(perform_cli_movement_without_path "perform tests/host/murml/fixtures/linear_without_end.murml --quiet --out ${_out}/no_path" 1
                 "tests/host/murml/fixtures/linear_without_end.murml:10:9: error: a linear movement needs an end")
# Two gestures on one word and one after the last word: each gets a chunk, in order.
perform_cli_test(plan_cli_two_gestures_one_word "plan tests/host/perform/fixtures/two_gestures_one_word.murml" 0
                 "chunk 1 .*\"here\"\n +gesture g2 .*chunk 2 .*\"\"\n +gesture g3")
# The text's language chooses the voice (issue 22 item 6), and the summary names it; no warning
# for xml:lang.
perform_cli_test(perform_cli_xml_lang "perform tests/host/perform/fixtures/german.murml --json --quiet --out ${_out}/german" 0
                 "\"voice\": \"espeak-ng de at 175 wpm \\(xml:lang de-DE\\)\"")
perform_cli_test(check_cli_xml_lang_no_warning "check tests/host/perform/fixtures/german.murml" 0 "^$")
# Speech made by another TTS comes as a pair (issue 22 item 7).
perform_cli_test(perform_cli_durations_need_audio "perform examples/beat.murml --durations tests/host/speech/data/hello_annotated.pho --quiet --out ${_out}/half" 1
                 "--durations tests/host/speech/data/hello_annotated.pho needs --audio FILE.wav")
# Gestures named from a lexicon perform (issue 22 item 3): by id and function from the lexicon
# beside the file, one from --lexicon; the face entry is not performed.
perform_cli_test(perform_cli_lexicon "perform tests/host/murml/fixtures/lexicon/uses_lexicon.murml --json --quiet --out ${_out}/lexicon" 0
                 "\"id\": \"g1\", \"effectors\": \"right arm\".*\"id\": \"g2\", \"effectors\": \"both arms\".*\"id\": \"g3\"")
perform_cli_test(plan_cli_lexicon_given "plan tests/host/perform/fixtures/uses_admonish.murml --lexicon tests/host/murml/fixtures/lexicon/max.lexicon.xml" 0
                 "gesture warn +prep")
# BML performs (issue 22 item 2): speech with sync points, pointing and gaze at a bound target, a
# head nod timed by another behaviour, a MURML gesture; and BML without speech, a lexicon gesture
# at absolute times and a head shake after it.
perform_cli_test(perform_cli_bml "perform tests/host/murml/fixtures/bml/kitchen_point.bml --bind 'table=LocLowerChest LocPeripheryRight LocFar' --json --quiet --out ${_out}/bml" 0
                 "\"id\": \"look1\", \"effectors\": \"head\".*\"id\": \"point1\", \"effectors\": \"right arm \\+ head\", \"onset_goal\": \"affiliate\".*\"id\": \"nod1\".*\"id\": \"plate1\", \"effectors\": \"left arm\".*\"bml_feedback\": \\[\n +{\"bml\": \"blockProgress\", \"id\": \"bml1:start\".*{\"bml\": \"syncPointProgress\", \"id\": \"bml1:point1:strokeStart\", \"planned_s\": [0-9.]+, \"t_s\": [0-9.]+, \"measured\": true}.*\"id\": \"bml1:s1:t2\".*\"id\": \"bml1:end\"")
perform_cli_test(perform_cli_bml_unbound_target "perform tests/host/murml/fixtures/bml/kitchen_point.bml --quiet --out ${_out}/bml_unbound" 1
                 "kitchen_point.bml:9:[0-9]+: error: placeholder '\\$table' is not bound")
perform_cli_test(perform_cli_bml_gesture_only "perform tests/host/murml/fixtures/bml/gesture_only.bml --json --quiet --out ${_out}/bml_gesture_only" 0
                 "\"voice\": \"none \\(gesture-only utterance\\)\".*\"id\": \"warn1\", \"effectors\": \"right arm\", \"onset_goal\": \"timing\".*\"id\": \"shake1\", \"effectors\": \"head\", \"onset_goal\": \"timing\"")
# plan binds the study's places as perform does (issue 25): the scenario beside the file, or
# --scenario; one that does not list the file is an error naming both.
perform_cli_test(plan_cli_binds_the_scenarios_places "plan examples/kitchen/instruction5.murml" 0
                 "gesture g11_pantomimic_sieve +prep +[0-9.]+ +stroke +1.280")
perform_cli_test(plan_cli_scenario_not_listing "plan examples/beat.murml --scenario examples/kitchen/kitchen.scenario.json" 1
                 "kitchen.scenario.json: error: the scenario does not list examples/beat.murml")
# --help and exit codes of every subcommand.
foreach(cmd robot check say buses analyze plan study perform calibrate)
  perform_cli_test(cli_help_${cmd} "${cmd} --help" 0 "usage: coverbal ${cmd}")
  perform_cli_test(cli_usage_${cmd} "${cmd} --no-such-option" 2 ".")
endforeach()
perform_cli_test(cli_help_top "--help" 0 "perform")
perform_cli_test(cli_unknown_command "no-such-command" 2 "unknown command")

# --target: coverbal perform and coverbal-target over DDS on loopback.
include(CoverbalDds)
coverbal_add_dds_test(NAME dds_perform_target_test SOURCES perform_target_dds_test.cpp
                      LIBS coverbal_util coverbal_msgs LABELS integration no-sanitizer TIMEOUT 300)
target_compile_definitions(dds_perform_target_test PRIVATE
                           COVERBAL_TARGET_BIN="$<TARGET_FILE:coverbal-target>"
                           COVERBAL_BIN="$<TARGET_FILE:coverbal>"
                           COVERBAL_PERFORM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(dds_perform_target_test coverbal-target coverbal)
coverbal_add_test(NAME prepare_reuse_test SOURCES prepare_reuse_test.cpp
                  LIBS coverbal_perform LABELS unit)

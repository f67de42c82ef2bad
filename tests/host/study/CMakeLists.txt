coverbal_add_test(NAME study_t_test_test SOURCES t_test_test.cpp LIBS coverbal_study LABELS unit)
coverbal_add_test(NAME study_assignment_test SOURCES assignment_test.cpp LIBS coverbal_study LABELS unit)
coverbal_add_test(NAME study_form_test SOURCES study_form_test.cpp
                  LIBS coverbal_study_session coverbal_util LABELS unit)
coverbal_add_test(NAME study_end_to_end_test SOURCES study_end_to_end_test.cpp
                  LIBS coverbal_study_session coverbal_study coverbal_conditions coverbal_murml
                       coverbal_config coverbal_util LABELS "unit;sim" TIMEOUT 900)
coverbal_add_test(NAME study_questionnaire_test SOURCES questionnaire_test.cpp LIBS coverbal_study LABELS unit)
coverbal_add_test(NAME study_report_test SOURCES report_test.cpp
                  LIBS coverbal_study LibXml2::LibXml2 LABELS unit)

# The command end to end: tables on stdout and files in --out; a malformed file names row and column.
add_test(NAME study_analyze_cli
         COMMAND coverbal analyze tests/host/study/fixtures/responses.csv
                 --out ${CMAKE_CURRENT_BINARY_DIR}/analyze_out
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_analyze_cli PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "sympathetic +1–3 +Student +t\\(38\\) = -4.50, p < .001 \\*\\*\\*.*wrote")
add_test(NAME study_analyze_cli_malformed
         COMMAND coverbal analyze tests/host/study/fixtures/bad_responses.csv
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_analyze_cli_malformed PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "bad_responses.csv:3: error: row 2 \\(participant 'P2'\\), column 3 'sympathetic': value '7'")
add_test(NAME study_check_cli COMMAND coverbal study check WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_check_cli PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "11 utterances, 21 instruction gestures, 12 places; consistent")
add_test(NAME study_plan_cli COMMAND coverbal study plan --condition incongruent
                 --out ${CMAKE_CURRENT_BINARY_DIR}/plan_out WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_plan_cli PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "11 of 24 gestures incongruent.*g02_deictic_upper_cupboard_right +incongruent +mirror_left_right.*wrote 11 utterances")
# The console through a pseudo-terminal (the real binary), killed and resumed; and in-process.
coverbal_add_test(NAME study_wizard_console_test SOURCES wizard_console_test.cpp
                  LIBS coverbal_study_session coverbal_conditions coverbal_murml coverbal_config
                       coverbal_util LABELS "unit;sim" TIMEOUT 900)
target_compile_definitions(study_wizard_console_test PRIVATE
                           COVERBAL_EXE="$<TARGET_FILE:coverbal>"
                           COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(study_wizard_console_test coverbal)
# The console against coverbal-target --sim over DDS on loopback (the real binaries).
include(CoverbalDds)
coverbal_add_dds_test(NAME dds_wizard_console_test SOURCES wizard_console_dds_test.cpp
                      LIBS coverbal_study_session coverbal_conditions coverbal_murml coverbal_config
                           coverbal_util coverbal_msgs LABELS integration no-sanitizer TIMEOUT 900)
target_compile_definitions(dds_wizard_console_test PRIVATE
                           COVERBAL_TARGET_BIN="$<TARGET_FILE:coverbal-target>"
                           COVERBAL_EXE="$<TARGET_FILE:coverbal>"
                           COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_wizard_console_test coverbal-target coverbal)
# `study run`'s performer options: usage errors (exit 2) that name the problem.
add_test(NAME study_run_cli_target_options_need_target
         COMMAND coverbal study run --condition congruent --participant P1 --robot r2
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_run_cli_target_options_need_target PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "the target options need --performer target")
add_test(NAME study_run_cli_bad_target_option
         COMMAND coverbal study run --condition congruent --participant P1 --performer target
                 --domain 999
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_run_cli_bad_target_option PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "--domain takes 0..232.*malformed option '--domain'")
add_test(NAME study_run_cli_unknown_performer
         COMMAND coverbal study run --condition congruent --participant P1 --performer robot
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_run_cli_unknown_performer PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "unknown --performer 'robot' \\(plan, sim or target\\)")

# `study run` takes the participant's condition from the assignment and refuses a contradiction
# (issue 25 item 1); the file `study assign` writes is the committed one, byte for byte.
set(_assign ${PROJECT_SOURCE_DIR}/tests/host/study/fixtures/assignment_12_seed7_gender.csv)
add_test(NAME study_assign_cli
         COMMAND coverbal study assign --participants 12 --seed 7 --balance gender --out -
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
file(READ ${_assign} _assign_text)
string(REGEX REPLACE "([][+.*()^$?|\\])" "\\\\\\1" _assign_re "${_assign_text}")
set_tests_properties(study_assign_cli PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "^${_assign_re}$")
add_test(NAME study_run_cli_condition_contradicts_assignment
         COMMAND coverbal study run --participant F01 --assignment ${_assign} --condition incongruent
                 --log ${CMAKE_CURRENT_BINARY_DIR}/assign_run/F01.jsonl
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_run_cli_condition_contradicts_assignment PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "--condition incongruent contradicts the assignment: F01 is in condition unimodal")
add_test(NAME study_run_cli_participant_not_assigned
         COMMAND coverbal study run --participant P99 --assignment ${_assign}
                 --log ${CMAKE_CURRENT_BINARY_DIR}/assign_run/P99.jsonl
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_run_cli_participant_not_assigned PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "participant 'P99' is not in the assignment")
# analyze STUDYDIR: a folder without answers says so (once a misleading "empty file").
add_test(NAME study_analyze_cli_folder_without_answers
         COMMAND coverbal analyze tests/host/study/fixtures WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_analyze_cli_folder_without_answers PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "tests/host/study/fixtures: error: no questionnaire answers \\(\\*.answers.jsonl\\) in the folder")

# The MURML corpus is third-party test data beside the repository (../shared/murml-corpus); the
# tests read it in place and fail when it is missing.
set(COVERBAL_MURML_CORPUS_DIR ${PROJECT_SOURCE_DIR}/../shared/murml-corpus CACHE PATH
    "The MURML corpus folder (third-party test data, read in place)")
set(_murml_corpus ${COVERBAL_MURML_CORPUS_DIR})
set(_murml_defs MURML_CORPUS_DIR="${_murml_corpus}" MURML_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

coverbal_add_test(NAME murml_values_test SOURCES murml_values_test.cpp LIBS coverbal_murml LABELS unit)
coverbal_add_test(NAME murml_parser_test SOURCES murml_parser_test.cpp LIBS coverbal_murml coverbal_util LABELS unit)
target_compile_definitions(murml_parser_test PRIVATE ${_murml_defs})
coverbal_add_test(NAME murml_task_space_test SOURCES murml_task_space_test.cpp
                  LIBS coverbal_murml coverbal_config coverbal_model LABELS unit)
target_compile_definitions(murml_task_space_test PRIVATE ${_murml_defs})

# `coverbal check`: exit status and compiler-style messages (-D options precede -P).
function(murml_check_test name args rc regex)
  cmake_parse_arguments(C "" "STREAM" "" ${ARGN})
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DCOVERBAL=$<TARGET_FILE:coverbal> "-DARGS=${args}" -DEXPECT_RC=${rc}
                   "-DEXPECT_REGEX=${regex}" -DSTREAM=${C_STREAM} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake)
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} LABELS unit)
endfunction()
file(GLOB _corpus_files ${_murml_corpus}/*.us ${_murml_corpus}/*.xml)
list(JOIN _corpus_files " " _corpus_args)
murml_check_test(murml_check_cli_corpus "examples/bathroom.murml ${_corpus_args}" 0 "^$")
murml_check_test(murml_check_cli_errors "tests/host/murml/fixtures/bad_affiliate.murml examples/bathroom.murml" 1
  "tests/host/murml/fixtures/bad_affiliate.murml:7:29: error: affiliate end 't3' names no <time id> of the speech \\(known: t1, t2\\) \\[/definition/utterance/behaviorspec/gesture/affiliate/@end\\]\ntests/host/murml/fixtures/bad_affiliate.murml:9:34: warning: unknown basic hand shape 'BSclaw'")
murml_check_test(murml_check_cli_dump "--dump examples/bathroom.murml" 0
  "\"lateral\": \"LocCenterLeft\".*\"diagnostics\": \\[\\]" STREAM stdout)
# One truth for errors (issue 22 item 4): what plan rejects for the file's sake, check rejects at
# the same file:line:col.
set(_no_path "tests/host/murml/fixtures/linear_without_end.murml:10:9: error: a linear movement needs an end, or a direction and a distance")
murml_check_test(murml_check_cli_movement_without_path "tests/host/murml/fixtures/linear_without_end.murml" 1 "${_no_path}")
# (plan's side: perform_cli_plan_movement_without_path in tests/host/perform)
# Gesture lexicons (issue 22 item 3): a lexicon checks as a file of its own (ISO-8859-1 here);
# an utterance's references resolve against the lexicons beside it, an entry of a scope the
# robot lacks is reported where it is used, an unknown one names what the lexicons hold.
set(_lex tests/host/murml/fixtures/lexicon)
murml_check_test(murml_check_cli_lexicon "${_lex}/max.lexicon.xml" 0 "^$")
murml_check_test(murml_check_cli_lexicon_used "${_lex}/uses_lexicon.murml" 0
  "^${_lex}/uses_lexicon.murml:12:36: warning: gesture 'g4': lexicon entry 'smile' \\(${_lex}/max.lexicon.xml:28\\) is of scope 'face', which this robot lacks; the gesture is not performed[^\n]*\n$")
murml_check_test(murml_check_cli_lexicon_unknown_entry "${_lex}/unknown_entry.murml" 1
  "unknown_entry.murml:5:36: error: gesture 'g1': no lexicon entry has the id or function 'no_such_entry' \\(in ${_lex}/max.lexicon.xml: admonish_1, function signal_admonition, groesse, function show_größe")
murml_check_test(murml_check_cli_lexicon_not_loaded "tests/host/perform/fixtures/uses_admonish.murml" 1
  "uses_admonish.murml:6:38: error: gesture 'warn' names the lexicon entry 'admonish_1', and no lexicon is loaded")
murml_check_test(murml_check_cli_lexicon_given "--lexicon ${_lex}/max.lexicon.xml tests/host/perform/fixtures/uses_admonish.murml" 0 "^$")
murml_check_test(murml_check_cli_lexicon_not_a_lexicon "--lexicon examples/beat.murml tests/host/perform/fixtures/uses_admonish.murml" 1
  "examples/beat.murml:1:1: error: not a gesture lexicon")
# BML behaviours (issue 22 item 2): a behaviour of a body part the robot lacks is a warning naming
# it; the rest check clean.
murml_check_test(murml_check_cli_bml "tests/host/murml/fixtures/bml/kitchen_point.bml tests/host/murml/fixtures/bml/gesture_only.bml" 0
  "^tests/host/murml/fixtures/bml/kitchen_point.bml:12:3: warning: BML behaviour <faceLexeme>: the robot has no face; ignored[^\n]*\n$")
murml_check_test(murml_check_cli_dump_lexicon "--dump ${_lex}/max.lexicon.xml" 0
  "\"dialect\": \"lexicon\".*\"lexicon\": \\[.*\"id\": \"groesse\".*\"name\": \"show_größe\"" STREAM stdout)
murml_check_test(murml_check_cli_usage "--bogus x" 2 "unknown option")
murml_check_test(murml_check_cli_missing "/nonexistent.murml" 1 "/nonexistent.murml:0:0: error: cannot open")

# libFuzzer target, built with clang (the main build may use g++) by a custom command, run for a
# bounded time. Not under the sanitizer presets: it carries its own ASan/UBSan.
find_program(COVERBAL_CLANGXX NAMES clang++ clang++-14)
if(COVERBAL_CLANGXX AND NOT COVERBAL_SANITIZE)
  set(_fuzz_src
      ${CMAKE_CURRENT_SOURCE_DIR}/murml_fuzz.cpp
      ${PROJECT_SOURCE_DIR}/host/murml/values.cpp
      ${PROJECT_SOURCE_DIR}/host/murml/document.cpp
      ${PROJECT_SOURCE_DIR}/host/murml/parser.cpp
      ${PROJECT_SOURCE_DIR}/host/murml/lexicon.cpp
      ${PROJECT_SOURCE_DIR}/host/murml/json_dump.cpp
      ${PROJECT_SOURCE_DIR}/shared/util/json.cpp)
  set(_fuzz_dirs ${EIGEN3_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR} ${LIBXML2_INCLUDE_DIRS} ${LIBXML2_INCLUDE_DIR})
  list(REMOVE_DUPLICATES _fuzz_dirs)
  set(_fuzz_includes -I${PROJECT_SOURCE_DIR})
  foreach(d IN LISTS _fuzz_dirs)
    list(APPEND _fuzz_includes -isystem ${d})
  endforeach()
  set(_fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/murml_fuzzer)
  add_custom_command(
    OUTPUT ${_fuzz_bin}
    COMMAND ${COVERBAL_CLANGXX} -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -DEIGEN_MPL2_ONLY ${_fuzz_includes} ${_fuzz_src}
            ${LIBXML2_LIBRARIES} -o ${_fuzz_bin}
    DEPENDS ${_fuzz_src} ${PROJECT_SOURCE_DIR}/host/murml/values.hpp ${PROJECT_SOURCE_DIR}/host/murml/document.hpp
            ${PROJECT_SOURCE_DIR}/host/murml/parser.hpp ${PROJECT_SOURCE_DIR}/host/murml/json_dump.hpp
            ${PROJECT_SOURCE_DIR}/host/murml/lexicon.hpp ${PROJECT_SOURCE_DIR}/host/murml/limits.hpp
    COMMENT "Building the MURML libFuzzer target with clang"
    VERBATIM)
  add_custom_target(murml_fuzz ALL DEPENDS ${_fuzz_bin})
  add_test(NAME murml_fuzz
           COMMAND ${CMAKE_COMMAND} -DFUZZER=${_fuzz_bin} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/fuzz_run
                   "-DSEEDS=${PROJECT_SOURCE_DIR}/examples;${_murml_corpus};${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
                   -DSECONDS=20 -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/murml.dict
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  set_tests_properties(murml_fuzz PROPERTIES LABELS "fuzz;no-sanitizer" TIMEOUT 180)
else()
  message(STATUS "MURML fuzz target not built (needs clang++ and a build without COVERBAL_SANITIZE)")
endif()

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

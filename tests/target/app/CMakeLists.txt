include(CoverbalDds)
coverbal_add_test(NAME target_options_test SOURCES target_options_test.cpp
                  LIBS coverbal_target_app LABELS unit)
# The binary's command line, configuration errors and exit codes (no DDS participant is made).
coverbal_add_test(NAME coverbal_target_cli_test SOURCES coverbal_target_cli_test.cpp
                  LIBS coverbal_config LABELS "integration;no-sanitizer")
target_include_directories(coverbal_target_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverbal_target_cli_test PRIVATE
                           COVERBAL_TARGET_BIN="$<TARGET_FILE:coverbal-target>")
add_dependencies(coverbal_target_cli_test coverbal-target)
# The binary over DDS: a host sees its status and drives it; SIGTERM/SIGINT stop it safely.
# Needs the host side (HostLink, dds_peer): not in a target-only build.
if(COVERBAL_BUILD_HOST)
  coverbal_add_dds_test(NAME dds_coverbal_target_test SOURCES coverbal_target_dds_test.cpp
                        LIBS coverbal_host_dds LABELS integration no-sanitizer TIMEOUT 300)
  target_compile_definitions(dds_coverbal_target_test PRIVATE
                             COVERBAL_TARGET_BIN="$<TARGET_FILE:coverbal-target>"
                             COVERBAL_DDS_PEER="$<TARGET_FILE:dds_peer>")
  if(COVERBAL_BUILD_SIM)
    target_compile_definitions(dds_coverbal_target_test PRIVATE COVERBAL_TARGET_HAS_SIM=1)
  endif()
  add_dependencies(dds_coverbal_target_test coverbal-target dds_peer)
endif()
# cmake --install of the robot PC component into a scratch prefix (runs the installed binary:
# not in a cross build).
if(CMAKE_CROSSCOMPILING)
  return()
endif()
add_test(NAME coverbal_target_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-check -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(coverbal_target_install PROPERTIES LABELS "integration" TIMEOUT 120)

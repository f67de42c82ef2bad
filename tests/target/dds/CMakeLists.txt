# The host side of every test here is host/dds (HostLink): not in a target-only build.
if(NOT COVERBAL_BUILD_HOST)
  return()
endif()
include(CoverbalDds)
# The host/rogue peer the multi-process tests start.
add_executable(dds_peer dds_peer.cpp ${PROJECT_SOURCE_DIR}/tests/support/tsan_dds_suppressions.cpp)
target_link_libraries(dds_peer PRIVATE coverbal_host_dds coverbal_config coverbal_model coverbal_flags)
target_include_directories(dds_peer PRIVATE ${PROJECT_SOURCE_DIR})

# Timing-dependent (deadlines, leases, process start-up, security handshakes): no-sanitizer. Run
# under TSan they showed no race reports, but timeouts on a loaded machine.
coverbal_add_dds_test(NAME dds_bridge_test SOURCES bridge_test.cpp
                      LIBS coverbal_target_dds coverbal_host_dds LABELS integration no-sanitizer)
coverbal_add_dds_test(NAME dds_two_process_test SOURCES two_process_test.cpp
                      LIBS coverbal_target_dds LABELS integration no-sanitizer)
coverbal_add_dds_test(NAME dds_security_test SOURCES security_test.cpp
                      LIBS coverbal_target_dds coverbal_host_dds LABELS integration no-sanitizer)
# Host process -> Bridge -> the real RT loop (Controller on IdealDrives, RtThread at 1 kHz).
coverbal_add_dds_test(NAME dds_controller_bridge_test SOURCES controller_bridge_test.cpp
                      LIBS coverbal_target_dds coverbal_target_rt coverbal_ideal_drives coverbal_config
                      LABELS integration no-sanitizer TIMEOUT 300)
# The first-frame stamp of the status topic (request -> first frame latency), in one process.
coverbal_add_dds_test(NAME dds_first_frame_status_test SOURCES first_frame_status_test.cpp
                      LIBS coverbal_target_dds coverbal_target_rt coverbal_ideal_drives
                           coverbal_host_dds coverbal_config
                      LABELS integration no-sanitizer TIMEOUT 300)
foreach(t dds_two_process_test dds_security_test dds_controller_bridge_test)
  target_compile_definitions(${t} PRIVATE COVERBAL_DDS_PEER="$<TARGET_FILE:dds_peer>")
  add_dependencies(${t} dds_peer)
endforeach()

# coverbal-target, the robot PC binary: the RT loop, the DDS bridge and the drives (SocketCAN or
# virtual CAN with emulated CiA 402 drives). coverbal_target_app holds everything but main() so
# tests can use it.
add_library(coverbal_target_app STATIC target_options.cpp target_app.cpp)
target_include_directories(coverbal_target_app PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverbal_target_app PRIVATE COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coverbal_target_app
  PUBLIC coverbal_target_rt coverbal_target_dds coverbal_cia402 coverbal_config
  PRIVATE coverbal_flags)

add_executable(coverbal-target main.cpp)
target_link_libraries(coverbal-target PRIVATE coverbal_target_app coverbal_flags)

# Installed layout (cmake --install build/release --prefix /usr/local):
#   bin/coverbal-target
#   share/coverbal/robots/   reference URDF + hardware file (the defaults of --urdf/--hardware)
#   share/coverbal/dds/      Cyclone profiles (loopback: the default of --dds; network; secure)
#   lib/systemd/system/coverbal-target.service
include(GNUInstallDirs)
install(TARGETS coverbal-target RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/shared/robots/coverbal_upper_body.urdf
              ${PROJECT_SOURCE_DIR}/shared/robots/coverbal_upper_body.hardware.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/coverbal/robots)
install(FILES ${PROJECT_SOURCE_DIR}/shared/msgs/dds/loopback.xml
              ${PROJECT_SOURCE_DIR}/shared/msgs/dds/network.xml
              ${PROJECT_SOURCE_DIR}/shared/msgs/dds/secure.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/coverbal/dds)
set(COVERBAL_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
    "Where cmake --install puts coverbal-target.service (relative to the prefix)")
configure_file(coverbal-target.service.in ${CMAKE_CURRENT_BINARY_DIR}/coverbal-target.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/coverbal-target.service
        DESTINATION ${COVERBAL_SYSTEMD_UNIT_DIR})

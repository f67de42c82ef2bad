# coverbal-target, the robot PC binary: the RT loop, the DDS bridge and the drives (SocketCAN or
# virtual CAN with emulated CiA 402 drives). coverbal_target_app holds everything but main() so
# tests can use it.
add_library(coverbal_target_app STATIC target_options.cpp target_app.cpp)
target_include_directories(coverbal_target_app PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverbal_target_app PRIVATE COVERBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coverbal_target_app
  PUBLIC coverbal_target_rt coverbal_target_dds coverbal_cia402 coverbal_config
  PRIVATE coverbal_flags)

# --sim: the Simbody plant in real time (sim/harness), when the sim is built.
if(COVERBAL_BUILD_SIM)
  target_sources(coverbal_target_app PRIVATE sim_runner.cpp)
  target_compile_definitions(coverbal_target_app PRIVATE COVERBAL_TARGET_WITH_SIM=1)
  target_link_libraries(coverbal_target_app PRIVATE coverbal_sim_harness coverbal_sim_config)
endif()

add_executable(coverbal-target main.cpp)
target_link_libraries(coverbal-target PRIVATE coverbal_target_app coverbal_flags)

# Installed layout (cmake --install build/release --prefix /usr/local):
#   bin/coverbal-target
#   share/coverbal/robots/   reference URDF + hardware file (the defaults of --urdf/--hardware)
#   share/coverbal/dds/      Cyclone profiles (loopback: the default of --dds; network; secure)
#   lib/systemd/system/coverbal-target.service
# `cmake --install <build> --component coverbal-target` installs only these (the robot PC).
include(GNUInstallDirs)
install(TARGETS coverbal-target RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT coverbal-target)
install(FILES ${PROJECT_SOURCE_DIR}/shared/robots/coverbal_upper_body.urdf
              ${PROJECT_SOURCE_DIR}/shared/robots/coverbal_upper_body.hardware.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/coverbal/robots COMPONENT coverbal-target)
install(FILES ${PROJECT_SOURCE_DIR}/shared/msgs/dds/loopback.xml
              ${PROJECT_SOURCE_DIR}/shared/msgs/dds/network.xml
              ${PROJECT_SOURCE_DIR}/shared/msgs/dds/secure.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/coverbal/dds COMPONENT coverbal-target)
set(COVERBAL_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
    "Where cmake --install puts coverbal-target.service (relative to the prefix)")
# The unit names the binary by the prefix given at install time (cmake --install --prefix).
install(CODE "set(COVERBAL_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/coverbal-target.service.in\"
                 \"${CMAKE_CURRENT_BINARY_DIR}/install/coverbal-target.service\" @ONLY)"
        COMPONENT coverbal-target)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/coverbal-target.service
        DESTINATION ${COVERBAL_SYSTEMD_UNIT_DIR} COMPONENT coverbal-target)

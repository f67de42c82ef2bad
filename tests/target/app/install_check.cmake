# cmake -DBUILD_DIR=... -DPREFIX=... -P install_check.cmake
# Installs the coverbal-target component into PREFIX and checks the robot PC's files: the
# binary runs from there, the unit names it, the data files it defaults to are beside it.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                        --component coverbal-target
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}): ${out} ${err}")
endif()
foreach(f bin/coverbal-target lib/systemd/system/coverbal-target.service
          share/coverbal/robots/coverbal_upper_body.urdf
          share/coverbal/robots/coverbal_upper_body.hardware.json
          share/coverbal/dds/loopback.xml share/coverbal/dds/network.xml
          share/coverbal/dds/secure.xml)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()
file(READ ${PREFIX}/lib/systemd/system/coverbal-target.service unit)
foreach(line "ExecStart=${PREFIX}/bin/coverbal-target" "LimitRTPRIO=" "LimitMEMLOCK=infinity"
             "Restart=on-failure" "RestartPreventExitStatus=2")
  string(FIND "${unit}" "${line}" at)
  if(at LESS 0)
    message(FATAL_ERROR "the unit lacks '${line}':\n${unit}")
  endif()
endforeach()
# The installed binary finds its default robot files in PREFIX/share/coverbal: a hardware file
# with a broken name fails naming the installed URDF it was checked against.
execute_process(COMMAND ${PREFIX}/bin/coverbal-target --help RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "usage: coverbal-target")
  message(FATAL_ERROR "installed coverbal-target --help: ${rc} ${out}")
endif()
execute_process(COMMAND ${PREFIX}/bin/coverbal-target --urdf /nonexistent.urdf
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "/nonexistent.urdf")
  message(FATAL_ERROR "installed coverbal-target --urdf /nonexistent.urdf: ${rc} ${err}")
endif()
file(REMOVE_RECURSE ${PREFIX})

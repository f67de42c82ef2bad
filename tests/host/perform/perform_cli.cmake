# Runs `coverbal ARGS` and checks its exit status and that stdout+stderr match a regex.
# -DCOVERBAL=bin -DARGS="a b" -DEXPECT_RC=n -DEXPECT_REGEX=re
separate_arguments(_args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${COVERBAL} ${_args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL EXPECT_RC)
  message(FATAL_ERROR "coverbal ${ARGS}: exit ${rc}, expected ${EXPECT_RC}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "coverbal ${ARGS}: output does not match '${EXPECT_REGEX}'\nstdout:\n${out}\nstderr:\n${err}")
endif()

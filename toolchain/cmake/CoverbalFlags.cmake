# Compiler flags shared by every Coverbal target. Use coverbal_target_defaults(<target>).
add_library(coverbal_flags INTERFACE)
target_compile_options(coverbal_flags INTERFACE -Wall -Wextra -Wpedantic)
if(COVERBAL_WERROR)
  target_compile_options(coverbal_flags INTERFACE -Werror)
endif()
# Eigen: keep the RT path allocation-free and fast; invariants are checked by our own code
# (always, not only in debug builds), so Eigen's debug asserts stay as the build type sets them.
target_compile_definitions(coverbal_flags INTERFACE EIGEN_MPL2_ONLY)

if(COVERBAL_SANITIZE)
  string(REPLACE ";" "," _san "${COVERBAL_SANITIZE}")
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_san})
  # Lets tests scale long randomized loops down where instrumentation makes them 10-50x slower
  # (e.g. Controller.HostileFramesNeverViolateLimits); release builds keep the full counts.
  target_compile_definitions(coverbal_flags INTERFACE COVERBAL_SANITIZE=1)
endif()

# Adds every directory under `dir` that has a CMakeLists.txt, descending through folders that
# have none, so each concept folder (hal/can, tests/target/rt, ...) is added without editing a
# parent list.
function(coverbal_add_subdirectories dir)
  file(GLOB _children LIST_DIRECTORIES true RELATIVE ${dir} ${dir}/*)
  list(SORT _children)
  foreach(_c IN LISTS _children)
    if(IS_DIRECTORY ${dir}/${_c})
      if(EXISTS ${dir}/${_c}/CMakeLists.txt)
        add_subdirectory(${dir}/${_c})
      elseif(NOT _c MATCHES "^(robots|data|corpus|fixtures)$")
        coverbal_add_subdirectories(${dir}/${_c})
      endif()
    endif()
  endforeach()
endfunction()

# A GoogleTest executable registered with CTest. Usage:
#   coverbal_add_test(NAME robot_model_test SOURCES a.cpp LIBS coverbal_model [LABELS unit])
function(coverbal_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  # Tests labelled no-sanitizer (allocation counters that interpose malloc, timing-dependent
  # process tests) would crash or mislead under ASan/TSan, and gtest discovery runs them at
  # build time: under a sanitizer the target exists (so the caller's target_* calls work) but is
  # neither built by default nor registered with CTest.
  if(COVERBAL_SANITIZE AND "no-sanitizer" IN_LIST T_LABELS)
    add_executable(${T_NAME} EXCLUDE_FROM_ALL ${T_SOURCES})
    target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} coverbal_flags GTest::gtest GTest::gtest_main)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} coverbal_flags GTest::gtest GTest::gtest_main)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(CMAKE_CROSSCOMPILING)
    # Cross builds run their tests in software emulation (qemu-user): 10x the time.
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * 10")
  endif()
  gtest_discover_tests(${T_NAME}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    TEST_LIST ${T_NAME}_TESTS
    PROPERTIES TIMEOUT ${T_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
  coverbal_set_discovered_test_labels(${T_NAME} "${T_LABELS}")
endfunction()

# Gives every test gtest_discover_tests(TEST_LIST <target>_TESTS) found in <target> the labels.
# (Passed through gtest_discover_tests' PROPERTIES, a list of labels is split into separate
# arguments and every label after the first is lost, e.g. "bench;no-sanitizer" loses no-sanitizer.)
function(coverbal_set_discovered_test_labels target labels)
  if(NOT labels)
    return()
  endif()
  set(_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  # Tests whose timing depends on the machine being quiet (DDS discovery, deadlines and
  # liveliness across processes) run alone: label them dds or serial.
  set(_serial "")
  if("dds" IN_LIST labels OR "serial" IN_LIST labels)
    set(_serial " RUN_SERIAL TRUE")
  endif()
  file(WRITE ${_file}
       "if(${target}_TESTS)\n  set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${labels}\"${_serial})\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_file})
endfunction()

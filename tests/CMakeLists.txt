# Each concept folder below adds itself (see toolchain/cmake/CoverbalFlags.cmake). A target-only
# build (COVERBAL_BUILD_HOST=OFF / COVERBAL_BUILD_SIM=OFF, e.g. the aarch64 cross build) leaves
# out the tests of what it does not build.
file(GLOB _test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _test_dirs)
foreach(_d IN LISTS _test_dirs)
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_d})
    continue()
  endif()
  if((_d STREQUAL "host" AND NOT COVERBAL_BUILD_HOST) OR
     (_d STREQUAL "sim" AND NOT COVERBAL_BUILD_SIM))
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  else()
    coverbal_add_subdirectories(${CMAKE_CURRENT_SOURCE_DIR}/${_d})
  endif()
endforeach()

# Cross toolchain for an aarch64 robot PC, using Debian's cross compiler and arm64 multiarch
# development packages. One-time set-up on the build machine (as root):
#   dpkg --add-architecture arm64 && apt-get update
#   COVERBAL_SETUP_EXTRA="g++-aarch64-linux-gnu qemu-user libeigen3-dev liburdfdom-dev:arm64 \
#     libxml2-dev:arm64 cyclonedds-dev:arm64 libgtest-dev:arm64" toolchain/setup.sh
# Build the target and its unit tests, then run the tests under qemu-user:
#   cmake -S . -B build/aarch64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake
#   cmake --build build/aarch64 && ctest --test-dir build/aarch64
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr/lib/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
# Tests run through qemu-user (qemu-user: qemu-aarch64; qemu-user-static: qemu-aarch64-static).
# The dynamic loader and libc.so.6 must come from the same glibc build. With the multiarch
# libc6:arm64 installed (it comes with the arm64 -dev packages), its loader is
# /lib/ld-linux-aarch64.so.1 and qemu needs no prefix. `-L /usr/aarch64-linux-gnu` would take the
# cross toolchain's loader (libc6-arm64-cross, another build) while the libraries in
# /usr/lib/aarch64-linux-gnu pull in the multiarch libc.so.6: glibc's private loader/libc
# interface then disagrees and the first pthread_create loops forever (seen with 2.36-8cross1
# against 2.36-9+deb12u15). Only without multiarch libc does the toolchain's sysroot serve.
find_program(COVERBAL_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(COVERBAL_QEMU_AARCH64)
  if(EXISTS /lib/ld-linux-aarch64.so.1)
    set(CMAKE_CROSSCOMPILING_EMULATOR ${COVERBAL_QEMU_AARCH64})
  else()
    set(CMAKE_CROSSCOMPILING_EMULATOR ${COVERBAL_QEMU_AARCH64};-L;/usr/aarch64-linux-gnu)
  endif()
endif()
set(COVERBAL_BUILD_HOST OFF CACHE BOOL "")
set(COVERBAL_BUILD_SIM OFF CACHE BOOL "")
set(COVERBAL_BUILD_BENCHMARKS OFF CACHE BOOL "")

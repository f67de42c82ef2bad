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
# Tests run through qemu-user with the arm64 sysroot (qemu-user: qemu-aarch64; qemu-user-static:
# qemu-aarch64-static).
find_program(COVERBAL_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(COVERBAL_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${COVERBAL_QEMU_AARCH64};-L;/usr/aarch64-linux-gnu)
endif()
set(COVERBAL_BUILD_HOST OFF CACHE BOOL "")
set(COVERBAL_BUILD_SIM OFF CACHE BOOL "")
set(COVERBAL_BUILD_BENCHMARKS OFF CACHE BOOL "")

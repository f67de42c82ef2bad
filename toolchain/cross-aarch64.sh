#!/usr/bin/env bash
# Cross build of the robot PC side (target/, hal/, shared/; no host, no sim) for an aarch64
# robot PC, and its unit tests run under qemu-user on this machine.
#
#   toolchain/cross-aarch64.sh [BUILD_DIR]        (as root or with sudo; default build/aarch64)
#
# Steps (each printed with its time):
#   1. packages: Debian's cross compiler (g++-aarch64-linux-gnu), qemu-user-static, and the
#      target's arm64 development packages through multiarch (dpkg --add-architecture arm64):
#      liburdfdom-dev, libxml2-dev, cyclonedds-dev, libgtest-dev (libeigen3-dev is
#      architecture-independent; idlc runs on the build machine from cyclonedds-tools). apt is
#      asked first (simulation) and the script stops if it would remove any package: arm64 and
#      amd64 versions of a Multi-Arch: same library must be identical, so apt may have to
#      upgrade amd64 libraries to the version the arm64 ones have, but never remove one.
#   2. configure with toolchain/aarch64-linux-gnu.cmake (COVERBAL_BUILD_HOST=OFF,
#      COVERBAL_BUILD_SIM=OFF, no benchmarks), Release, -Werror;
#   3. build everything of the target (coverbal-target, libraries, tests);
#   4. run the tests labelled `unit` through ctest, which starts each test binary through
#      qemu-aarch64(-static) (CMAKE_CROSSCOMPILING_EMULATOR; see the toolchain file for why no
#      -L prefix with multiarch libc6:arm64); test timeouts are 10x the native ones there;
#      gtest discovery also runs under qemu (PRE_TEST mode, at ctest time);
#   5. a summary: file type of coverbal-target, tests passed/failed, time per step.
# Environment: COVERBAL_CROSS_JOBS (default 2), COVERBAL_CROSS_SKIP_INSTALL=1 (packages present).
# Not part of CI (.ci/run): a full cross build and qemu test run takes minutes on 2 cores.
set -euo pipefail

cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build/aarch64}
JOBS=${COVERBAL_CROSS_JOBS:-2}
LOG_DIR=$BUILD_DIR/cross-logs
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "cross-aarch64.sh: must run as root or with sudo available" >&2; exit 1; fi
fi

HOST_PACKAGES=(g++-aarch64-linux-gnu qemu-user-static cyclonedds-tools libeigen3-dev
               liburdfdom-headers-dev cmake ninja-build pkg-config)
ARM64_PACKAGES=(liburdfdom-dev:arm64 libxml2-dev:arm64 cyclonedds-dev:arm64 libgtest-dev:arm64)

declare -a STEP_NAMES STEP_SECONDS
step() {  # step NAME COMMAND...
  local name=$1; shift
  local t0=$SECONDS
  echo "== $name"
  "$@"
  STEP_NAMES+=("$name"); STEP_SECONDS+=($((SECONDS - t0)))
}

install_packages() {
  if [ "${COVERBAL_CROSS_SKIP_INSTALL:-0}" = 1 ]; then echo "(skipped)"; return; fi
  export DEBIAN_FRONTEND=noninteractive
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    $SUDO dpkg --add-architecture arm64
  fi
  local missing=()
  for p in "${HOST_PACKAGES[@]}" "${ARM64_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then echo "all packages present"; return; fi
  $SUDO apt-get update -qq
  local sim
  sim=$(apt-get install -s --no-install-recommends "${missing[@]}" 2>&1) || {
    echo "$sim" | tail -20
    echo "cross-aarch64.sh: apt cannot install the arm64 packages beside the amd64 ones (above)" >&2
    exit 1
  }
  if echo "$sim" | grep -q '^Remv '; then
    echo "$sim" | grep '^Remv '
    echo "cross-aarch64.sh: apt would remove the packages above to co-install the arm64 ones;" \
         "not done (multiarch conflict)" >&2
    exit 1
  fi
  echo "$sim" | grep '^Inst ' | grep -v ':arm64' | sed 's/^/amd64 upgrade: /' || true
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

configure() {
  cmake -S . -B "$BUILD_DIR" -G Ninja \
    -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake \
    -DCMAKE_BUILD_TYPE=Release -DCOVERBAL_WERROR=ON \
    -DCMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_MODE=PRE_TEST
}

build() {
  mkdir -p "$LOG_DIR"
  cmake --build "$BUILD_DIR" -j"$JOBS" 2>&1 | tee "$LOG_DIR/build.log" | grep -E "error:|warning:|FAILED" || true
  [ "${PIPESTATUS[0]}" -eq 0 ]
}

TEST_RC=0
run_tests() {
  mkdir -p "$LOG_DIR"
  # Generous timeouts: every test runs in software emulation.
  ctest --test-dir "$BUILD_DIR" -L unit -j"$JOBS" --timeout 900 --output-on-failure \
    > "$LOG_DIR/ctest.log" 2>&1 || TEST_RC=$?
  tail -n 15 "$LOG_DIR/ctest.log"
}

T0=$SECONDS
step "packages" install_packages
step "configure ($BUILD_DIR)" configure
step "build (-j$JOBS)" build
step "unit tests under qemu-aarch64" run_tests

echo
echo "== summary: aarch64 cross build of the target"
file "$BUILD_DIR/target/app/coverbal-target" | sed 's/^/  /'
grep -E "tests passed|tests failed out of" "$LOG_DIR/ctest.log" | sed 's/^/  /' || true
for i in "${!STEP_NAMES[@]}"; do printf '  %-36s %5d s\n' "${STEP_NAMES[$i]}" "${STEP_SECONDS[$i]}"; done
printf '  %-36s %5d s\n' "total" $((SECONDS - T0))
echo "  logs: $LOG_DIR/build.log, $LOG_DIR/ctest.log"
exit "$TEST_RC"

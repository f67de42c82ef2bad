// Command line of coverbal-target, the robot PC binary. Parsing only checks the syntax and
// ranges; files are opened by TargetApp::configure. Errors are messages a user can act on, and
// the program exits with kExitUsage on them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace coverbal::target {

// Exit codes of coverbal-target (and its tests).
inline constexpr int kExitOk = 0;       // ran and stopped safely (SIGINT/SIGTERM, --run-for)
inline constexpr int kExitRuntime = 1;  // failed while running: CAN, drives, DDS, RT thread
inline constexpr int kExitUsage = 2;    // bad command line or configuration file

enum class DriveMode : std::uint8_t {
  kSocketCan,   // the hardware file's CAN interfaces through SocketCAN (the robot)
  kVirtualCan,  // virtual CAN buses with emulated CiA 402 drives (no hardware)
  kSim,         // the Simbody plant in real time (sim/harness)
};

struct TargetOptions {
  std::string urdf_path;      // empty: the shipped reference robot
  std::string hardware_path;  // empty: the shipped reference hardware file
  std::string dds_profile;    // Cyclone XML file; empty: $CYCLONEDDS_URI, else the shipped loopback
  std::optional<std::uint32_t> dds_domain;  // empty: $COVERBAL_DDS_DOMAIN, else 0
  std::string partition;                    // empty: $COVERBAL_DDS_PARTITION, else "coverbal"
  DriveMode drives = DriveMode::kSocketCan;
  double rate_hz = 0.0;  // 0: the hardware file's control_rate_hz
  int priority = 80;     // SCHED_FIFO priority; 0: normal scheduling
  int cpu = -1;          // pin the RT thread; -1: no affinity
  bool lock_memory = true;
  double boot_timeout_s = 15.0;  // drives booted and enabled within this
  double run_for_s = 0.0;        // > 0: stop by itself after this long (demos, tests)
  bool quiet = false;            // no state-change lines on stdout
  bool help = false;
};

struct ParseResult {
  TargetOptions options;
  std::string error;  // non-empty: usage error (print it with the usage, exit kExitUsage)
};

ParseResult parseTargetOptions(const std::vector<std::string>& args);  // args without argv[0]
std::string targetUsage();

}  // namespace coverbal::target

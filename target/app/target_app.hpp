// coverbal-target as a library (main.cpp only adds signals and exit codes): configure from the
// command-line options, start the drives, the RT loop (target::Controller on an RtThread) and the
// DDS bridge, and shut down safely.
//
// Phases and their errors:
//   configure()  loads the URDF, the hardware file and the DDS profile path. Throws ConfigError
//                (a file or value the user must fix: exit 2).
//   start()      opens the CAN buses (or builds the virtual ones with emulated drives), creates
//                the DDS participant and bridge, starts the RT thread (SCHED_FIFO/mlockall where
//                permitted, else warnings on stderr). Throws std::runtime_error (exit 1).
//   waitReady()  until the drives are booted and enabled (the supervisor leaves STARTING).
//   shutdown()   the bridge stops taking commands; a STOP makes the arms decelerate within their
//                acceleration limits and hold; the RT thread stops; every drive gets a quick stop,
//                and the bus keeps cycling until the drives report it.
// Threads: every member function from one control thread (main).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/drives/joint_drives.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/model/robot_model.hpp"
#include "target/app/target_options.hpp"
#include "target/dds/bridge.hpp"
#include "target/rt/controller.hpp"
#include "target/rt/rt_thread.hpp"

namespace coverbal::target {

class SimRunner;

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What moves the joints: JointDrives plus the work the RT thread does after each cycle (e.g.
// stepping emulated drives). Built by TargetApp::start from the drive mode.
class DriveStack {
 public:
  virtual ~DriveStack() = default;
  virtual hal::JointDrives& drives() = 0;
  // RT thread, after JointDrives::cycle(now_ns): RT-safe.
  virtual void afterCycle(std::int64_t now_ns) { (void)now_ns; }
  // After stopAll() and some cycles: no drive is in "operation enabled" any more.
  virtual bool allStopped() const = 0;
  virtual std::string describe() const = 0;
  virtual std::string faultReason() const { return {}; }
};

struct ShutdownReport {
  bool held = false;            // the supervisor reached a hold (or was not moving) before the stop
  bool drives_stopped = false;  // every drive left "operation enabled" after the quick stop
  SupervisorState final_state = SupervisorState::kStarting;
};

class TargetApp {
 public:
  explicit TargetApp(TargetOptions options);
  ~TargetApp();
  TargetApp(const TargetApp&) = delete;
  TargetApp& operator=(const TargetApp&) = delete;

  void configure();
  void start();
  // true: drives enabled (HOLDING or later). false after timeout_s or on a fault (*why says).
  bool pollReady(std::string* why) const;
  ShutdownReport shutdown();

  ControllerStatus status() const { return controller_->status(); }
  const Bridge& bridge() const { return *bridge_; }
  // Ticks the loop missed (RT thread overruns; --sim: ticks that started a period late).
  std::uint64_t missedTicks() const;
  std::string faultReason() const { return stack_ ? stack_->faultReason() : std::string(); }
  const TargetOptions& options() const { return options_; }
  const model::RobotModel& model() const { return *model_; }
  const msgs::DdsSettings& ddsSettings() const { return dds_; }
  double rateHz() const { return rate_hz_; }
  std::string summary() const;  // one line: robot, drives, DDS, rate, RT scheduling

 private:
  class Loop;
  class MonotonicDrives;

  TargetOptions options_;
  std::string urdf_path_, hardware_path_;
  config::HardwareConfig hw_;
  std::unique_ptr<model::RobotModel> model_;
  msgs::DdsSettings dds_;
  double rate_hz_ = 1000.0;

  std::unique_ptr<DriveStack> stack_;
  std::unique_ptr<MonotonicDrives> drives_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Loop> loop_;
  std::unique_ptr<Bridge> bridge_;
  PosixClock deadline_clock_{CLOCK_MONOTONIC};
  PosixClock stamp_clock_{CLOCK_REALTIME};
  std::unique_ptr<RtThread> rt_;
  std::unique_ptr<SimRunner> sim_;  // --sim only: the harness owns the loop instead of rt_
};

// A shipped data file: <prefix>/share/coverbal/<relative> beside an installed binary, else the
// source tree's file (a build-tree binary). E.g. "robots/coverbal_upper_body.urdf",
// "dds/loopback.xml".
std::string shippedFile(const std::string& relative);

}  // namespace coverbal::target

// Sim-in-loop: the target's control loop, the drives and the plant in lock-step on one simulated
// clock. Each control tick at t = k * period:
//   1. frames due by t + lead are delivered to the controller (the DDS reader's handoff);
//   2. controller.tick(t): the target's RT tick, which cycles the JointDrives (Cia402Drives on
//      the emulated CAN buses, or the direct bridge);
//   3. the drive emulators process their frames at t (SYNC, RPDO, TPDO);
//   4. the plant and servos advance to t + period (fixed-step integration);
//   5. encoders -> position actual; one trace row for tick k.
// Single-threaded: same inputs give a bit-identical trace.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hal/cia402/cia402_drives.hpp"
#include "hal/cia402/emulated_robot.hpp"
#include "hal/drives/joint_drives.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/frames/task_frame.hpp"
#include "shared/model/kinematics.hpp"
#include "sim/bus/drive_coupling.hpp"
#include "sim/harness/frame_source.hpp"
#include "sim/rig/direct_drives.hpp"
#include "sim/rig/sim_rig.hpp"
#include "sim/trace/trace_writer.hpp"

namespace coverbal::sim {

// The control loop under test: the target's RT loop (target/rt), adapted.
class SimController {
 public:
  virtual ~SimController() = default;
  virtual std::string describe() const = 0;
  // A frame arrives (non-RT side of the target's handoff).
  virtual void deliver(const frames::TaskFrame& frame) = 0;
  // One RT tick at simulated time now_ns; it cycles the JointDrives it was built on.
  virtual void tick(std::int64_t now_ns) = 0;
  // What the tick did: reference frame, IK targets, commanded and measured joints, supervisor
  // state, drive return (the harness fills tick, time, actual joints and wrist poses).
  virtual void record(TickRecord& out) const = 0;
  // The frame source is exhausted (called once, right after the last frame was delivered): the
  // host's "all frames sent" (END). Default: nothing.
  virtual void endOfStream() {}
};

enum class DriveBackend {
  kCia402,  // Cia402Drives over virtual CAN to the HAL's drive emulators (the real code path)
  kDirect,  // DirectDrives: same timing, no protocol (faster; for tests of the plant alone)
};

struct SimSetup {
  std::string urdf_path;
  std::string hardware_path;
  SimConfig config;
  DriveBackend backend = DriveBackend::kCia402;
  can::VirtualBusOptions bus;  // latency / loss for the emulated buses
};

struct DriveFaultInjection {
  double at_s = 0.0;
  int joint = 0;
  std::uint16_t emcy_error_code = 0x5530;  // "hardware: power stage"
};

struct SimProgress {
  std::int64_t tick = 0;
  double sim_time_s = 0.0;
  double duration_s = 0.0;
  double wall_time_s = 0.0;
};

struct SimRunOptions {
  // Simulated seconds to run. <= 0: open-ended, until *stop is set (stop is then required).
  double duration_s = 5.0;
  // Plan time 0 (the utterance's epoch) is this far into the run, so the drives have booted and
  // enabled before the reference starts.
  double epoch_s = 0.5;
  double frame_lead_s = 0.1;  // frames are delivered this long before their plan time
  std::string trace_path;     // empty: no trace
  std::vector<DriveFaultInjection> faults;
  std::function<void(const SimProgress&)> progress;  // called every progress_interval_s of sim time
  double progress_interval_s = 1.0;
  // Paced to the wall clock: tick k starts no earlier than k control periods after the run
  // started (CLOCK_MONOTONIC, clock_nanosleep TIMER_ABSTIME), so the plant runs in real time for
  // a target binary or an operator watching it. Pacing changes when ticks run, never what they
  // compute: the trace is the same as unpaced. A tick that starts more than a period late is
  // counted (SimRunResult::late_ticks), never skipped.
  bool realtime = false;
  // Checked before every tick (acquire); once true the run ends there. May be set from any
  // thread or from the progress callback.
  const std::atomic<bool>* stop = nullptr;
};

struct SimRunResult {
  std::int64_t ticks = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;  // sim time / wall time
  std::int64_t trace_rows = 0;
  std::int64_t stop_clamps = 0;  // servo periods in which a joint hit its rigid end stop
  hal::DriveReturn last_drive_return = hal::DriveReturn::kOk;
  double max_joint_limit_excess_rad = 0.0;  // largest excursion past a URDF limit (0: never)
  bool stopped = false;                     // ended by SimRunOptions::stop
  std::int64_t late_ticks = 0;  // realtime: ticks that started more than one period late
};

class SimHarness {
 public:
  // Loads the hardware file, model and plant. Throws (config/model/plant errors) with messages;
  // SimConfigError for drives.command_latency_sync_periods = 0 with kCia402 (a synchronous RPDO
  // takes at least one SYNC).
  explicit SimHarness(const SimSetup& setup);
  ~SimHarness();

  const model::RobotModel& model() const { return model_; }
  const config::HardwareConfig& hardware() const { return hw_; }
  const SimSetup& setup() const { return setup_; }
  // The drives the controller must be built on (valid for the harness's lifetime).
  hal::JointDrives& drives();
  SimRig& rig() { return *rig_; }
  // The initial pose: the sim config's initial_pose_rad over the hardware file's rest pose.
  const std::vector<double>& initialPose() const { return q_initial_; }
  std::int64_t controlPeriod_ns() const { return rig_->controlPeriod_ns(); }

  // Resets the plant and drives to the initial pose at t = 0 and runs. One run per harness
  // for the CiA 402 backend (its masters boot once); call run() again only with kDirect.
  // Throws std::invalid_argument for an open-ended run without a stop flag.
  SimRunResult run(SimController& controller, FrameSource& frames, const SimRunOptions& options);

 private:
  void injectFault(const DriveFaultInjection& f);

  SimSetup setup_;
  config::HardwareConfig hw_;
  model::RobotModel model_;
  std::vector<double> q_initial_;
  std::unique_ptr<SimRig> rig_;
  std::unique_ptr<cia402::EmulatedRobot> robot_;
  std::unique_ptr<DriveCoupling> coupling_;
  std::unique_ptr<cia402::Cia402Drives> cia402_drives_;
  std::unique_ptr<DirectDrives> direct_drives_;
  bool ran_ = false;
};

}  // namespace coverbal::sim

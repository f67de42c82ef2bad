// coverbal-target --sim: the RT loop against the Simbody plant in real time. The harness
// (sim/harness) owns the loop: it paces each control tick to the wall clock, ticks the controller,
// steps the emulated CiA 402 drives and the plant; frames and commands arrive from the DDS bridge
// through the controller's handoffs (the harness's own frame source is empty).
// Time bases: the controller runs on CLOCK_REALTIME (utterance epochs come from the host), the
// harness's drives and plant on sim time; sim time 0 is the CLOCK_REALTIME instant the run
// started, and the drives see the controller's time minus that offset.
// Built only with the sim (COVERBAL_BUILD_SIM=ON).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "hal/drives/joint_drives.hpp"
#include "target/rt/controller.hpp"

namespace coverbal::target {

class SimRunner {
 public:
  // Loads the plant from the same URDF and hardware file (throws with a message).
  SimRunner(const std::string& urdf_path, const std::string& hardware_path);
  ~SimRunner();
  SimRunner(const SimRunner&) = delete;
  SimRunner& operator=(const SimRunner&) = delete;

  // What the controller must be built on: the harness's drives, in the controller's time base.
  hal::JointDrives& drives();
  // Starts the paced, open-ended run on its own thread, ticking `controller`.
  void start(Controller& controller);
  // Asks the sim thread for a quick stop of every drive; true once every emulated drive has left
  // "operation enabled" (poll it).
  void requestQuickStop();
  bool drivesStopped() const;
  // Ends the run and joins the thread.
  void stop();
  std::uint64_t lateTicks() const { return late_ticks_.load(); }
  std::string describe() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<std::uint64_t> late_ticks_{0};
};

}  // namespace coverbal::target

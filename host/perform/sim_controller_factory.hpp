// Which control loop a perform run drives the simulated robot with, and how the run talks to it
// beyond frames (the END command) and reads its counters.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/harness/sim_harness.hpp"

namespace coverbal::perform {

enum class ControllerKind {
  kTarget,   // the target's real controller (target::Controller through TargetSimController)
  kStandIn,  // sim/controllers' stand-in DLS loop (for comparison)
};

struct SimControllerHandle {
  std::unique_ptr<sim::SimController> controller;
  // "name=value" lines of the controller's counters after a run (empty if it has none).
  std::function<std::vector<std::string>()> counters;
};

// Throws what the controller's constructor throws (std::invalid_argument for a bad epoch).
SimControllerHandle makeSimController(ControllerKind kind, sim::SimHarness& harness, double epoch_s,
                                      std::uint64_t utterance_id);

}  // namespace coverbal::perform

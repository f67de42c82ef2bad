#include "host/perform/sim_controller_factory.hpp"

#include <stdexcept>

#include "sim/controllers/stand_in_controller.hpp"
#if __has_include("sim/controllers/target_sim_controller.hpp")
#include "sim/controllers/target_sim_controller.hpp"
#define COVERBAL_PERFORM_HAVE_TARGET_SIM 1
#endif

namespace coverbal::perform {

SimControllerHandle makeSimController(ControllerKind kind, sim::SimHarness& harness, double epoch_s,
                                      std::uint64_t utterance_id) {
  SimControllerHandle h;
  if (kind == ControllerKind::kStandIn) {
    h.controller = std::make_unique<sim::StandInController>(
        harness.model(), harness.hardware(), harness.drives(), harness.initialPose(), epoch_s);
    return h;
  }
#ifdef COVERBAL_PERFORM_HAVE_TARGET_SIM
  auto c = std::make_unique<sim::TargetSimController>(harness.model(), harness.hardware(),
                                                      harness.drives(), epoch_s, utterance_id);
  sim::TargetSimController* raw = c.get();
  h.end_of_stream = [raw, utterance_id] {
    msgs::UtteranceCommand end{};
    end.kind = msgs::CommandKind::kEnd;
    end.utterance_id = utterance_id;
    raw->sendCommand(end);
  };
  h.controller = std::move(c);
  return h;
#else
  (void)utterance_id;
  throw std::invalid_argument(
      "this build has no TargetSimController (sim/controllers/target_sim_controller.hpp); use "
      "--controller stand-in");
#endif
}

}  // namespace coverbal::perform

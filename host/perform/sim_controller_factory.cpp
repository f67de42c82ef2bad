#include "host/perform/sim_controller_factory.hpp"

#include <stdexcept>

#include "host/perform/perform_engine.hpp"
#include "sim/controllers/stand_in_controller.hpp"
#include "sim/controllers/target_sim_controller.hpp"

namespace coverbal::perform {

SimControllerHandle makeSimController(ControllerKind kind, sim::SimHarness& harness, double epoch_s,
                                      std::uint64_t utterance_id) {
  SimControllerHandle h;
  if (kind == ControllerKind::kStandIn) {
    h.controller = std::make_unique<sim::StandInController>(
        harness.model(), harness.hardware(), harness.drives(), harness.initialPose(), epoch_s);
    return h;
  }
  // START(utterance, epoch) is sent by the constructor; END by the harness when the frame
  // source is exhausted (SimController::endOfStream).
  auto c = std::make_unique<sim::TargetSimController>(harness.model(), harness.hardware(),
                                                      harness.drives(), epoch_s, utterance_id);
  const sim::TargetSimController* raw = c.get();
  h.counters = [raw] {
    const target::ControllerCounters& k = raw->controller().counters();
    std::vector<std::string> out;
    appendNameValues(out, {{"ticks", k.ticks}, {"frames_accepted", k.frames_accepted}});
    for (std::size_t c = 1; c < k.frames_rejected.size(); ++c)  // by reason; 0 is kOk
      if (k.frames_rejected[c])
        appendNameValues(out, {{std::string("frames_rejected_") +
                                    target::toString(static_cast<target::FrameCheck>(c)),
                                k.frames_rejected[c]}});
    appendNameValues(out, {{"frames_dropped_queue_full", k.frames_dropped_queue_full},
                           {"starts", k.starts},
                           {"ends", k.ends},
                           {"stops", k.stops},
                           {"stream_timeouts", k.stream_timeouts},
                           {"drive_faults", k.drive_faults},
                           {"limited_ticks", k.limited_ticks},
                           {"ik_invalid", k.ik_invalid},
                           {"ik_collision_ticks", k.ik_collision_ticks}});
    return out;
  };
  h.controller = std::move(c);
  return h;
}

}  // namespace coverbal::perform

#include "host/perform/sim_controller_factory.hpp"

#include <stdexcept>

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
    auto add = [&](const char* name, std::uint64_t v) {
      out.push_back(std::string(name) + "=" + std::to_string(v));
    };
    add("ticks", k.ticks);
    add("frames_accepted", k.frames_accepted);
    for (std::size_t c = 1; c < k.frames_rejected.size(); ++c)  // by reason; 0 is kOk
      if (k.frames_rejected[c])
        add((std::string("frames_rejected_") + target::toString(static_cast<target::FrameCheck>(c)))
                .c_str(),
            k.frames_rejected[c]);
    add("frames_dropped_queue_full", k.frames_dropped_queue_full);
    add("starts", k.starts);
    add("ends", k.ends);
    add("stops", k.stops);
    add("stream_timeouts", k.stream_timeouts);
    add("drive_faults", k.drive_faults);
    add("limited_ticks", k.limited_ticks);
    add("ik_invalid", k.ik_invalid);
    add("ik_collision_ticks", k.ik_collision_ticks);
    return out;
  };
  h.controller = std::move(c);
  return h;
}

}  // namespace coverbal::perform

#include "host/study/dds_performer.hpp"

#include <atomic>
#include <optional>

#include "host/study/performed_utterance.hpp"
#include "shared/msgs/participant.hpp"

namespace coverbal::study {

namespace {

class DdsPerformer final : public Performer {
 public:
  DdsPerformer(std::string out_parent, const perform::TargetOptions& target,
               const scheduler::ForwardModelConfig& forward)
      : out_parent_(std::move(out_parent)), target_(target), forward_(forward) {}

  std::string name() const override {
    const std::string partition =
        target_.robot.empty() ? msgs::DdsSettings::fromEnvironment().partition : target_.robot;
    return "coverbal-target '" + partition + "' over DDS";
  }

  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    return performInFolder(
        out_parent_, ++count_, req, [&](const perform::PerformOptions& given, PerformResult& out) {
          perform::PerformOptions o = given;
          o.planner.forward = forward_;
          const perform::TargetRunResult t =
              perform::performOnTarget(o, target_, forwardProgress(req), &abort);
          // Aborted: measured up to the STOP (before START: nothing ran).
          std::optional<double> stopped_at_s;
          if (t.aborted) stopped_at_s = t.moved ? t.stopped_at_s : 0.0;
          takeMeasurements(t.result, out, stopped_at_s);
          if (!t.aborted) {
            out.message = "performed on " + t.result.robot + "; output in " + o.out_dir;
            return;
          }
          out.robot_events.push_back("abort: " + t.stop_outcome);
          out.message = t.stop_outcome;
          // Not confirmed holding after the STOP: the experimenter must look at the robot.
          out.status =
              t.moved && !t.held ? PerformResult::Status::kFailed : PerformResult::Status::kAborted;
        });
  }

 private:
  std::string out_parent_;
  perform::TargetOptions target_;
  scheduler::ForwardModelConfig forward_;
  int count_ = 0;
};

}  // namespace

std::unique_ptr<Performer> makeDdsPerformer(const std::string& out_parent,
                                            const perform::TargetOptions& target,
                                            const scheduler::ForwardModelConfig& forward) {
  return std::make_unique<DdsPerformer>(out_parent, target, forward);
}

}  // namespace coverbal::study

#include "host/study/dds_performer.hpp"

#include <atomic>
#include <exception>
#include <optional>

#include "host/study/performed_utterance.hpp"
#include "shared/msgs/participant.hpp"

namespace coverbal::study {

namespace {

class DdsPerformer final : public Performer {
 public:
  DdsPerformer(std::string out_parent, const perform::TargetOptions& target)
      : out_parent_(std::move(out_parent)), target_(target) {}

  std::string name() const override {
    const std::string partition =
        target_.robot.empty() ? msgs::DdsSettings::fromEnvironment().partition : target_.robot;
    return "coverbal-target '" + partition + "' over DDS";
  }

  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    PerformResult out;
    out.sync_source = "measured";
    try {
      const perform::PerformOptions o = prepareUtteranceFolder(out_parent_, ++count_, req);
      out.output_dir = o.out_dir;
      const perform::TargetRunResult t =
          perform::performOnTarget(o, target_, forwardProgress(req), &abort);
      takeMeasurements(
          t.result, out,
          t.aborted ? std::optional<double>(t.moved ? t.stopped_at_s : 0.0) : std::nullopt);
      if (!t.aborted) {
        out.message = "performed on " + t.result.robot + "; output in " + o.out_dir;
      } else {
        out.robot_events.push_back("abort: " + t.stop_outcome);
        out.message = t.stop_outcome;
        out.status =
            t.moved && !t.held ? PerformResult::Status::kFailed : PerformResult::Status::kAborted;
      }
    } catch (const std::exception& e) {
      out.status = PerformResult::Status::kFailed;
      out.message = e.what();
    }
    return out;
  }

 private:
  std::string out_parent_;
  perform::TargetOptions target_;
  int count_ = 0;
};

}  // namespace

std::unique_ptr<Performer> makeDdsPerformer(const std::string& out_parent,
                                            const perform::TargetOptions& target) {
  return std::make_unique<DdsPerformer>(out_parent, target);
}

}  // namespace coverbal::study

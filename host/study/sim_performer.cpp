#include "host/study/sim_performer.hpp"

#include <atomic>

#include "host/perform/perform_engine.hpp"
#include "host/study/performed_utterance.hpp"

namespace coverbal::study {

namespace {

struct Aborted {};  // thrown out of the engine's progress callback

class SimPerformer final : public Performer {
 public:
  SimPerformer(std::string out_parent, const scheduler::ForwardModelConfig& forward)
      : out_parent_(std::move(out_parent)), forward_(forward) {}

  std::string name() const override { return "simulated robot (coverbal perform)"; }

  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    return performInFolder(
        out_parent_, ++count_, req, [&](const perform::PerformOptions& given, PerformResult& out) {
          perform::PerformOptions o = given;
          o.planner.forward = forward_;
          const perform::ProgressFn show = forwardProgress(req);
          try {
            const perform::PerformResult r =
                perform::perform(o, [&](const perform::PerformProgress& p) {
                  // The simulated robot stops with the simulation: nothing moves outside it.
                  if (abort.load()) throw Aborted{};
                  if (show) show(p);
                });
            takeMeasurements(r, out);
            out.message = "performed on the simulated robot; output in " + o.out_dir;
          } catch (const Aborted&) {
            out.status = PerformResult::Status::kAborted;
            out.message = "simulation stopped";
          }
        });
  }

 private:
  std::string out_parent_;
  scheduler::ForwardModelConfig forward_;
  int count_ = 0;
};

}  // namespace

std::unique_ptr<Performer> makeSimPerformer(const std::string& out_parent,
                                            const scheduler::ForwardModelConfig& forward) {
  return std::make_unique<SimPerformer>(out_parent, forward);
}

}  // namespace coverbal::study

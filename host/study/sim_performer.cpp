#include "host/study/sim_performer.hpp"

#include <atomic>

#include "host/perform/perform_engine.hpp"
#include "host/study/performed_utterance.hpp"

namespace coverbal::study {

namespace {

struct Aborted {};  // thrown out of the engine's progress callback

class SimPerformer final : public Performer {
 public:
  explicit SimPerformer(std::string out_parent) : out_parent_(std::move(out_parent)) {}

  std::string name() const override { return "simulated robot (coverbal perform)"; }

  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    return performInFolder(
        out_parent_, ++count_, req, [&](const perform::PerformOptions& o, PerformResult& out) {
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
  int count_ = 0;
};

}  // namespace

std::unique_ptr<Performer> makeSimPerformer(const std::string& out_parent) {
  return std::make_unique<SimPerformer>(out_parent);
}

}  // namespace coverbal::study

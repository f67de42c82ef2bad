#include "host/study/sim_performer.hpp"

#include <atomic>
#include <exception>
#include <filesystem>
#include <fstream>

#include "host/perform/perform_engine.hpp"
#include "host/study/session_log.hpp"

namespace coverbal::study {

namespace {

struct Aborted {};  // thrown out of the engine's progress callback

class SimPerformer final : public Performer {
 public:
  explicit SimPerformer(std::string out_parent) : out_parent_(std::move(out_parent)) {}

  std::string name() const override { return "simulated robot (coverbal perform)"; }

  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    PerformResult out;
    out.sync_source = "measured";
    try {
      const std::string id = req.utterance != nullptr ? req.utterance->id : "utterance";
      // One folder per performance, named by its UTC start (a resumed session never overwrites).
      std::string stamp = utcNow();
      for (char& c : stamp)
        if (c == ':') c = '-';
      const std::string dir =
          (std::filesystem::path(out_parent_) / (stamp + "-" + std::to_string(++count_) + "-" + id))
              .string();
      std::filesystem::create_directories(dir);
      // The console has applied the session's condition (its own incongruent selection): the
      // engine performs that text as written.
      const std::string file = dir + "/utterance.murml";
      {
        std::ofstream f(file, std::ios::binary);
        f << req.murml;
        if (!f) throw std::runtime_error(file + ": error: cannot write the file");
      }
      perform::PerformOptions o;
      o.murml_path = file;
      o.out_dir = dir;
      o.condition = Condition::kCongruent;
      o.bindings = req.bindings;
      const perform::PerformResult r = perform::perform(o, [&](const perform::PerformProgress&) {
        if (abort.load()) throw Aborted{};
      });
      out.duration_s = r.plan_end_s;
      for (const auto& g : r.gestures) {
        if (g.executed_stroke_onset_s) {
          out.sync.push_back({g.id, (*g.executed_stroke_onset_s - g.affiliate_onset_s) * 1000.0});
        } else {
          out.warnings.push_back("gesture " + g.id + ": no executed stroke onset (" + g.note + ")");
        }
      }
      out.warnings.insert(out.warnings.end(), r.warnings.begin(), r.warnings.end());
      out.message = "performed on the simulated robot; output in " + dir;
    } catch (const Aborted&) {
      out.status = PerformResult::Status::kAborted;
      out.message = "simulation stopped";
    } catch (const std::exception& e) {
      out.status = PerformResult::Status::kFailed;
      out.message = e.what();
    }
    return out;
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

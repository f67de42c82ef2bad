#include "host/study/performer.hpp"

#include <exception>

#include "host/murml/lexicon.hpp"
#include "host/murml/parser.hpp"
#include "host/scheduler/utterance_planner.hpp"
#include "host/speech/speech_source.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::study {

const char* toString(PerformResult::Status s) {
  switch (s) {
    case PerformResult::Status::kDone:
      return "done";
    case PerformResult::Status::kAborted:
      return "aborted";
    case PerformResult::Status::kFailed:
      return "failed";
  }
  return "?";
}

namespace {

class PlanOnlyPerformer final : public Performer {
 public:
  PlanOnlyPerformer(const std::string& urdf, const std::string& hardware)
      : hw_(config::loadHardwareConfig(hardware)),
        robot_(config::loadRobot(urdf, hw_)),
        planner_(robot_, hw_) {}

  std::string name() const override { return "plan only (no robot)"; }

  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    PerformResult out;
    out.sync_source = "planned";
    try {
      const std::string source = req.utterance != nullptr ? req.utterance->file : "utterance";
      murml::ParseResult parsed = murml::parse(req.murml, source);
      if (!parsed.ok()) {
        out.status = PerformResult::Status::kFailed;
        for (const auto& d : parsed.diagnostics)
          if (d.severity == murml::Severity::kError) out.message += d.str() + "; ";
        return out;
      }
      murml::Document doc = std::move(*parsed.document);
      auto diags =
          murml::resolveLexiconFor(doc, req.utterance ? req.utterance->file : source, req.lexicons);
      for (auto& d : murml::bind(doc, req.bindings)) diags.push_back(std::move(d));
      for (const auto& d : diags) {
        if (d.severity == murml::Severity::kError) {
          out.status = PerformResult::Status::kFailed;
          out.message += d.str() + "; ";
        } else {
          out.warnings.push_back(d.str());
        }
      }
      if (out.status == PerformResult::Status::kFailed) return out;
      for (const murml::Utterance& u : doc.utterances) {
        if (abort.load()) {
          out.status = PerformResult::Status::kAborted;
          out.message = "aborted before planning";
          return out;
        }
        const scheduler::PlannedUtterance p = planner_.plan(
            u, speech::speak(scheduler::UtterancePlanner::speechInput(u), req.speech));
        out.duration_s += p.end_s;
        for (const auto& g : p.gestures)
          out.sync.push_back(
              {g.id, (g.phases.stroke_start_s - g.phases.affiliate_onset_s) * 1000.0});
        out.warnings.insert(out.warnings.end(), p.warnings.begin(), p.warnings.end());
        out.message += std::to_string(p.chunks.size()) + " chunks, " +
                       std::to_string(p.gestures.size()) + " gestures, " +
                       std::to_string(p.frames.size()) + " frames planned; ";
      }
      if (abort.load()) {
        out.status = PerformResult::Status::kAborted;
        out.message = "aborted (nothing was moving: plan only)";
      }
    } catch (const std::exception& e) {
      out.status = PerformResult::Status::kFailed;
      out.message = e.what();
    }
    return out;
  }

 private:
  config::HardwareConfig hw_;
  model::RobotModel robot_;
  scheduler::UtterancePlanner planner_;
};

}  // namespace

std::unique_ptr<Performer> makePlanOnlyPerformer(const std::string& urdf_path,
                                                 const std::string& hardware_path) {
  return std::make_unique<PlanOnlyPerformer>(urdf_path, hardware_path);
}

}  // namespace coverbal::study

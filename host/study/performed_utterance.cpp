#include "host/study/performed_utterance.hpp"

#include <algorithm>
#include <filesystem>
#include <exception>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "host/study/session_log.hpp"

namespace coverbal::study {

perform::PerformOptions prepareUtteranceFolder(const std::string& out_parent, int count,
                                               const PerformRequest& req) {
  const std::string id = req.utterance != nullptr ? req.utterance->id : "utterance";
  std::string stamp = utcNow();
  for (char& c : stamp)
    if (c == ':') c = '-';
  const std::string dir =
      (std::filesystem::path(out_parent) / (stamp + "-" + std::to_string(count) + "-" + id))
          .string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/utterance.murml";
  {
    std::ofstream f(file, std::ios::binary);
    f << req.murml;
    if (!f) throw std::runtime_error(file + ": error: cannot write the file");
  }
  perform::PerformOptions o;
  o.murml_path = file;
  o.out_dir = dir;
  o.condition = conditions::Condition::kCongruent;
  o.bindings = req.bindings;
  o.speech = req.speech;
  o.lexicons = req.lexicons;
  return o;
}

PerformResult performInFolder(
    const std::string& out_parent, int count, const PerformRequest& req,
    const std::function<void(const perform::PerformOptions&, PerformResult&)>& body) {
  PerformResult out;
  out.sync_source = "measured";
  try {
    const perform::PerformOptions o = prepareUtteranceFolder(out_parent, count, req);
    out.output_dir = o.out_dir;
    body(o, out);
  } catch (const std::exception& e) {
    out.status = PerformResult::Status::kFailed;
    out.message = e.what();
  }
  return out;
}

void takeMeasurements(const perform::PerformResult& r, PerformResult& out,
                      std::optional<double> stopped_at_s) {
  out.sync_source = "measured";
  out.duration_s = stopped_at_s ? std::clamp(*stopped_at_s, 0.0, r.plan_end_s) : r.plan_end_s;
  for (const auto& g : r.gestures) {
    if (stopped_at_s && g.planned_stroke_onset_s > *stopped_at_s && !g.executed_stroke_onset_s)
      out.warnings.push_back("gesture " + g.id + ": not reached (stopped before its stroke)");
    else if (g.executed_stroke_onset_s)
      out.sync.push_back({g.id, (*g.executed_stroke_onset_s - g.affiliate_onset_s) * 1000.0});
    else if (!g.arms.empty())  // an arm gesture whose stroke onset was missed
      out.sync.push_back({g.id, 0.0, true});
    else
      out.warnings.push_back("gesture " + g.id + ": no executed stroke onset (" + g.note + ")");
  }
  out.warnings.insert(out.warnings.end(), r.warnings.begin(), r.warnings.end());
  out.output_dir = r.out_dir;
  out.robot_events.insert(out.robot_events.end(), r.supervisor_events.begin(),
                          r.supervisor_events.end());
}

perform::ProgressFn forwardProgress(const PerformRequest& req) {
  if (!req.progress) return {};
  auto simulating = std::make_shared<bool>(false);
  return [fn = req.progress, simulating](const perform::PerformProgress& p) {
    if (p.stage == "simulate") {
      if (*simulating) return;
      *simulating = true;
      fn("moving the robot");
    } else if (p.stage == "speech") {
      fn("synthesising speech");
    } else if (p.stage == "plan") {
      fn("scheduling");
    } else {
      fn(p.stage);
    }
  };
}

}  // namespace coverbal::study

#include "host/perform/perform_engine.hpp"

#include "host/murml/lexicon.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "host/conditions/scenario.hpp"
#include "host/murml/parser.hpp"
#include "host/perform/perform_plots.hpp"
#include "host/perform/perform_report.hpp"
#include "host/perform/live_frame_source.hpp"
#include "host/perform/planned_frame_source.hpp"
#include "host/perform/sim_controller_factory.hpp"
#include "host/perform/trace_series.hpp"
#include "host/speech/wav_io.hpp"
#include "shared/config/hardware_config.hpp"
#include "sim/config/sim_config.hpp"
#include "sim/harness/sim_harness.hpp"

namespace coverbal::perform {

namespace fs = std::filesystem;

namespace {

// target::ControllerConfig's default stream timeout (s).
constexpr double kTargetStreamTimeout_s = 0.1;

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PerformError(path + ":0:0: error: cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The scenario to take incongruent variants (and place bindings) from: the given one, else a
// *.scenario.json beside the MURML file that lists it.
std::optional<conditions::Scenario> findScenario(const PerformOptions& o,
                                                 std::string* utterance_id) {
  // Only a scenario given with --scenario can fail: a usage error when it does not list the
  // file, a failed job when it cannot be read.
  try {
    return conditions::scenarioListing(o.murml_path, o.scenario_path, utterance_id);
  } catch (const conditions::ScenarioDoesNotList& e) {
    throw PerformError(e.what(), true);
  } catch (const std::exception& e) {
    throw PerformError(e.what());
  }
}

// What every condition of one utterance is made from, read once when first needed: the MURML
// file's text and the study scenario that lists it (findScenario). The conditions differ only
// in the transform, so one source serves all of them; the reads happen where they did before
// (the same error first for the same bad input).
class UtteranceSource {
 public:
  explicit UtteranceSource(const PerformOptions& o) : o_(o) {}
  const std::string& text() {
    if (!text_) text_ = readText(o_.murml_path);
    return *text_;
  }
  // The scenario listing the file (nullopt: none); *utterance_id its id there.
  const std::optional<conditions::Scenario>& scenario(std::string* utterance_id = nullptr) {
    if (!looked_up_) {
      scenario_ = findScenario(o_, &utterance_id_);
      looked_up_ = true;
    }
    if (utterance_id) *utterance_id = utterance_id_;
    return scenario_;
  }

 private:
  const PerformOptions& o_;
  std::optional<std::string> text_;
  bool looked_up_ = false;
  std::optional<conditions::Scenario> scenario_;
  std::string utterance_id_;
};

// conditionedMurml() for `condition`, from a source read once.
std::string conditionedMurml(const PerformOptions& o, conditions::Condition condition,
                             UtteranceSource& source);

std::string effectorsText(unsigned e) {
  std::string arms = (e & scheduler::kLeftArm) && (e & scheduler::kRightArm) ? "both arms"
                     : (e & scheduler::kLeftArm)                             ? "left arm"
                     : (e & scheduler::kRightArm)                            ? "right arm"
                                                                             : "";
  if (e & scheduler::kHead) arms += arms.empty() ? "head" : " + head";
  return arms.empty() ? "none" : arms;
}

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

std::string defaultOutDir(const std::string& parent, const std::string& murml_path) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  const std::string base =
      (fs::path(parent) / (std::string(stamp) + "-" + fs::path(murml_path).stem().string()))
          .string();
  std::string dir = base;
  for (int n = 2; fs::exists(dir); ++n) dir = base + "-" + std::to_string(n);
  return dir;
}

std::string conditionedMurml(const PerformOptions& o) {
  UtteranceSource source(o);
  return conditionedMurml(o, o.condition, source);
}

namespace {

std::string conditionedMurml(const PerformOptions& o, conditions::Condition condition,
                             UtteranceSource& source) {
  const std::string& text = source.text();
  switch (condition) {
    case conditions::Condition::kCongruent:
      return text;
    case conditions::Condition::kUnimodal: {
      conditions::ConditionPlan plan;
      plan.condition = conditions::Condition::kUnimodal;
      try {
        return conditions::applyToMurml(text, plan, o.murml_path);
      } catch (const std::exception&) {
        return text;  // not XML: the parser reports where
      }
    }
    case conditions::Condition::kIncongruent: {
      std::string utterance_id;
      const auto& s = source.scenario(&utterance_id);
      if (!s)
        throw PerformError(
            "--condition incongruent needs the study scenario that names each gesture's "
            "non-matching variant: give --scenario FILE.scenario.json (none beside " +
                o.murml_path + " lists it)",
            true);
      const conditions::ConditionPlan plan =
          conditions::planCondition(*s, conditions::Condition::kIncongruent);
      return conditions::applyToMurml(text, plan, utterance_id);
    }
  }
  return text;
}

// The utterance as the options' condition performs it: parsed after the condition's transform,
// placeholders bound (the study's places where a scenario lists the file). Parser and binding
// warnings go to `warnings` (may be null). Throws PerformError.
murml::Utterance conditionedUtterance(const PerformOptions& o, conditions::Condition condition,
                                      UtteranceSource& source,
                                      const scheduler::UtterancePlanner& planner,
                                      std::vector<std::string>* warnings,
                                      std::string* bml_block = nullptr) {
  auto warn = [&](std::string w) {
    if (warnings) warnings->push_back(std::move(w));
  };
  murml::ParseResult parsed = murml::parse(conditionedMurml(o, condition, source), o.murml_path);
  std::string diagnostics;
  for (const auto& d : parsed.diagnostics) {
    if (d.severity == murml::Severity::kError)
      diagnostics += (diagnostics.empty() ? "" : "\n") + d.str();
    else
      warn(d.str());
  }
  if (!parsed.ok()) throw PerformError(diagnostics);
  murml::Document doc = std::move(*parsed.document);
  if (bml_block && doc.dialect == murml::Dialect::kBml) *bml_block = doc.bml_id;
  {
    std::string errors;
    for (const auto& d : murml::resolveLexiconFor(doc, o.murml_path, o.lexicons)) {
      if (d.severity == murml::Severity::kError)
        errors += (errors.empty() ? "" : "\n") + d.str();
      else
        warn(d.str());
    }
    if (!errors.empty()) throw PerformError(errors);
  }
  {
    std::map<std::string, std::string> bindings = o.bindings;
    if (const auto& s = source.scenario())  // the study's places
      for (const auto& place : s->places)
        if (!bindings.count(place.name))
          bindings[place.name] =
              murml::format(murml::ValueData(planner.taskSpace().locationOfPoint_W(place.p_W_m)));
    std::string errors;
    for (const auto& d : murml::bind(doc, bindings)) {
      if (d.severity == murml::Severity::kError)
        errors += (errors.empty() ? "" : "\n") + d.str();
      else
        warn(d.str());
    }
    if (!errors.empty()) throw PerformError(errors);
  }
  if (doc.utterances.empty())
    throw PerformError(o.murml_path + ": error: the file holds no utterance");
  if (o.utterance >= doc.utterances.size())
    throw PerformError(o.murml_path + ": error: utterance " + std::to_string(o.utterance + 1) +
                           " requested; the file holds " + std::to_string(doc.utterances.size()),
                       true);
  return std::move(doc.utterances[o.utterance]);
}

// The pauses every study condition of this utterance speaks (PerformOptions::
// same_speech_across_conditions): per intonation phrase the longest any condition's own plan
// inserts (congruent, and incongruent where a scenario names its variants; unimodal inserts
// none). Empty where there is nothing to share.
std::vector<double> sharedPhrasePauses(const PerformOptions& o, UtteranceSource& source,
                                       const scheduler::UtterancePlanner& planner,
                                       const murml::Utterance& u, const speech::Utterance& audio) {
  if (!o.same_speech_across_conditions) return {};
  const bool has_scenario = source.scenario().has_value();
  std::vector<conditions::Condition> gesture_conditions = {conditions::Condition::kCongruent};
  if (has_scenario) gesture_conditions.push_back(conditions::Condition::kIncongruent);
  if (!has_scenario && o.condition == conditions::Condition::kCongruent) return {};
  std::vector<double> shared;
  for (const conditions::Condition c : gesture_conditions) {
    const scheduler::PlannedUtterance p = planner.plan(
        c == o.condition ? u : conditionedUtterance(o, c, source, planner, nullptr), audio);
    if (shared.size() < p.phrase_pauses_s.size()) shared.resize(p.phrase_pauses_s.size(), 0.0);
    for (std::size_t k = 0; k < p.phrase_pauses_s.size(); ++k)
      shared[k] = std::max(shared[k], p.phrase_pauses_s[k]);
  }
  return shared;
}

}  // namespace

PreparedUtterance prepareUtterance(const PerformOptions& o, const ProgressFn& progress) {
  return prepareUtterance(o, PreparedUtterance{}, progress);
}

PreparedUtterance prepareUtterance(const PerformOptions& o, PreparedUtterance reuse,
                                   const ProgressFn& progress) {
  auto report = [&](const char* stage) {
    if (progress) progress({stage, 0.0, 0.0});
  };
  PreparedUtterance out;
  const std::string urdf_path = o.urdf_path.empty() ? config::referenceUrdfPath() : o.urdf_path;
  const std::string hardware_path =
      o.hardware_path.empty() ? config::referenceHardwarePath() : o.hardware_path;
  if (reuse.robot && reuse.planner && reuse.urdf_path == urdf_path &&
      reuse.hardware_path == hardware_path) {
    out.urdf_path = std::move(reuse.urdf_path);
    out.hardware_path = std::move(reuse.hardware_path);
    out.hw = std::move(reuse.hw);
    out.robot = std::move(reuse.robot);
    out.planner = std::move(reuse.planner);
  }
  scheduler::PlannerConfig pc = o.planner;
  pc.sampling.utterance_id = 1;
  if (!out.planner) {
    out.urdf_path = urdf_path;
    out.hardware_path = hardware_path;
    out.hw = config::loadHardwareConfig(out.hardware_path);
    out.robot = std::make_unique<model::RobotModel>(config::loadRobot(out.urdf_path, out.hw));
    out.planner = std::make_unique<scheduler::UtterancePlanner>(*out.robot, out.hw, pc);
  }
  // The body's own warnings (collision geometry approximated, none at all) belong to every run
  // on it: its summary says what the self-collision avoidance was made from.
  out.warnings.insert(out.warnings.end(), out.robot->warnings().begin(),
                      out.robot->warnings().end());
  // 1. MURML, after the condition's transform; placeholders bound.
  UtteranceSource source(o);
  const murml::Utterance u =
      conditionedUtterance(o, o.condition, source, *out.planner, &out.warnings, &out.bml_block);
  out.utterance = u;

  // 2. Speech and plan.
  report("speech");
  const speech::SpeechInput input = scheduler::UtterancePlanner::speechInput(u);
  for (const auto& item : input.items)
    if (item.kind == speech::SpeechItem::Kind::kText) {
      std::string t = item.text;
      const auto b = t.find_first_not_of(" \t\n\r"), e = t.find_last_not_of(" \t\n\r");
      if (b == std::string::npos) continue;
      out.text += (out.text.empty() ? "" : " ") + t.substr(b, e - b + 1);
    }
  speech::Utterance audio = speech::speak(input, o.speech, {}, &out.voice);
  report("plan");
  out.plan = out.planner->plan(u, audio, sharedPhrasePauses(o, source, *out.planner, u, audio));
  out.warnings.insert(out.warnings.end(), out.plan.warnings.begin(), out.plan.warnings.end());
  out.command_lead_s =
      pc.use_forward_model ? out.planner->forwardModel().config().servo_lag_s : 0.0;
  return out;
}

// Each keyframed head's turning keys (HeadKeyOutcome) against the plant's head joints.
void measureHeadKeys(const scheduler::PlannedUtterance& p, const std::vector<double>& t_plan,
                     const TraceSeries& ts, const model::HeadChain& head, PerformResult& r) {
  constexpr double kTurn_rad = 0.5 * std::numbers::pi / 180.0;
  const double lead = r.command_lead_s;
  for (GestureOutcome& out : r.gestures) {
    std::vector<const motor::HeadKey*> keys;
    for (const motor::HeadKey& k : p.motion.headKeys())
      if (k.gesture == out.id) keys.push_back(&k);
    for (std::size_t i = 1; i + 1 < keys.size(); ++i)
      for (int j = 0; j < model::kHeadDof; ++j) {
        const double q = keys[i]->q[j], a = keys[i - 1]->q[j], b = keys[i + 1]->q[j];
        const double sign = q > a + kTurn_rad && q > b + kTurn_rad   ? 1.0
                            : q < a - kTurn_rad && q < b - kTurn_rad ? -1.0
                                                                     : 0.0;
        const std::string& name = head.joint_names[static_cast<std::size_t>(j)];
        const auto series = ts.q_act.find(name);
        if (sign == 0.0 || series == ts.q_act.end()) continue;
        HeadKeyOutcome h;
        h.key = keys[i]->index + 1;
        h.joint = name;
        h.planned_t_s = keys[i]->t_s + lead;
        h.planned_rad = q;
        const double from = 0.5 * (keys[i - 1]->t_s + keys[i]->t_s) + lead;
        const double to = keys[i + 1]->t_s + lead;
        for (std::size_t row = 0; row < t_plan.size() && row < series->second.size(); ++row) {
          const double v = series->second[row];
          if (t_plan[row] < from || t_plan[row] > to || !std::isfinite(v)) continue;
          if (!h.executed_t_s || sign * v > sign * h.executed_rad) {
            h.executed_t_s = t_plan[row];
            h.executed_rad = v;
          }
        }
        out.head_keys.push_back(h);
      }
  }
}

namespace {
// A gesture's figure over its arms is the latest (largest) arm's: `latest` takes v if it is
// later than what it holds.
void keepLatest(std::optional<double>& latest, const std::optional<double>& v) {
  if (v && (!latest || *v > *latest)) latest = v;
}
}  // namespace

std::vector<std::string> adaptationLines(const scheduler::PlannedUtterance& p) {
  std::vector<std::string> out;
  for (const auto& a : p.timing.adaptations)
    out.push_back("chunk " + std::to_string(a.chunk) + " " + toString(a.kind) + " " +
                  fmt("%.3f s", a.amount_s) + ": " + a.reason);
  return out;
}

void measureMotion(const scheduler::PlannedUtterance& p, const std::vector<double>& t_plan,
                   const std::array<std::vector<Eigen::Vector3d>, 2>& p_act_W,
                   const StrokeOnsetCriterion& criterion, PerformResult& r,
                   const scheduler::RuntimeScheduler* commanded) {
  const double lead = r.command_lead_s;
  // The plan in executed time (the motor plan at t − command lead) at every sample; NaN where
  // it does not command the arm.
  std::array<std::vector<Eigen::Vector3d>, 2> p_plan_W;
  {
    const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::nan(""));
    for (auto& v : p_plan_W) v.assign(t_plan.size(), nan);
    motor::PlanSample ps;
    for (std::size_t i = 0; i < t_plan.size(); ++i) {
      for (std::size_t s = 0; s < 2; ++s) {
        // What the arm was commanded at t − lead: the plan there, or what the run-time
        // scheduler made of it.
        const double tc = t_plan[i] - lead;
        if (commanded) {
          if (auto p_W = commanded->commandedWrist(static_cast<int>(s), tc)) p_plan_W[s][i] = *p_W;
          continue;
        }
        if (tc < p.motion.startTime() || tc > p.motion.endTime()) continue;
        p.motion.evaluate(tc, ps, false);
        if (ps.arm[s].active) p_plan_W[s][i] = ps.arm[s].p_WH;
      }
    }
  }
  for (const auto& g : p.gestures) {
    GestureOutcome out;
    out.id = g.id;
    out.effectors = effectorsText(g.form.effectors);
    out.affiliate_onset_s = g.onset_goal == scheduler::OnsetGoal::kNone
                                ? g.phases.stroke_start_s
                                : g.phases.affiliate_onset_s;
    out.onset_goal = scheduler::toString(g.onset_goal);
    out.planned_stroke_onset_s = g.phases.stroke_start_s;
    out.preparation_start_s = g.phases.preparation_start_s;
    out.stroke_end_s = g.phases.stroke_end_s;
    out.hold_end_s = g.phases.hold_end_s;
    out.retraction_end_s = g.phases.retraction_end_s;
    out.retracts = g.phases.retracts;
    out.arrives_at_rest = g.arrives_at_rest;
    // The planned stroke start: where the motor program's stroke begins (the preparation's
    // arrival, g.arrival_s after the onset in command time).
    motor::PlanSample at_stroke, at_stroke_end;
    p.motion.evaluate(g.phases.stroke_start_s - g.command_lead_s + g.arrival_s, at_stroke);
    // The motor program's stroke in executed time: [stroke_start, stroke_end] + arrival.
    const double stroke_from_s = g.phases.stroke_start_s + g.arrival_s;
    const double stroke_to_s = g.phases.stroke_end_s + g.arrival_s;
    p.motion.evaluate(stroke_to_s - g.command_lead_s, at_stroke_end);
    bool missed = false;
    for (int s = 0; s < 2; ++s) {
      const unsigned bit = s == 0 ? scheduler::kLeftArm : scheduler::kRightArm;
      if (!(g.form.effectors & bit)) continue;
      const auto su = static_cast<std::size_t>(s);
      ArmOnset a;
      a.side = s;
      a.p_star_W = at_stroke.arm[su].p_WH;
      a.measured = measureStrokeOnset(t_plan, p_act_W[su], a.p_star_W, g.phases.preparation_start_s,
                                      g.phases.stroke_start_s, criterion);
      a.path_lag_s = velocityAlignmentLag(
          t_plan, p_act_W[su], p_plan_W[su], g.phases.preparation_start_s,
          std::min(g.phases.stroke_start_s + 0.1,
                   std::max(g.phases.hold_end_s, g.phases.stroke_start_s + 0.02)));
      keepLatest(out.path_lag_s, a.path_lag_s);
      a.stroke = measureStrokeFidelity(t_plan, p_act_W[su], p_plan_W[su],
                                       at_stroke_end.arm[su].p_WH, stroke_from_s, stroke_to_s,
                                       a.measured.onset_s.value_or(stroke_from_s), criterion);
      out.stroke_rms_m = std::max(out.stroke_rms_m, a.stroke.rms_m);
      out.stroke_max_m = std::max(out.stroke_max_m, a.stroke.max_m);
      if (a.stroke.endMissed()) out.stroke_end_missed = true;
      if (const auto e = a.stroke.endErrorS();
          e && (!out.stroke_end_error_s || std::abs(*e) > std::abs(*out.stroke_end_error_s)))
        out.stroke_end_error_s = e;
      keepLatest(out.executed_stroke_end_s, a.stroke.executed_end_s);
      keepLatest(out.stroke_path_lag_s, a.stroke.path_lag_s);
      if (!a.measured.onset_s) missed = true;
      keepLatest(out.executed_stroke_onset_s, a.measured.onset_s);
      out.arms.push_back(a);
    }
    // "MISSED: the left wrist never came within 10 mm of its stroke start by …".
    auto missedNote = [&](const char* what, int side, const char* where, double by_s,
                          double closest_m, double closest_at_s) {
      out.note += std::string(out.note.empty() ? "" : "; ") + what + ": the " +
                  (side == 0 ? "left" : "right") + " wrist never came within " +
                  fmt("%.0f mm", criterion.radius_m * 1000.0) + " of its " + where + " by " +
                  fmt("%.3f s", by_s + criterion.window_after_s) +
                  fmt(" (closest %.1f mm at %.3f s)", closest_m * 1000.0, closest_at_s);
    };
    if (out.arms.empty()) {
      out.note = "moves no arm: no wrist stroke onset";
    } else if (missed) {
      out.executed_stroke_onset_s.reset();
      for (const auto& a : out.arms)
        if (!a.measured.onset_s)
          missedNote("MISSED", a.side, "stroke start", g.phases.stroke_start_s,
                     a.measured.closest_m, a.measured.closest_at_s);
    } else {
      for (const auto& a : out.arms)
        if (a.measured.inside_at_search_start)
          out.note = "a wrist was already within the radius when its preparation began";
    }
    if (out.stroke_end_missed) {
      out.executed_stroke_end_s.reset();
      out.stroke_end_error_s.reset();
      for (const auto& a : out.arms)
        if (a.stroke.endMissed())
          missedNote("STROKE END MISSED", a.side, "stroke end", a.stroke.planned_end_s,
                     a.stroke.end_closest_m, a.stroke.end_closest_at_s);
    }
    r.gestures.push_back(std::move(out));
  }
  // Wrist tracking: actual against the plan in executed time, where the plan commands the arm.
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<std::size_t>(s);
    TrackingError te;
    te.side = s;
    double sum = 0.0;
    for (std::size_t i = 0; i < t_plan.size(); ++i) {
      if (!p_plan_W[su][i].allFinite()) continue;
      const double e = (p_act_W[su][i] - p_plan_W[su][i]).norm();
      sum += e * e;
      ++te.samples;
      if (e > te.max_m) {
        te.max_m = e;
        te.max_at_s = t_plan[i];
      }
    }
    if (te.samples == 0) continue;
    te.rms_m = std::sqrt(sum / static_cast<double>(te.samples));
    r.tracking.push_back(te);
  }
}

void summariseUtterance(const PerformOptions& o, const PreparedUtterance& prepared,
                        PerformResult& r) {
  const scheduler::PlannedUtterance& p = prepared.plan;
  r.murml_path = o.murml_path;
  r.condition = conditions::toString(o.condition);
  r.forward_model = o.planner.use_forward_model;
  r.utterance_text = prepared.text;
  r.voice = prepared.voice;
  r.warnings = prepared.warnings;
  r.adaptations = adaptationLines(p);
  r.audio_s = p.speech.durationMs() / 1000.0;
  r.pause_s = p.timing.total_pause_s;
  {
    bool spoken = false;  // a word has been spoken before this chunk
    for (std::size_t c = 0; c < p.chunks.size() && c < p.timing.chunks.size(); ++c) {
      const double pause = p.timing.chunks[c].pause_before_s;
      if (spoken)
        r.max_pause_after_first_word_s = std::max(r.max_pause_after_first_word_s, pause);
      else
        r.pause_before_first_word_s += pause;
      spoken = spoken || p.chunks[c].word_count > 0;
    }
  }
  r.plan_end_s = p.end_s;
  r.frames = p.frames.size();
  r.chunks = p.chunks.size();
  r.command_lead_s = prepared.command_lead_s;
}

const std::string& outputFile(PerformResult& r, const std::string& role, const std::string& name) {
  return r.files[role] = (fs::path(r.out_dir) / name).string();
}

void makeOutputFolder(const scheduler::PlannedUtterance& p, PerformResult& r) {
  std::error_code ec;
  fs::create_directories(r.out_dir, ec);
  if (ec || !fs::is_directory(r.out_dir))
    throw PerformError(r.out_dir + ": error: cannot create the output folder" +
                       (ec ? " (" + ec.message() + ")" : std::string()));
  speech::writeWav(outputFile(r, "speech", "speech.wav"), p.speech.pcm, p.speech.sample_rate_hz);
  std::ofstream t(outputFile(r, "timeline", "timeline.json"), std::ios::binary);
  t << scheduler::UtterancePlanner::timelineJson(p);
  t.close();
  if (!t) throw PerformError(r.files["timeline"] + ": error: cannot write the file");
}

scheduler::RuntimeConfig runtimeConfig(const PerformOptions& o, double start_s,
                                       double min_frame_lead_s) {
  scheduler::RuntimeConfig rc;
  rc.frame_period_s = 1.0 / o.planner.sampling.rate_hz;
  // The target's Hermite interpolation needs frame i+2 by frame i: two periods, and a margin.
  rc.frame_lead_s = std::max(min_frame_lead_s, 2.0 * rc.frame_period_s + 0.005);
  rc.feedback = o.feedback;
  rc.replan_moves = o.replan_moves;
  rc.replan_preparations = o.replan_preparations;
  rc.onset_radius_m = o.onset.radius_m;
  rc.onset_window_s = o.onset.window_after_s;
  rc.start_s = start_s;
  return rc;
}

void collectRuntime(const scheduler::PlannedUtterance& p, const scheduler::RuntimeScheduler& live,
                    PerformResult& r) {
  r.runtime = true;
  r.feedback = live.config().feedback;
  r.frames = live.framesProduced();
  r.runtime_corrections = live.corrections();
  r.runtime_replanned_moves = live.replannedMoves();
  for (int s = 0; s < 2; ++s) r.arm_lead_s[static_cast<std::size_t>(s)] = live.armLead(s, 1e300);
  for (const auto& l : live.lateness()) r.lateness_s.push_back(l.late_s);
  for (const auto& a : live.adaptations())
    r.adaptations.push_back("chunk " + std::to_string(a.chunk) + " " + toString(a.kind) + " " +
                            fmt("%.3f s", a.amount_s) + ": " + a.reason);
  std::ofstream t(r.files["timeline"], std::ios::binary);
  t << scheduler::UtterancePlanner::timelineJson(p, live.blackboards(), live.adaptations());
  t.close();
  if (!t) throw PerformError(r.files["timeline"] + ": error: cannot write the file");
}

void appendNameValues(std::vector<std::string>& out,
                      std::initializer_list<std::pair<std::string_view, std::uint64_t>> values) {
  for (const auto& [name, value] : values)
    out.push_back(std::string(name) + "=" + std::to_string(value));
}

PerformResult perform(const PerformOptions& o, const ProgressFn& progress) {
  auto report = [&](const char* stage, double t = 0.0, double d = 0.0) {
    if (progress) progress({stage, t, d});
  };
  PerformResult r;
  const PreparedUtterance prepared = prepareUtterance(o, progress);
  const scheduler::PlannedUtterance& p = prepared.plan;
  const std::string& urdf = prepared.urdf_path;
  const std::string& hardware = prepared.hardware_path;
  summariseUtterance(o, prepared, r);

  // 3. Output folder: speech and timeline.
  r.out_dir = o.out_dir;
  makeOutputFolder(p, r);
  auto file = [&](const std::string& role, const std::string& name) {
    return outputFile(r, role, name);
  };

  // 4. The simulated robot: the target's controller, CiA 402 drives on virtual CAN, the plant.
  sim::SimSetup setup;
  setup.urdf_path = urdf;
  setup.hardware_path = hardware;
  setup.config = sim::loadSimConfig(o.sim_config_path.empty() ? sim::defaultSimConfigPath()
                                                              : o.sim_config_path);
  setup.backend = sim::DriveBackend::kCia402;
  sim::SimHarness harness(setup);
  double first_frame_s = 0.0;
  if (!p.frames.empty()) first_frame_s = 1e-9 * static_cast<double>(p.frames.front().plan_time_ns);
  r.epoch_s = std::max(o.epoch_s, o.epoch_s - first_frame_s);
  sim::SimRunOptions run;
  run.epoch_s = r.epoch_s;
  // Frames reach the target ahead of their plan time, as the host's publisher sends them: far
  // enough ahead that the target always holds the frame after the one it interpolates towards
  // (its Hermite tangent there needs that neighbour: without it the target's reference flattens
  // into the frame and jumps when the neighbour arrives), i.e. frame i + 2 by the time of frame
  // i, and so that a stream is never starved longer than the supervisor's stream timeout (100 ms
  // by default), however sparse the sampling strategy makes the frames.
  double max_gap_s = 0.0, max_span2_s = 0.0;
  for (std::size_t i = 1; i < p.frames.size(); ++i) {
    const auto t = [&](std::size_t k) {
      return 1e-9 * static_cast<double>(p.frames[k].plan_time_ns);
    };
    max_gap_s = std::max(max_gap_s, t(i) - t(i - 1));
    if (i + 1 < p.frames.size()) max_span2_s = std::max(max_span2_s, t(i + 1) - t(i - 1));
  }
  run.frame_lead_s =
      std::max({0.1, max_span2_s + 0.005, max_gap_s - kTargetStreamTimeout_s + 0.05});
  r.frame_lead_s = run.frame_lead_s;
  run.duration_s = r.epoch_s + p.end_s + o.settle_s;
  run.trace_path = file("trace", "trace.csv");
  run.progress_interval_s = 0.5;
  run.progress = [&](const sim::SimProgress& sp) {
    report("simulate", sp.sim_time_s, sp.duration_s);
  };
  SimControllerHandle ctl = makeSimController(o.controller, harness, r.epoch_s, 1);
  sim::SimController* controller = ctl.controller.get();
  r.controller = controller->describe();
  // The frames: produced at run time from the measured plant (default), or the batch plan's.
  std::optional<scheduler::RuntimeScheduler> live;
  std::unique_ptr<sim::FrameSource> frames;
  const std::string what = o.murml_path + " (utterance " + std::to_string(o.utterance + 1) + ")";
  if (o.runtime) {
    scheduler::RuntimeConfig rc = runtimeConfig(o, -r.epoch_s, 0.0);
    rc.control_period_s = 1.0 / prepared.hw.control_rate_hz;
    rc.end_s = run.duration_s - r.epoch_s;  // the sim's last tick, plan time
    live.emplace(p, prepared.planner->forwardModel().config(), rc,
                 &prepared.planner->motorPlanner());
    run.frame_lead_s = rc.frame_lead_s;
    r.frame_lead_s = rc.frame_lead_s;
    frames = std::make_unique<LiveFrameSource>(
        *live, r.epoch_s,
        "run-time frames of " + what + (o.feedback ? ", feedback on" : ", feedback off"));
  } else {
    frames = std::make_unique<PlannedFrameSource>(
        p.frames, "planned frames of " + what + ", " + std::to_string(p.frames.size()) + " frames");
  }
  report("simulate", 0.0, run.duration_s);
  const sim::SimRunResult sr = harness.run(*controller, *frames, run);
  if (live) collectRuntime(p, *live, r);
  r.sim_s = sr.sim_time_s;
  r.trace_rows = static_cast<std::size_t>(sr.trace_rows);
  r.end_stop_clamps = sr.stop_clamps;
  r.max_joint_limit_excess_rad = sr.max_joint_limit_excess_rad;
  r.last_drive_return = static_cast<int>(sr.last_drive_return);
  if (ctl.counters) r.controller_counters = ctl.counters();

  // 5. Measure, from the trace.
  report("measure");
  // The hands' preset steps are slewed by the limiter by design: not counted as limits.
  std::vector<std::string> hands;
  for (const model::Side s : {model::Side::kLeft, model::Side::kRight})
    if (const int j = prepared.robot->handJoint(s); j >= 0)
      hands.push_back(prepared.robot->joints()[static_cast<std::size_t>(j)].name);
  const model::HeadChain& head = prepared.robot->head();
  const TraceSeries ts = readTraceSeries(run.trace_path, 1e-6, hands,
                                         {head.joint_names.begin(), head.joint_names.end()});
  r.limited_ticks = ts.limited_ticks;
  r.limit_episodes = ts.limit_episodes.size();
  {
    const LimitEpisode* worst = nullptr;
    for (const auto& e : ts.limit_episodes)
      if (!worst || e.max_difference_rad > worst->max_difference_rad) worst = &e;
    if (worst)
      r.worst_limit = worst->joint + fmt(" cut by %.4f rad", worst->max_difference_rad) +
                      fmt(" at %.3f s (plan time)", worst->t_begin_s - r.epoch_s);
  }
  for (const auto& e : ts.supervisor_events)
    r.supervisor_events.push_back(fmt("%.3f s: ", e.t_s - r.epoch_s) +
                                  (e.from.empty() ? std::string("(start)") : e.from) + " -> " +
                                  e.to);
  // Plan time of each row's actual sample.
  std::vector<double> t_plan(ts.t_s.size());
  for (std::size_t i = 0; i < t_plan.size(); ++i) t_plan[i] = ts.actualTime(i) - r.epoch_s;
  measureMotion(p, t_plan, ts.p_act_W, o.onset, r, live ? &*live : nullptr);
  measureHeadKeys(p, t_plan, ts, head, r);
  if (!prepared.bml_block.empty()) {
    r.bml_feedback =
        plannedBmlSyncPoints(prepared.bml_block, prepared.utterance, p, r.command_lead_s);
    reachBmlSyncPoints(r.gestures, r.bml_feedback);
  }

  // 6. Plots and summary.
  report("write");
  PlotInput pi{p, ts, r, t_plan};
  r.plot_points_per_series = writeWristPlot(file("wrists_svg", "wrists.svg"), pi);
  writeTimelinePlot(file("timeline_svg", "timeline.svg"), pi);
  file("summary", "summary.json");
  {
    std::ofstream s(r.files["summary"], std::ios::binary);
    s << summaryJson(r);
    s.close();
    if (!s) throw PerformError(r.files["summary"] + ": error: cannot write the file");
  }
  return r;
}

}  // namespace coverbal::perform

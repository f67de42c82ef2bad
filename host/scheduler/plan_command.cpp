// `coverbal plan FILE`: parses, synthesises and schedules each utterance and prints its timeline
// (chunks, gesture phases, adaptations) without running anything.
#include <cstdio>
#include <exception>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "host/cli/commands.hpp"
#include "host/conditions/place_bindings.hpp"
#include "host/conditions/scenario.hpp"
#include "host/murml/lexicon.hpp"
#include "host/murml/parser.hpp"
#include "host/scheduler/utterance_planner.hpp"
#include "host/speech/speech_source.hpp"
#include "host/calibrate/calibration_lookup.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::cli {

namespace {

void planUsage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: coverbal plan FILE.murml [options]\n"
      "Schedules every utterance of FILE (speech synthesis included) and prints its timeline.\n\n"
      "options:\n"
      "  --json                 print the timeline as JSON\n"
      "  --bind NAME=VALUE      bind a $NAME placeholder to a MURML value text (repeatable)\n"
      "  --scenario FILE        study scenario whose places bind the $place placeholders (as\n"
      "                         perform binds them; default: a *.scenario.json beside FILE\n"
      "                         listing it)\n"
      "  --lexicon FILE         a gesture lexicon the utterance refers to (repeatable;\n"
      "                         lexicon.xml and *.lexicon.xml beside FILE are read too)\n"
      "  --no-forward-model     plan as ACE did on a virtual body (no robot lag, nominal "
      "durations)\n"
      "  --no-stroke-fit        every stroke as given, even where the robot's joints cannot\n"
      "                         follow it (default: slowed, else smaller, each reported)\n"
      "  --stroke-lead S        stroke onset S seconds before the affiliate (default 0)\n"
      "  --max-speech-pause S   longest pause inserted after the first word (default 0.30)\n"
      "%s"
      "  --sampling 1|2|3       frame sampling strategy (default 3, adaptive)\n"
      "  --frame-rate HZ        frame sampling rate r (default 20)\n"
      "  --urdf FILE --hardware FILE   robot description (default: the reference body)\n"
      "  --calibration FILE|none  the robot's calibration (coverbal calibrate; default: the\n"
      "                         one beside --sim-config or the hardware file)\n"
      "  --sim-config FILE      the simulated plant to plan for (picks its calibration)\n"
      "  --target               plan for a coverbal-target (its calibration, made with\n"
      "                         coverbal calibrate --target)\n",
      speech::kSpeechOptionsHelp);
}

}  // namespace

int runPlan(const std::vector<std::string>& args) {
  std::string file, urdf = config::referenceUrdfPath(), hardware = config::referenceHardwarePath();
  bool as_json = false;
  scheduler::PlannerConfig cfg;
  speech::SpeechSource source;
  std::map<std::string, std::string> bindings;
  std::vector<std::string> lexicons;
  std::string scenario_path;
  calibrate::CalibrationRequest calibration;
  calibration.calibrate_if_missing = false;  // planning runs nothing
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto next = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument("option " + a + " needs a value");
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        planUsage(stdout);
        return 0;
      } else if (a == "--json") {
        as_json = true;
      } else if (a == "--no-forward-model") {
        cfg.use_forward_model = false;
      } else if (a == "--no-stroke-fit") {
        cfg.fit_strokes = false;
      } else if (a == "--max-speech-pause") {
        cfg.max_speech_pause_s = std::stod(next());
        if (!(cfg.max_speech_pause_s >= 0.0))
          throw std::invalid_argument("--max-speech-pause must be >= 0 s");
      } else if (a == "--stroke-lead") {
        cfg.stroke_lead_s = std::stod(next());
      } else if (speech::readSpeechOption(a, next, source)) {
      } else if (a == "--sampling") {
        const int s = std::stoi(next());
        if (s < 1 || s > 3) throw std::invalid_argument("--sampling takes 1, 2 or 3");
        cfg.sampling.strategy = static_cast<motor::SamplingStrategy>(s);
      } else if (a == "--frame-rate") {
        cfg.sampling.rate_hz = std::stod(next());
      } else if (a == "--bind") {
        const std::string& b = next();
        const auto eq = b.find('=');
        if (eq == std::string::npos || eq == 0)
          throw std::invalid_argument("--bind takes NAME=VALUE");
        bindings[b.substr(0, eq)] = b.substr(eq + 1);
      } else if (a == "--lexicon") {
        lexicons.push_back(next());
      } else if (a == "--scenario") {
        scenario_path = next();
      } else if (a == "--calibration") {
        calibration.explicit_path = next();
      } else if (a == "--sim-config") {
        calibration.sim_config_path = next();
      } else if (a == "--target") {
        calibration.on_target = true;
      } else if (a == "--urdf") {
        urdf = next();
      } else if (a == "--hardware") {
        hardware = next();
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown option " + a);
      } else if (file.empty()) {
        file = a;
      } else {
        throw std::invalid_argument("only one FILE");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal plan: %s\n", e.what());
    planUsage(stderr);
    return 2;
  }
  if (file.empty()) {
    planUsage(stderr);
    return 2;
  }
  try {
    murml::ParseResult parsed = murml::parseFile(file);
    for (const auto& d : parsed.diagnostics) std::fprintf(stderr, "%s\n", d.str().c_str());
    if (!parsed.ok()) return 1;
    murml::Document doc = std::move(*parsed.document);
    const config::HardwareConfig hw = config::loadHardwareConfig(hardware);
    const model::RobotModel robot = config::loadRobot(urdf, hw);
    // The study's places bind as perform binds them (a --bind of the same name wins).
    if (const auto s = conditions::scenarioListing(file, scenario_path))
      for (const auto& [name, value] : conditions::placeBindings(*s, murml::TaskSpace(robot)))
        bindings.emplace(name, value);
    {  // lexicon references, then placeholders (bound from --bind; unbound ones are errors)
      auto diags = murml::resolveLexiconFor(doc, file, lexicons);
      for (auto& d : murml::bind(doc, bindings)) diags.push_back(std::move(d));
      bool error = false;
      for (const auto& d : diags) {
        std::fprintf(stderr, "%s\n", d.str().c_str());
        error |= d.severity == murml::Severity::kError;
      }
      if (error) return 1;
    }
    for (const auto& w : robot.warnings()) std::fprintf(stderr, "%s\n", w.c_str());
    if (cfg.use_forward_model) {
      calibration.urdf_path = urdf;
      calibration.hardware_path = hardware;
      const calibrate::CalibrationChoice choice = calibrate::chooseCalibration(calibration);
      for (const auto& n : choice.notes)
        if (n.rfind("warning", 0) == 0) std::fprintf(stderr, "%s\n", n.c_str());
      calibrate::applyChoice(choice, cfg.forward);
    }
    scheduler::UtterancePlanner planner(robot, hw, cfg);
    for (std::size_t k = 0; k < doc.utterances.size(); ++k) {
      const auto& u = doc.utterances[k];
      std::string spoken_by;
      const scheduler::PlannedUtterance p = planner.plan(
          u, speech::speak(scheduler::UtterancePlanner::speechInput(u), source, {}, &spoken_by));
      for (const auto& w : p.warnings) std::fprintf(stderr, "%s\n", w.c_str());
      if (as_json) {
        std::fputs(scheduler::UtterancePlanner::timelineJson(p).c_str(), stdout);
        continue;
      }
      std::printf(
          "utterance %zu of %s: %.3f s (audio %.3f s, %.3f s of inserted pauses), %zu chunks, %zu "
          "frames\n  speech: %s\n",
          k + 1, file.c_str(), p.end_s, p.speech.durationMs() / 1000.0, p.timing.total_pause_s,
          p.chunks.size(), p.frames.size(), spoken_by.c_str());
      for (std::size_t c = 0; c < p.chunks.size(); ++c) {
        const auto& ch = p.chunks[c];
        const auto& t = p.timing.chunks[c];
        std::string words;
        for (std::size_t w = ch.first_word; w < ch.first_word + ch.word_count; ++w)
          words += (words.empty() ? "" : " ") + p.speech.words[w].text;
        std::printf("  chunk %zu  %7.3f–%7.3f s  \"%s\"\n", c, t.speech_start_s, t.speech_end_s,
                    words.c_str());
        if (ch.gesture >= 0) {
          const auto& g = p.gestures[static_cast<std::size_t>(ch.gesture)];
          const auto& ph = g.phases;
          std::printf(
              "    gesture %-16s prep %7.3f  stroke %7.3f–%7.3f  hold→%7.3f  %s %7.3f  (affiliate "
              "%7.3f, commands lead %.0f ms)\n",
              g.id.c_str(), ph.preparation_start_s, ph.stroke_start_s, ph.stroke_end_s,
              ph.hold_end_s, ph.retracts ? "retract→" : "transit→", ph.retraction_end_s,
              ph.affiliate_onset_s, g.command_lead_s * 1000.0);
          // A keyframed head: its keys as the head's joints (executed time).
          std::string keys;
          for (const motor::HeadKey& k : p.motion.headKeys()) {
            if (k.gesture != g.id) continue;
            char b[96];
            std::snprintf(b, sizeof b, "%s%.3f s %+.1f/%+.1f%s", keys.empty() ? "" : ", ",
                          k.t_s + g.command_lead_s, k.q[0] * 180.0 / std::numbers::pi,
                          k.q[1] * 180.0 / std::numbers::pi, k.clamped ? " (clamped)" : "");
            keys += b;
          }
          if (!keys.empty())
            std::printf("      head keys (pan/tilt deg, + left/down): %s\n", keys.c_str());
        }
      }
      for (const auto& a : p.timing.adaptations)
        std::printf("  adaptation: chunk %d %s %.3f s — %s\n", a.chunk, scheduler::toString(a.kind),
                    a.amount_s, a.reason.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal plan: %s\n", e.what());
    return 1;
  }
}

}  // namespace coverbal::cli

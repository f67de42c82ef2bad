// `coverbal perform FILE.murml`: performs an utterance on the simulated robot (default) or on a
// running coverbal-target over DDS (--target), writes the output folder and prints the summary.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <unistd.h>
#include <vector>

#include "host/calibrate/calibration_lookup.hpp"
#include "host/cli/commands.hpp"
#include "host/perform/perform_engine.hpp"
#include "host/perform/perform_report.hpp"
#include "host/perform/target_performer.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::cli {

namespace {

void performUsage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: coverbal perform FILE.murml [options]\n"
      "Performs the utterance: speech synthesis, scheduling, and the robot's motion. By default "
      "on\n"
      "the simulated robot in this process (the target's controller, CiA 402 drives on virtual\n"
      "CAN, the Simbody plant), deterministically; writes an output folder and prints a summary\n"
      "(per gesture: affiliate onset, planned and executed stroke onset and their error; wrist\n"
      "tracking error; limit and supervisor events).\n\n"
      "options:\n"
      "  --out DIR              output folder (default: a new folder under ./coverbal-out/)\n"
      "                         speech.wav trace.csv timeline.json summary.json wrists.svg\n"
      "                         timeline.svg\n"
      "  --json                 print the summary as JSON (as summary.json)\n"
      "  --condition C          unimodal | congruent (default) | incongruent (study conditions;\n"
      "                         incongruent needs the study scenario: --scenario or one beside\n"
      "                         FILE)\n"
      "  --scenario FILE        study scenario (*.scenario.json): variants and place bindings\n"
      "  --bind NAME=VALUE      bind a $NAME placeholder to a MURML value text (repeatable)\n"
      "  --lexicon FILE         a gesture lexicon the utterance refers to (repeatable;\n"
      "                         lexicon.xml and *.lexicon.xml beside FILE are read too)\n"
      "%s"
      "  --sampling 1|2|3       frame sampling strategy: segment ends, every n-th, adaptive\n"
      "                         (default 3; implies --batch: at run time every frame of the\n"
      "                         rate-r grid is sent)\n"
      "  --feedback             re-time the rest of a preparation where the measured wrist\n"
      "                         runs behind the response model's path (experimental: see\n"
      "                         docs/scheduler.md for when it helps)\n"
      "  --batch                the batch plan's frames, open loop (no run-time scheduler)\n"
      "  --no-replan            at run time, retractions as planned, not re-planned from the\n"
      "                         arm's measured joints\n"
      "  --replan-preparations  re-plan the preparations from rest or a hold from the measured\n"
      "                         joints too (experimental: docs/scheduler.md)\n"
      "  --no-stroke-fit        every stroke as given, even where the robot's joints cannot\n"
      "                         follow it (default: slowed, else smaller, each reported)\n"
      "  --hold-arrival         a gesture keeps its arm till its hand has come to rest in its\n"
      "                         stroke start before the next one's transition starts\n"
      "                         (experimental: docs/scheduler.md)\n"
      "  --frame-rate HZ        frame sampling rate r (default 20)\n"
      "  --no-forward-model     schedule as ACE did on a virtual body (no robot lag)\n"
      "  --max-speech-pause S   longest pause inserted after the first word (default 0.30 s;\n"
      "                         what it cannot buy the gesture gives up: a shorter hold, a\n"
      "                         faster preparation, else a late stroke, each reported)\n"
      "  --stroke-lead S        stroke onset S seconds before the affiliate (default 0)\n"
      "  --utterance N          which utterance of FILE (default 1)\n"
      "  --urdf FILE --hardware FILE   robot description (default: the reference body)\n"
      "  --sim-config FILE      sim config (default sim/config/default_sim.json)\n"
      "  --calibration FILE|none  the robot's calibration (coverbal calibrate; default: the\n"
      "                         one beside the sim config or the hardware file measured on\n"
      "                         this robot and plant; a sim plant without one is calibrated\n"
      "                         first and the file written there)\n"
      "  --controller target|stand-in  control loop in the sim (default target: target/rt)\n"
      "  --require-sync         exit 1 unless every stroke onset is within +-20 ms\n"
      "  --target               perform on a running coverbal-target over DDS instead, with\n"
      "                         live audio; with --target:\n"
      "%s"
      "  --quiet                no progress on stderr\n"
      "exit codes: 0 performed, 1 the job failed (bad input, I/O, target unreachable), 2 usage\n",
      speech::kSpeechOptionsHelp, perform::kTargetOptionsHelp);
}

}  // namespace

int runPerform(const std::vector<std::string>& args) {
  perform::PerformOptions o;
  perform::TargetOptions target;
  bool as_json = false, quiet = false, use_target = false, require_sync = false;
  std::string out_dir, calibration_path;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto next = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument("option " + a + " needs a value");
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        performUsage(stdout);
        return 0;
      } else if (a == "--json") {
        as_json = true;
      } else if (a == "--quiet") {
        quiet = true;
      } else if (a == "--out") {
        out_dir = next();
      } else if (a == "--condition") {
        const auto c = conditions::parseConditionArg(next());
        if (!c)
          throw std::invalid_argument(
              "--condition takes unimodal, congruent or incongruent, got '" + args[i] + "'");
        o.condition = *c;
      } else if (a == "--scenario") {
        o.scenario_path = next();
      } else if (a == "--bind") {
        const std::string& b = next();
        const auto eq = b.find('=');
        if (eq == std::string::npos || eq == 0)
          throw std::invalid_argument("--bind takes NAME=VALUE");
        o.bindings[b.substr(0, eq)] = b.substr(eq + 1);
      } else if (a == "--lexicon") {
        o.lexicons.push_back(next());
      } else if (speech::readSpeechOption(a, next, o.speech)) {
      } else if (a == "--sampling") {
        const std::string& v = next();
        if (v != "1" && v != "2" && v != "3")
          throw std::invalid_argument("--sampling takes 1, 2 or 3, got '" + v + "'");
        o.planner.sampling.strategy = static_cast<motor::SamplingStrategy>(v[0] - '0');
        o.runtime = false;
      } else if (a == "--feedback") {
        o.feedback = true;
      } else if (a == "--no-replan") {
        o.replan_moves = false;
      } else if (a == "--replan-preparations") {
        o.replan_preparations = true;
      } else if (a == "--no-stroke-fit") {
        o.planner.fit_strokes = false;
      } else if (a == "--hold-arrival") {
        o.planner.hold_arm_through_arrival = true;
      } else if (a == "--batch") {
        o.runtime = false;
      } else if (a == "--frame-rate") {
        o.planner.sampling.rate_hz = perform::parseNumberArg(a, next());
        if (o.planner.sampling.rate_hz <= 0.0)
          throw std::invalid_argument("--frame-rate must be positive");
      } else if (a == "--no-forward-model") {
        o.planner.use_forward_model = false;
      } else if (a == "--max-speech-pause") {
        o.planner.max_speech_pause_s = perform::parseNumberArg(a, next());
        if (o.planner.max_speech_pause_s < 0.0)
          throw std::invalid_argument("--max-speech-pause must be >= 0 s");
      } else if (a == "--stroke-lead") {
        o.planner.stroke_lead_s = perform::parseNumberArg(a, next());
        if (o.planner.stroke_lead_s < 0.0)
          throw std::invalid_argument("--stroke-lead must be >= 0 (with or before the word)");
      } else if (a == "--utterance") {
        const double n = perform::parseNumberArg(a, next());
        if (n < 1 || n != static_cast<std::size_t>(n))
          throw std::invalid_argument("--utterance takes 1, 2, ...");
        o.utterance = static_cast<std::size_t>(n) - 1;
      } else if (a == "--urdf") {
        o.urdf_path = next();
      } else if (a == "--hardware") {
        o.hardware_path = next();
      } else if (a == "--sim-config") {
        o.sim_config_path = next();
      } else if (a == "--calibration") {
        calibration_path = next();
      } else if (a == "--controller") {
        const std::string& v = next();
        if (v == "target")
          o.controller = perform::ControllerKind::kTarget;
        else if (v == "stand-in")
          o.controller = perform::ControllerKind::kStandIn;
        else
          throw std::invalid_argument("--controller takes target or stand-in, got '" + v + "'");
      } else if (a == "--require-sync") {
        require_sync = true;
      } else if (a == "--target") {
        use_target = true;
      } else if (perform::parseTargetOption(args, i, target)) {
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown option " + a);
      } else if (o.murml_path.empty()) {
        o.murml_path = a;
      } else {
        throw std::invalid_argument("only one FILE (got '" + o.murml_path + "' and '" + a + "')");
      }
    }
    if (o.murml_path.empty()) throw std::invalid_argument("FILE.murml is required");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal perform: %s\n\n", e.what());
    performUsage(stderr);
    return 2;
  }
  o.out_dir = out_dir.empty() ? perform::defaultOutDir("coverbal-out", o.murml_path) : out_dir;
  perform::ProgressFn progress;
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (!quiet)
    progress = [tty](const perform::PerformProgress& p) {
      if (p.stage == "simulate" && p.sim_duration_s > 0.0) {
        // On a terminal one line updated in place; in a log, the start and the end only.
        if (tty)
          std::fprintf(stderr, "\rcoverbal perform: simulating %.1f / %.1f s", p.sim_time_s,
                       p.sim_duration_s);
        else if (p.sim_time_s == 0.0 || p.sim_time_s >= p.sim_duration_s - 1e-6)
          std::fprintf(stderr, "coverbal perform: simulating %.1f / %.1f s\n", p.sim_time_s,
                       p.sim_duration_s);
        if (tty && p.sim_time_s >= p.sim_duration_s - 1e-6) std::fputc('\n', stderr);
      } else if (p.stage == "speech") {
        std::fprintf(stderr, "coverbal perform: synthesising speech\n");
      } else if (p.stage == "plan") {
        std::fprintf(stderr, "coverbal perform: scheduling\n");
      } else if (p.stage == "measure") {
        std::fprintf(stderr, "coverbal perform: measuring\n");
      } else if (p.stage == "write") {
        std::fprintf(stderr, "coverbal perform: writing plots and summary\n");
      } else if (p.stage != "simulate") {
        std::fprintf(stderr, "coverbal perform: %s\n", p.stage.c_str());
      }
      std::fflush(stderr);
    };
  try {
    if (o.planner.use_forward_model) {
      calibrate::CalibrationRequest rq;
      rq.explicit_path = calibration_path;
      rq.urdf_path = o.urdf_path;
      rq.hardware_path = o.hardware_path;
      rq.sim_config_path = o.sim_config_path;
      rq.on_target = use_target;
      rq.target = target;
      calibrate::LogFn log;
      if (!quiet) log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
      const calibrate::CalibrationChoice choice = calibrate::chooseCalibration(rq, log);
      for (const auto& n : choice.notes) {
        if (!quiet || n.rfind("warning", 0) == 0) std::fprintf(stderr, "%s\n", n.c_str());
      }
      calibrate::applyChoice(choice, o.planner.forward);
    }
    if (use_target) {
      // A BML block's progress as it happens, one JSON object per line (before the summary).
      target.bml_feedback = [](const std::string& line) {
        std::fprintf(stdout, "%s\n", line.c_str());
        std::fflush(stdout);
      };
      const perform::TargetRunResult t = perform::performOnTarget(o, target, progress);
      for (const auto& w : t.warnings) std::fprintf(stderr, "%s\n", w.c_str());
      std::fputs((as_json ? t.json : t.text).c_str(), stdout);
      return 0;
    }
    const perform::PerformResult r = perform::perform(o, progress);
    for (const auto& w : r.warnings) std::fprintf(stderr, "%s\n", w.c_str());
    std::fputs((as_json ? perform::summaryJson(r) : perform::summaryText(r)).c_str(), stdout);
    if (require_sync && !perform::strokeOnsetsWithinBound(r)) {
      std::fprintf(stderr, "coverbal perform: a stroke onset is missed or outside +-20 ms\n");
      return 1;
    }
    return 0;
  } catch (const perform::PerformError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    if (e.usage()) return 2;
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal perform: %s\n", e.what());
    return 1;
  }
}

}  // namespace coverbal::cli

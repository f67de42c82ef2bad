// `coverbal study`: the kitchen study's scenario tools. `check` validates a scenario against its
// MURML files; `plan` shows what a condition does to every gesture (the lines the session log
// records) and can write the transformed utterances for inspection; `run` is the Wizard-of-Oz
// console of a session (wizard_console.hpp).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "host/calibrate/calibration_lookup.hpp"
#include "host/cli/commands.hpp"
#include "host/conditions/conditions.hpp"
#include "host/conditions/place_bindings.hpp"
#include "host/conditions/scenario.hpp"
#include "host/murml/task_space.hpp"
#include "host/perform/target_performer.hpp"
#include "host/study/assignment.hpp"
#include "host/study/dds_performer.hpp"
#include "host/study/questionnaire.hpp"
#include "host/study/performer.hpp"
#include "host/study/session_log.hpp"
#include "host/study/sim_performer.hpp"
#include "host/study/study_form.hpp"
#include "host/study/wizard_console.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::cli {

namespace {

constexpr const char* kDefaultScenario = "examples/kitchen/kitchen.scenario.json";

void usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: coverbal study check [--scenario FILE]\n"
      "       coverbal study assign --participants N --seed S [--conditions 3]\n"
      "                             [--balance gender | --strata A,B,...] [--out FILE|-] "
      "[--force]\n"
      "       coverbal study plan --condition unimodal|congruent|incongruent [--scenario FILE]\n"
      "                           [--gestures ID,ID,... | --seed N [--count K]] [--out DIR]\n"
      "       coverbal study questionnaire --participant P [--condition C | --assignment FILE]\n"
      "                                    [--study FILE] [--answers FILE]\n"
      "       coverbal study run [--condition C] --participant P [--scenario FILE] [--log FILE]\n"
      "                          [--gestures ...| --seed N [--count K]]\n"
      "                          [--performer plan|sim|target [target options]]\n"
      "                          [--calibration FILE|none]\n"
      "                          [--voice NAME] [--rate WPM] [--speech-dir DIR]\n"
      "                          [--assignment FILE]\n"
      "assign: assigns the participants to the conditions by blocked randomisation (per\n"
      "       stratum, blocks of one per condition in random order: equal counts), reproducibly\n"
      "       from the seed; writes the file once (default study-sessions/assignment.csv).\n"
      "       --balance gender: strata female and male (ids F01…, M01…).\n"
      "questionnaire: asks the study's questionnaire (default kitchen.study.json beside the\n"
      "       scenario) on the terminal, one answer per line, each validated as typed and\n"
      "       written (fsync'd) to study-sessions/P.answers.jsonl; resumes where it stopped.\n"
      "check: loads the scenario (default %s) and checks it against its MURML files.\n"
      "plan:  prints each gesture's treatment in the condition; incongruent uses the scenario's\n"
      "       default set unless --gestures names one or --seed picks --count (default 11) of the\n"
      "       deictic and iconic gestures reproducibly. --out DIR writes every utterance as the\n"
      "       condition performs it.\n"
      "run:   the participant's condition comes from the assignment (--assignment, default\n"
      "       assignment.csv beside the log) where there is one; a --condition that\n"
      "       contradicts it is refused.\n"
      "       The Wizard-of-Oz console: n/space/Enter performs the next utterance of the fixed\n"
      "       sequence, r repeats the last, a aborts the running one safely, s skips the next,\n"
      "       q quits. Every event\n"
      "       is appended to the session log (JSON lines, flushed per line; default\n"
      "       study-sessions/P.jsonl); an existing log of the same session is resumed.\n"
      "       --performer plan (default) plans each utterance without a robot; sim performs it\n"
      "       on the simulated robot (`coverbal perform`'s engine); target performs it on a\n"
      "       running coverbal-target over DDS (the real robot, or coverbal-target --sim) with\n"
      "       the speech played live, as `coverbal perform --target` does; abort sends the\n"
      "       target STOP (it brakes and holds) and cuts the audio. sim and target write each\n"
      "       utterance's output in P-performed/ beside the log and log the measured sync.\n"
      "       --calibration: the robot's calibration (default: the one beside the hardware\n"
      "       file measured on that plant or target; see coverbal calibrate).\n"
      "       --voice, --rate: espeak-ng's voice for every utterance (an utterance's xml:lang\n"
      "       of another language gets that language's voice). --speech-dir DIR: speech made\n"
      "       by another TTS instead: DIR/ID.wav and DIR/ID.pho or DIR/ID.realised_durations\n"
      "       for each utterance ID of the scenario.\n"
      "target options (--performer target):\n"
      "%s",
      kDefaultScenario, perform::kTargetOptionsHelp);
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

bool parseUnsigned(const std::string& s, unsigned long long& out) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    out = std::stoull(s);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// A target option (perform::parseTargetOption) at args[i]; a bad value is reported like every
// other malformed option (false, so the caller's "malformed option" message names it) after
// printing why.
bool isTargetOption(const std::vector<std::string>& args, std::size_t& i,
                    perform::TargetOptions& target, const std::string& sub) {
  const std::size_t at = i;
  try {
    return perform::parseTargetOption(args, i, target);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "coverbal study %s: %s\n", sub.c_str(), e.what());
    i = at;
    return false;
  }
}

std::string readFile(const std::string& path);

// The participant's condition (1-based) from the assignment at `path` (or, `path` empty, the
// one in `dir` if there is one), checked against `given`; 0 with a message on stderr for a
// contradiction or a participant not assigned; `given` where there is no assignment.
int assignedCondition(const std::string& who, const std::string& path, const std::string& dir,
                      int given, const char* command) {
  std::string p = path;
  if (p.empty() && std::filesystem::exists(std::filesystem::path(dir) / "assignment.csv"))
    p = (std::filesystem::path(dir) / "assignment.csv").string();
  if (p.empty()) return given;
  const study::Assignment as = study::readAssignment(p);
  const study::Assignment::Row* row = as.find(who);
  if (!row) {
    std::fprintf(stderr, "coverbal study %s: participant '%s' is not in the assignment %s\n",
                 command, who.c_str(), p.c_str());
    return 0;
  }
  if (given != 0 && given != row->condition) {
    std::fprintf(stderr,
                 "coverbal study %s: --condition %s contradicts the assignment: %s is in "
                 "condition %s (%s)\n",
                 command, study::conditionLabel(given, as.options.conditions).c_str(), who.c_str(),
                 study::conditionLabel(row->condition, as.options.conditions).c_str(), p.c_str());
    return 0;
  }
  return row->condition;
}

// `coverbal study questionnaire`: the participant answers the study's questionnaire.
int runQuestionnaireCommand(const std::vector<std::string>& args) {
  std::string participant, assignment, answers,
      form_path =
          (std::filesystem::path(kDefaultScenario).parent_path() / "kitchen.study.json").string();
  int condition = 0;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if (a == "--participant" && has_value) {
      participant = args[++i];
    } else if (a == "--condition" && has_value) {
      const auto c = study::parseCondition(args[++i]);
      if (!c) {
        std::fprintf(stderr, "coverbal study questionnaire: --condition needs 1-3 or a name\n");
        return 2;
      }
      condition = *c + 1;
    } else if (a == "--assignment" && has_value) {
      assignment = args[++i];
    } else if (a == "--study" && has_value) {
      form_path = args[++i];
    } else if (a == "--answers" && has_value) {
      answers = args[++i];
    } else {
      std::fprintf(stderr, "coverbal study questionnaire: unexpected argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (participant.empty() || participant.find_first_of("/\\ \t\n") != std::string::npos) {
    std::fprintf(stderr,
                 "coverbal study questionnaire: --participant ID is required (no spaces or "
                 "slashes)\n");
    return 2;
  }
  if (answers.empty()) answers = "study-sessions/" + participant + ".answers.jsonl";
  try {
    condition = assignedCondition(participant, assignment,
                                  std::filesystem::path(answers).parent_path().string(), condition,
                                  "questionnaire");
    if (condition == 0) {
      std::fprintf(stderr,
                   "coverbal study questionnaire: the participant's condition is needed "
                   "(--condition, or an assignment)\n");
      return 2;
    }
    const study::StudyForm form = study::loadStudyForm(form_path);
    study::SessionLog log(answers);
    study::QuestionnaireSession qs;
    qs.form = &form;
    qs.participant = participant;
    qs.condition = condition;
    qs.log = &log;
    return study::runQuestionnaire(qs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal study questionnaire: %s\n", e.what());
    return 1;
  }
}

// `coverbal study assign`: the participants' conditions, made once before the study.
int runAssign(const std::vector<std::string>& args) {
  study::AssignmentOptions o;
  std::string out = "study-sessions/assignment.csv";
  bool have_n = false, have_seed = false, force = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    unsigned long long n = 0;
    if (a == "--participants" && has_value && parseUnsigned(args[i + 1], n) && n <= 100000) {
      o.participants = static_cast<int>(n);
      have_n = true;
      ++i;
    } else if (a == "--conditions" && has_value && parseUnsigned(args[i + 1], n) && n <= 9) {
      o.conditions = static_cast<int>(n);
      ++i;
    } else if (a == "--seed" && has_value && parseUnsigned(args[i + 1], n)) {
      o.seed = n;
      have_seed = true;
      ++i;
    } else if (a == "--balance" && has_value && args[i + 1] == "gender") {
      o.strata = {"female", "male"};
      ++i;
    } else if (a == "--strata" && has_value) {
      o.strata = splitList(args[++i]);
    } else if (a == "--out" && has_value) {
      out = args[++i];
    } else if (a == "--force") {
      force = true;
    } else {
      std::fprintf(stderr, "coverbal study assign: unexpected argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (!have_n || !have_seed) {
    std::fprintf(stderr, "coverbal study assign: --participants N and --seed S are required\n");
    return 2;
  }
  try {
    const std::string csv = study::toCsv(study::assign(o));
    if (out == "-") {
      std::fputs(csv.c_str(), stdout);
      return 0;
    }
    if (std::filesystem::exists(out) && !force && readFile(out) != csv) {
      std::fprintf(stderr,
                   "coverbal study assign: %s exists with another assignment; the study's "
                   "assignment is made once (--force replaces it, --out another file)\n",
                   out.c_str());
      return 1;
    }
    const auto dir = std::filesystem::path(out).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir);
    std::ofstream f(out, std::ios::binary);
    f << csv;
    if (!f) throw std::runtime_error(out + ": error: cannot write the file");
    std::printf("wrote %s: %d participants, %d conditions%s\n", out.c_str(), o.participants,
                o.conditions, o.strata.empty() ? "" : ", balanced over the strata");
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "coverbal study assign: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal study assign: %s\n", e.what());
    return 1;
  }
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": error: cannot open the file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int runStudy(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    usage(args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  const std::string sub = args[0];
  if (sub == "assign") return runAssign(args);
  if (sub == "questionnaire") return runQuestionnaireCommand(args);
  if (sub != "check" && sub != "plan" && sub != "run") {
    std::fprintf(stderr, "coverbal study: unknown subcommand '%s'\n", sub.c_str());
    usage(stderr);
    return 2;
  }
  std::string scenario_path = kDefaultScenario, out_dir, participant, log_path, performer = "plan";
  std::string calibration_path;
  speech::SpeechSource speech_source;  // --voice, --rate
  std::string speech_dir;              // --speech-dir: each utterance's own audio
  std::string assignment_path;         // --assignment (default: assignment.csv beside the log)
  std::optional<conditions::Condition> condition;
  conditions::IncongruentSelection sel;
  bool have_seed = false, have_count = false;
  perform::TargetOptions target;
  bool target_options = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    unsigned long long n = 0;
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--scenario" && has_value) {
      scenario_path = args[++i];
    } else if (sub != "check" && a == "--condition" && has_value) {
      condition = conditions::parseConditionArg(args[++i]);
      if (!condition) {
        std::fprintf(stderr,
                     "coverbal study %s: --condition needs unimodal, congruent or incongruent\n",
                     sub.c_str());
        return 2;
      }
    } else if (sub == "run" && a == "--assignment" && has_value) {
      assignment_path = args[++i];
    } else if (sub == "run" && a == "--participant" && has_value) {
      participant = args[++i];
    } else if (sub == "run" && a == "--log" && has_value) {
      log_path = args[++i];
    } else if (sub == "run" && a == "--calibration" && has_value) {
      calibration_path = args[++i];
    } else if (sub == "run" && has_value && (a == "--voice" || a == "--rate")) {
      try {
        speech::readSpeechOption(
            a, [&] { return args[++i]; }, speech_source);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "coverbal study run: %s\n", e.what());
        return 2;
      }
    } else if (sub == "run" && a == "--speech-dir" && has_value) {
      speech_dir = args[++i];
    } else if (sub == "run" && a == "--performer" && has_value) {
      performer = args[++i];
    } else if (sub == "run" && isTargetOption(args, i, target, sub)) {
      target_options = true;
    } else if (sub != "check" && a == "--gestures" && has_value) {
      sel.kind = conditions::IncongruentSelection::Kind::kExplicit;
      sel.ids = splitList(args[++i]);
    } else if (sub != "check" && a == "--seed" && has_value && parseUnsigned(args[i + 1], n)) {
      ++i;
      have_seed = true;
      sel.seed = n;
    } else if (sub != "check" && a == "--count" && has_value && parseUnsigned(args[i + 1], n) &&
               n < 1000) {
      ++i;
      have_count = true;
      sel.count = static_cast<int>(n);
    } else if (sub == "plan" && a == "--out" && has_value) {
      out_dir = args[++i];
    } else {
      std::fprintf(stderr, "coverbal study %s: unknown, incomplete or malformed option '%s'\n",
                   sub.c_str(), a.c_str());
      return 2;
    }
  }
  if (have_seed) {
    if (sel.kind == conditions::IncongruentSelection::Kind::kExplicit) {
      std::fprintf(stderr, "coverbal study plan: --gestures and --seed exclude each other\n");
      return 2;
    }
    sel.kind = conditions::IncongruentSelection::Kind::kSeeded;
  } else if (have_count) {
    std::fprintf(stderr, "coverbal study plan: --count needs --seed\n");
    return 2;
  }
  try {
    const conditions::Scenario s = conditions::loadScenario(scenario_path);
    if (sub == "check") {
      const auto problems = conditions::checkScenarioFiles(s);
      for (const auto& p : problems) std::fprintf(stderr, "%s\n", p.c_str());
      int gestures = 0;
      for (const auto& g : s.gestures) gestures += s.utterance(g.utterance)->role == "instruction";
      std::printf("%s: %zu utterances, %d instruction gestures, %zu places; %s\n",
                  scenario_path.c_str(), s.utterances.size(), gestures, s.places.size(),
                  problems.empty() ? "consistent with its MURML files" : "INCONSISTENT");
      return problems.empty() ? 0 : 1;
    }
    if (sub == "run") {
      // The participant's condition from the study's assignment, where there is one.
      const std::string dir = log_path.empty()
                                  ? std::string("study-sessions")
                                  : std::filesystem::path(log_path).parent_path().string();
      const int given = condition ? static_cast<int>(*condition) + 1 : 0;
      const int c = assignedCondition(participant, assignment_path, dir, given, "run");
      if (c == 0 && given != 0) return 2;
      if (c == 0 && (!assignment_path.empty() ||
                     std::filesystem::exists(std::filesystem::path(dir) / "assignment.csv")))
        return 2;
      if (c != 0) condition = static_cast<conditions::Condition>(c - 1);
    }
    if (!condition) {
      std::fprintf(stderr, "coverbal study %s: --condition is required\n", sub.c_str());
      return 2;
    }
    const conditions::ConditionPlan plan = conditions::planCondition(s, *condition, sel);
    if (sub == "run") {
      if (participant.empty() || participant.find_first_of("/\\ \t\n") != std::string::npos) {
        std::fprintf(stderr,
                     "coverbal study run: --participant ID is required (no spaces or slashes)\n");
        return 2;
      }
      if (performer != "plan" && performer != "sim" && performer != "target") {
        std::fprintf(stderr, "coverbal study run: unknown --performer '%s' (plan, sim or target)\n",
                     performer.c_str());
        return 2;
      }
      if (target_options && performer != "target") {
        std::fprintf(stderr, "coverbal study run: the target options need --performer target\n");
        return 2;
      }
      if (log_path.empty()) log_path = "study-sessions/" + participant + ".jsonl";
      const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
      const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
      const murml::TaskSpace ts(robot);
      const std::string performed =
          (std::filesystem::path(log_path).parent_path() / (participant + "-performed")).string();
      // The forward model's figures: the reference robot's calibration on the plant or target
      // it performs on (--calibration overrides), chosen once for the whole session.
      scheduler::ForwardModelConfig forward;
      if (performer != "plan") {
        calibrate::CalibrationRequest rq;
        rq.explicit_path = calibration_path;
        rq.on_target = performer == "target";
        rq.target = target;
        const calibrate::CalibrationChoice choice = calibrate::chooseCalibration(
            rq, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
        for (const auto& n : choice.notes) std::fprintf(stderr, "%s\n", n.c_str());
        calibrate::applyChoice(choice, forward);
      }
      std::unique_ptr<study::Performer> perf;
      if (performer == "sim")
        perf = study::makeSimPerformer(performed, forward);
      else if (performer == "target")
        perf = study::makeDdsPerformer(performed, target, forward);
      else
        perf = study::makePlanOnlyPerformer(config::referenceUrdfPath(),
                                            config::referenceHardwarePath());
      study::SessionLog log(log_path);
      study::ConsoleSession cs;
      cs.scenario = &s;
      cs.plan = &plan;
      cs.participant = participant;
      cs.speech = speech_source;
      cs.speech_dir = speech_dir;
      cs.bindings = conditions::placeBindings(s, ts);
      cs.performer = perf.get();
      cs.log = &log;
      return study::runWizardConsole(cs);
    }
    std::printf("condition %s: %d of %zu gestures incongruent\n",
                conditions::toString(plan.condition), plan.incongruent, plan.gestures.size());
    for (const auto& d : plan.gestures)
      std::printf("  %-14s %-36s %-11s %s\n", d.utterance.c_str(), d.gesture_id.c_str(),
                  conditions::toString(d.action), d.note.c_str());
    if (!out_dir.empty()) {
      std::filesystem::create_directories(out_dir);
      for (const auto& u : s.utterances) {
        const auto path = std::filesystem::path(out_dir) / std::filesystem::path(u.file).filename();
        std::ofstream out(path, std::ios::binary);
        out << conditions::applyToMurml(readFile(u.file), plan, u.id);
        out.close();
        if (!out) throw std::runtime_error(path.string() + ": error: cannot write the file");
      }
      std::printf("wrote %zu utterances to %s\n", s.utterances.size(), out_dir.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}

}  // namespace coverbal::cli

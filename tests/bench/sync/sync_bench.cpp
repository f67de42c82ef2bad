// sync_bench: speech–gesture sync across plants and bodies (issue 20 item 5; docs/PERFORMANCE.md,
// "Sync across plants and bodies"). For each configuration — the default plant with the reference
// robot, each plant variant of tests/fixtures/plants with the reference robot, the reference body
// scaled by 0.3 and 1.5 (tests/fixtures/bodies) on the default plant — it calibrates the robot
// on that plant (calibrate::calibrate, what `coverbal calibrate` runs), then performs on the
// simulated robot every MURML file of examples/ and examples/kitchen/ and the 16-chunk utterance
// tests/fixtures/utterances/kitchen_16_chunks.murml, with the forward model on (calibrated) and
// off, and reports per configuration and forward model: strokes within ±20 ms of their affiliate,
// missed strokes, worst and mean |onset error|, the longest inserted pause after the first word
// and before it, and the wall time. Head-only gestures (no wrist onset) are left out of the counts.
//
// A plain program (not Google Benchmark): the sim is deterministic, so every figure but the wall
// time is the same run to run. Exit status: 0 everything ran (whatever the figures), 1 a
// calibration or perform threw (named on stderr), 2 usage.
//
// usage: sync_bench [--quick] [--configs NAME,...] [--fm on|off|both] [--out DIR] [--keep-all]
//                   [--markdown FILE] [--label TEXT] [--list] [--print-bindings] [--no-replan]
//                   [--replan-preparations] [--hold-arrival]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "host/calibrate/calibrate.hpp"
#include "host/conditions/place_bindings.hpp"
#include "host/conditions/scenario.hpp"
#include "host/murml/task_space.hpp"
#include "host/perform/perform_engine.hpp"
#include "host/perform/perform_report.hpp"
#include "host/scheduler/calibration.hpp"
#include "shared/config/hardware_config.hpp"
#include "sim/config/sim_config.hpp"

namespace {

namespace fs = std::filesystem;
using namespace coverbal;

const fs::path kSource = COVERBAL_SOURCE_DIR;
// Issue 20's goal per configuration: this share of strokes within ±20 ms, none missed, no
// inserted pause after the first word longer than this.
constexpr double kWithinGoal = 0.95;
constexpr double kMaxPauseAfterFirstWord_s = 0.30;

struct Configuration {
  std::string name;  // what --configs selects
  std::string what;  // for the table
  std::string urdf_path, hardware_path, sim_config_path;
};

struct Input {
  std::string path, name;  // name: relative to the source tree, without ".murml"
  bool long_utterance = false;
};

std::string sourceRelative(const fs::path& p) {
  std::error_code ec;
  const fs::path r = fs::relative(p, kSource, ec);
  return ec || r.empty() ? p.string() : r.string();
}

std::vector<fs::path> sorted(const fs::path& dir, const std::string& ext) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Configuration> allConfigurations() {
  std::vector<Configuration> out;
  const std::string ref_urdf = config::referenceUrdfPath(),
                    ref_hw = config::referenceHardwarePath(),
                    default_sim = sim::defaultSimConfigPath();
  out.push_back({"default", "default plant, reference body", ref_urdf, ref_hw, default_sim});
  for (const fs::path& p : sorted(kSource / "tests/fixtures/plants", ".json"))
    out.push_back({p.stem().string(), "plant " + p.filename().string() + ", reference body",
                   ref_urdf, ref_hw, p.string()});
  for (const char* s : {"0_3", "1_5"}) {
    const fs::path dir = kSource / "tests/fixtures/bodies" / (std::string("scaled_") + s);
    const std::string stem = std::string("coverbal_upper_body_s") + s;
    std::string factor = s;
    factor[factor.find('_')] = '.';
    out.push_back({std::string("scaled_") + s, "default plant, body ×" + factor,
                   (dir / (stem + ".urdf")).string(), (dir / (stem + ".hardware.json")).string(),
                   default_sim});
  }
  // The reference body as a real robot's URDF often comes: collision meshes only, some of
  // them unreadable (its capsules fitted from the meshes and the link frames, issue 21 item 5).
  {
    const fs::path dir = kSource / "tests/fixtures/bodies/mesh_only";
    const std::string stem = "coverbal_upper_body_mesh_only";
    out.push_back({"mesh_only", "default plant, reference body with mesh-only collisions",
                   (dir / (stem + ".urdf")).string(), (dir / (stem + ".hardware.json")).string(),
                   default_sim});
  }
  return out;
}

std::vector<Input> allInputs() {
  std::vector<Input> out;
  for (const fs::path& dir : {kSource / "examples", kSource / "examples/kitchen"})
    for (const fs::path& p : sorted(dir, ".murml")) {
      std::string n = sourceRelative(p);
      n = n.substr(0, n.size() - 6);
      if (n.rfind("examples/", 0) == 0) n = n.substr(9);
      out.push_back({p.string(), n, false});
    }
  out.push_back({(kSource / "tests/fixtures/utterances/kitchen_16_chunks.murml").string(),
                 "kitchen_16_chunks", true});
  return out;
}

// The kitchen's places as placeholder bindings for the robot: what perform binds for a kitchen
// file from the scenario beside it (the 16-chunk utterance is not listed in any scenario).
std::map<std::string, std::string> kitchenBindings(const Configuration& c) {
  const conditions::Scenario s =
      conditions::loadScenario((kSource / "examples/kitchen/kitchen.scenario.json").string());
  const config::HardwareConfig hw = config::loadHardwareConfig(c.hardware_path);
  const model::RobotModel robot = config::loadRobot(c.urdf_path, hw);
  return conditions::placeBindings(s, murml::TaskSpace(robot));
}

// What one set of performs measured.
struct Tally {
  int strokes = 0, within = 0, missed = 0;
  // Stroke fidelity (issue 21 item 2) over the gestures whose stroke moves (not postures):
  // faithful = stroke-phase wrist RMS ≤ 15 mm and stroke end within ±30 ms, reached.
  int moving_strokes = 0, faithful = 0, rms_within = 0, end_within = 0, end_missed = 0;
  double worst_rms_m = 0.0;
  std::string worst_rms_where;
  double worst_abs_s = 0.0, sum_abs_s = 0.0;
  std::string worst_where;
  double pause_after_s = 0.0, pause_before_s = 0.0;
  std::string pause_after_where;
  double wall_s = 0.0;
  int performed = 0, failed = 0;

  void add(const perform::PerformResult& r, const std::string& name) {
    ++performed;
    for (const perform::GestureOutcome& g : r.gestures) {
      if (g.arms.empty()) continue;  // head only: no wrist onset
      ++strokes;
      bool moves = false;
      for (const auto& a : g.arms) moves |= a.stroke.samples > 0;
      if (moves) {
        ++moving_strokes;
        faithful += g.strokeFaithful();
        rms_within += g.stroke_rms_m <= perform::kStrokeRmsGoal_m;
        end_within +=
            g.stroke_end_error_s && std::abs(*g.stroke_end_error_s) <= perform::kStrokeEndGoal_s;
        end_missed += g.stroke_end_missed;
        if (g.stroke_rms_m >= worst_rms_m) {
          worst_rms_m = g.stroke_rms_m;
          worst_rms_where = name + " " + g.id;
        }
      }
      const std::optional<double> e = g.errorS();  // the sync error
      if (!e) {
        ++missed;
        continue;
      }
      const double a = std::abs(*e);
      if (a <= perform::kStrokeOnsetBound_s) ++within;
      sum_abs_s += a;
      if (a >= worst_abs_s) {
        worst_abs_s = a;
        worst_where = name + " " + g.id;
      }
    }
    if (r.max_pause_after_first_word_s > pause_after_s) {
      pause_after_s = r.max_pause_after_first_word_s;
      pause_after_where = name;
    }
    pause_before_s = std::max(pause_before_s, r.pause_before_first_word_s);
  }
  int measured() const { return strokes - missed; }
  bool goalMet() const {
    return failed == 0 && strokes > 0 && missed == 0 && within >= kWithinGoal * strokes &&
           pause_after_s <= kMaxPauseAfterFirstWord_s;
  }
};

struct Row {
  const Configuration* config = nullptr;
  bool forward_model = true;
  Tally all, long_utterance;  // all: every input; long_utterance: the 16-chunk one alone
  bool ran = false;           // false: not run (its calibration failed)
};

struct CalibrationRow {
  const Configuration* config = nullptr;
  std::optional<scheduler::ForwardCalibration> calibration;
  std::vector<std::string> warnings;
  std::string error;
  double wall_s = 0.0;
};

std::string fmt(const char* f, double x) {
  char b[256];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
std::string ms(double s) {
  return fmt("%.1f ms", s * 1e3);
}
std::string signedMs(double s) {
  return fmt("%+.1f ms", s * 1e3);
}
std::string escapeCell(std::string s) {
  for (std::size_t k = s.find('|'); k != std::string::npos; k = s.find('|', k + 2))
    s.replace(k, 1, "\\|");
  return s;
}

std::string withinText(const Tally& t) {
  if (t.strokes == 0) return "—";
  return std::to_string(t.within) + " / " + std::to_string(t.strokes) +
         fmt(" (%.0f %%)", 100.0 * t.within / t.strokes);
}
std::string worstText(const Tally& t, bool where) {
  if (t.measured() == 0) return "—";
  return ms(t.worst_abs_s) + (where && !t.worst_where.empty() ? " (" + t.worst_where + ")" : "");
}
std::string meanText(const Tally& t) {
  return t.measured() == 0 ? "—" : ms(t.sum_abs_s / t.measured());
}
std::string fidelityText(const Tally& t) {
  if (t.moving_strokes == 0) return "—";
  return std::to_string(t.faithful) + " / " + std::to_string(t.moving_strokes) + " (RMS " +
         std::to_string(t.rms_within) + ", end " + std::to_string(t.end_within) + ", end missed " +
         std::to_string(t.end_missed) + "; worst RMS " + fmt("%.0f mm", 1e3 * t.worst_rms_m) +
         (t.worst_rms_where.empty() ? "" : " " + t.worst_rms_where) + ")";
}
std::string longText(const Tally& t) {
  if (t.performed == 0) return t.failed ? "failed" : "—";
  return std::to_string(t.within) + "/" + std::to_string(t.strokes) + ", " +
         std::to_string(t.missed) + " missed, worst " + worstText(t, false);
}

std::string calibrationText(const CalibrationRow& c) {
  if (!c.calibration) return "failed: " + c.error;
  const scheduler::ForwardCalibration& k = *c.calibration;
  std::string model = "no response model";
  if (k.servo.valid())
    model = "response model ARX(" + std::to_string(k.servo.a.size()) + "," +
            std::to_string(k.servo.b.size()) + ") delay " +
            ms(k.servo.delay_samples * k.servo.dt_s) + ", entry bias moving " +
            signedMs(k.entry_bias_moving_s) + " / rest " + signedMs(k.entry_bias_rest_s);
  return "servo lag " + ms(k.servo_lag_s) + ", rest allowance " + ms(k.rest_arrival_early_s) +
         ", " + model + ", last-pass residual median moving " +
         signedMs(k.moving_residual.median_s) + " / rest " + signedMs(k.rest_residual.median_s) +
         ", last pass within " + std::to_string(k.within_bound) + " / " +
         std::to_string(k.strokes) + " (" + std::to_string(k.passes) + " passes)";
}

std::string markdown(const std::vector<CalibrationRow>& cals, const std::vector<Row>& rows,
                     const std::vector<Input>& inputs, const std::vector<bool>& fms, bool quick,
                     const std::string& label, double total_wall_s,
                     const std::vector<std::string>& failures) {
  std::ostringstream o;
  int files = 0, long_n = 0;
  for (const Input& in : inputs) (in.long_utterance ? long_n : files) += 1;
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  o << "## Sync across plants and bodies (issue 20 item 5)\n\n"
    << "`tests/bench/sync/sync_bench" << (quick ? " --quick" : "")
    << "` (run by `tests/bench/run`; generated, do not edit by hand) calibrates the robot on "
    << "each configuration (`calibrate::calibrate`, as `coverbal calibrate` does), then performs "
    << files << " MURML files"
    << (quick ? "" : " (every one of `examples/` and `examples/kitchen/`)")
    << (long_n ? " and the 16-chunk utterance `tests/fixtures/utterances/kitchen_16_chunks.murml`"
               : "")
    << " on the simulated robot with the forward model "
    << (fms.size() == 2 ? "on (calibrated) and off"
        : fms.front()   ? "on (calibrated)"
                        : "off")
    << ". A stroke is "
    << "within when its sync error (perform's `GestureOutcome::errorS()`: the executed stroke "
    << "onset against its affiliate) is within ±20 ms; missed: no executed onset; head-only "
    << "gestures are left out. The errors are over the "
    << "measured strokes; the pauses are the longest of any file. Goal per row (issue 20): ≥ 95 % "
    << "within, none missed, no inserted pause after the first word above 0.30 s. Strokes "
    << "faithful (issue 21 item 2; over the gestures whose stroke moves, postures left out): "
    << "stroke-phase wrist RMS ≤ 15 mm and stroke end reached and within ±30 ms "
    << "(perform's stroke_fidelity.hpp); in brackets how many meet each part. Deterministic "
    << "but for the wall time (informational). Measured " << date
    << (label.empty() ? "" : " at " + label) << "; the whole run took "
    << fmt("%.0f s", total_wall_s) << ".\n\n";
  o << "| configuration | forward model | within ±20 ms | missed | worst \\|error\\| | mean "
       "\\|error\\| | 16-chunk utterance | longest pause after the first word | longest pause "
       "before it | goal met? | strokes faithful | wall |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    o << "| " << escapeCell(r.config->name) << " | " << (r.forward_model ? "on" : "off") << " | ";
    if (!r.ran) {
      o << "not run: the calibration failed | | | | | | | — | | |\n";
      continue;
    }
    const Tally& t = r.all;
    o << withinText(t) << " | " << t.missed << " | " << escapeCell(worstText(t, true)) << " | "
      << meanText(t) << " | " << (long_n ? escapeCell(longText(r.long_utterance)) : "—") << " | "
      << fmt("%.2f s", t.pause_after_s)
      << (t.pause_after_where.empty() || t.pause_after_s <= 0.0
              ? ""
              : " (" + escapeCell(t.pause_after_where) + ")")
      << " | " << fmt("%.2f s", t.pause_before_s) << " | " << (t.goalMet() ? "**yes**" : "**no**")
      << (t.failed ? " (" + std::to_string(t.failed) + " failed)" : "") << " | "
      << escapeCell(fidelityText(t)) << " | " << fmt("%.0f s", t.wall_s) << " |\n";
  }
  o << "\nCalibration per configuration (forward model on uses it):\n\n"
    << "| configuration | what | calibration | wall |\n|---|---|---|---|\n";
  for (const CalibrationRow& c : cals)
    o << "| " << escapeCell(c.config->name) << " | " << escapeCell(c.config->what) << " | "
      << escapeCell(calibrationText(c)) << " | " << fmt("%.0f s", c.wall_s) << " |\n";
  if (!failures.empty()) {
    o << "\nFailed:\n\n";
    for (const auto& f : failures) o << "- " << escapeCell(f) << "\n";
  }
  return o.str();
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: sync_bench [--quick] [--configs NAME,...] [--fm on|off|both] [--out DIR]\n"
      "                  [--keep-all] [--markdown FILE] [--label TEXT] [--list]\n"
      "                  [--print-bindings] [--no-replan] [--replan-preparations]\n"
      "                  [--hold-arrival] [--no-stroke-fit]\n"
      "Calibrates each configuration (plant x body) and performs every example and\n"
      "kitchen file and the 16-chunk utterance on the simulated robot, forward model on\n"
      "and off; prints strokes within +-20 ms, missed, worst and mean |onset error|,\n"
      "the longest pauses before and after the first word, and the wall time.\n"
      "  --quick           the default configuration, forward model on, three files\n"
      "                    (a smoke run)\n"
      "  --configs LIST    configurations by name (--list names them)\n"
      "  --fm on|off|both  forward model (default both; --quick: on)\n"
      "  --out DIR         the perform output folders go under DIR (default: a temporary\n"
      "                    folder, removed at the end)\n"
      "  --keep-all        keep each run's trace.csv and speech.wav (default: removed,\n"
      "                    ~16 MB a run)\n"
      "  --markdown FILE   write the result tables as a Markdown fragment\n"
      "  --label TEXT      what was measured, for the fragment (\"commit abc1234\")\n"
      "  --list            print the configurations and exit\n"
      "  --print-bindings  print the --bind options with which `coverbal perform` binds\n"
      "                    the 16-chunk utterance's places for the (first) configuration's\n"
      "                    body, and exit\n"
      "  --no-replan       perform with joint moves as planned, not re-planned from the\n"
      "                    measured joints (perform --no-replan; calibration unchanged)\n"
      "  --replan-preparations  re-plan the preparations from rest or a hold too\n"
      "  --hold-arrival    plan with PlannerConfig::hold_arm_through_arrival (perform\n"
      "                    --hold-arrival; calibration unchanged)\n"
      "  --no-stroke-fit   every stroke as given (perform --no-stroke-fit; calibration\n"
      "                    unchanged)\n"
      "exit: 0 everything ran, 1 a calibration or perform failed, 2 usage\n");
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, keep_all = false, list = false, print_bindings = false, replan = true,
       replan_preparations = false, hold_arrival = false, fit_strokes = true;
  std::string configs_arg, fm_arg, out_arg, markdown_path, label;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "sync_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick")
      quick = true;
    else if (a == "--configs")
      configs_arg = next();
    else if (a == "--fm")
      fm_arg = next();
    else if (a == "--out")
      out_arg = next();
    else if (a == "--keep-all")
      keep_all = true;
    else if (a == "--markdown")
      markdown_path = next();
    else if (a == "--label")
      label = next();
    else if (a == "--list")
      list = true;
    else if (a == "--print-bindings")
      print_bindings = true;
    else if (a == "--no-replan")
      replan = false;
    else if (a == "--replan-preparations")
      replan_preparations = true;
    else if (a == "--hold-arrival")
      hold_arrival = true;
    else if (a == "--no-stroke-fit")
      fit_strokes = false;
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "sync_bench: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }

  const std::vector<Configuration> all = allConfigurations();
  if (list) {
    for (const Configuration& c : all)
      std::printf("%-16s %s (%s; %s)\n", c.name.c_str(), c.what.c_str(),
                  sourceRelative(c.sim_config_path).c_str(), sourceRelative(c.urdf_path).c_str());
    return 0;
  }
  std::vector<const Configuration*> configs;
  if (configs_arg.empty()) {
    for (const Configuration& c : all) {
      configs.push_back(&c);
      if (quick) break;  // the default plant
    }
  } else {
    std::stringstream ss(configs_arg);
    for (std::string n; std::getline(ss, n, ',');) {
      const Configuration* found = nullptr;
      for (const Configuration& c : all)
        if (c.name == n) found = &c;
      if (!found) {
        std::fprintf(stderr, "sync_bench: no configuration '%s' (see --list)\n", n.c_str());
        return 2;
      }
      configs.push_back(found);
    }
  }
  if (configs.empty()) {
    std::fprintf(stderr, "sync_bench: --configs names no configuration\n");
    return 2;
  }
  std::vector<bool> fms;
  if (fm_arg.empty()) fm_arg = quick ? "on" : "both";
  if (fm_arg == "on" || fm_arg == "both") fms.push_back(true);
  if (fm_arg == "off" || fm_arg == "both") fms.push_back(false);
  if (fms.empty()) {
    std::fprintf(stderr, "sync_bench: --fm takes on, off or both\n");
    return 2;
  }

  if (print_bindings) {
    try {
      const auto b = kitchenBindings(*configs.front());
      std::size_t k = 0;
      for (const auto& [name, value] : b)
        std::printf("--bind %s%s\n", shellQuote(name + "=" + value).c_str(),
                    ++k < b.size() ? " \\" : "");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sync_bench: %s\n", e.what());
      return 1;
    }
    return 0;
  }

  std::vector<Input> inputs = allInputs();
  if (quick) {  // a first-word deictic, a kitchen file (scenario places), the 16-chunk utterance
    std::vector<Input> few;
    for (const Input& in : inputs)
      if (in.name == "bathroom" || in.name == "kitchen/instruction1" || in.long_utterance)
        few.push_back(in);
    inputs = few;
  }

  bool temporary = out_arg.empty();
  fs::path out_root;
  if (temporary) {
    std::string tmpl = (fs::temp_directory_path() / "coverbal-sync-bench.XXXXXX").string();
    if (!mkdtemp(tmpl.data())) {
      std::perror("sync_bench: mkdtemp");
      return 1;
    }
    out_root = tmpl;
  } else {
    out_root = out_arg;
  }

  const auto t_start = std::chrono::steady_clock::now();
  const auto seconds = [](std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  std::vector<CalibrationRow> cals;
  std::vector<Row> rows;
  std::vector<std::string> failures;
  const auto fail = [&](const std::string& what) {
    std::fprintf(stderr, "sync_bench: FAILED: %s\n", what.c_str());
    failures.push_back(what);
  };
  cals.reserve(configs.size());
  for (const Configuration* c : configs) {
    std::printf("== %s: %s\n   sim config %s, URDF %s\n", c->name.c_str(), c->what.c_str(),
                sourceRelative(c->sim_config_path).c_str(), sourceRelative(c->urdf_path).c_str());
    std::fflush(stdout);
    CalibrationRow cal;
    cal.config = c;
    const auto t_cal = std::chrono::steady_clock::now();
    try {
      calibrate::CalibrateOptions co;
      co.urdf_path = c->urdf_path;
      co.hardware_path = c->hardware_path;
      co.sim_config_path = c->sim_config_path;
      calibrate::CalibrateResult cr = calibrate::calibrate(co);
      cal.calibration = cr.calibration;
      cal.warnings = cr.warnings;
    } catch (const std::exception& e) {
      cal.error = e.what();
      fail(c->name + ": calibration: " + e.what());
    }
    cal.wall_s = seconds(t_cal);
    std::printf("   calibration (%.1f s): %s\n", cal.wall_s, calibrationText(cal).c_str());
    for (const auto& w : cal.warnings) std::printf("   calibration warning: %s\n", w.c_str());

    // The 16-chunk utterance's places, for this body.
    std::map<std::string, std::string> bindings;
    bool bindings_ok = true;
    if (std::any_of(inputs.begin(), inputs.end(),
                    [](const Input& in) { return in.long_utterance; }))
      try {
        bindings = kitchenBindings(*c);
      } catch (const std::exception& e) {
        bindings_ok = false;
        fail(c->name + ": the kitchen's place bindings: " + e.what());
      }

    for (const bool fm : fms) {
      Row row;
      row.config = c;
      row.forward_model = fm;
      if (fm && !cal.calibration) {
        rows.push_back(row);  // not run
        continue;
      }
      row.ran = true;
      std::printf("   forward model %s\n", fm ? "on (calibrated)" : "off");
      for (const Input& in : inputs) {
        perform::PerformOptions o;
        o.murml_path = in.path;
        o.urdf_path = c->urdf_path;
        o.hardware_path = c->hardware_path;
        o.sim_config_path = c->sim_config_path;
        std::string folder = in.name;
        for (char& ch : folder)
          if (ch == '/') ch = '_';
        o.out_dir = (out_root / c->name / (fm ? "fm-on" : "fm-off") / folder).string();
        o.planner.use_forward_model = fm;
        o.replan_moves = replan;
        o.replan_preparations = replan_preparations;
        o.planner.hold_arm_through_arrival = hold_arrival;
        o.planner.fit_strokes = fit_strokes;
        if (fm) scheduler::applyCalibration(*cal.calibration, o.planner.forward);
        if (in.long_utterance) o.bindings = bindings;
        Tally* tallies[2] = {&row.all, in.long_utterance ? &row.long_utterance : nullptr};
        const auto t_run = std::chrono::steady_clock::now();
        try {
          if (in.long_utterance && !bindings_ok) throw std::runtime_error("no place bindings");
          const perform::PerformResult r = perform::perform(o);
          const double wall = seconds(t_run);
          Tally one;
          one.add(r, in.name);
          for (Tally* t : tallies)
            if (t) {
              t->add(r, in.name);
              t->wall_s += wall;
            }
          std::printf(
              "     %-26s %2d strokes %2d within %d missed  worst %8s  pauses before %.2f s, "
              "after %.2f s, strokes faithful %d/%d  (%.1f s)\n",
              in.name.c_str(), one.strokes, one.within, one.missed,
              one.measured() ? ms(one.worst_abs_s).c_str() : "—", r.pause_before_first_word_s,
              r.max_pause_after_first_word_s, one.faithful, one.moving_strokes, wall);
          if (!keep_all) {
            std::error_code ec;
            for (const char* role : {"trace", "speech"})
              if (const auto f = r.files.find(role); f != r.files.end()) fs::remove(f->second, ec);
          }
        } catch (const std::exception& e) {
          for (Tally* t : tallies)
            if (t) {
              ++t->failed;
              t->wall_s += seconds(t_run);
            }
          fail(c->name + (fm ? " FM on: " : " FM off: ") + in.name + ": " + e.what());
        }
        std::fflush(stdout);
      }
      rows.push_back(row);
    }
    cals.push_back(std::move(cal));
  }
  const double total_wall_s = seconds(t_start);

  const std::string md = markdown(cals, rows, inputs, fms, quick, label, total_wall_s, failures);
  std::printf("\n%s", md.c_str());
  if (!markdown_path.empty()) {
    std::ofstream f(markdown_path);
    f << md;
    if (!f) {
      std::fprintf(stderr, "sync_bench: cannot write %s\n", markdown_path.c_str());
      failures.push_back("writing " + markdown_path);
    }
  }
  if (temporary) {
    std::error_code ec;
    fs::remove_all(out_root, ec);
  } else {
    std::printf("\nperform folders under %s\n", out_root.string().c_str());
  }
  return failures.empty() ? 0 : 1;
}

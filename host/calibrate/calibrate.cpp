#include "host/calibrate/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

#include "host/murml/parser.hpp"
#include "host/perform/perform_engine.hpp"
#include "host/perform/perform_report.hpp"
#include "host/perform/trace_series.hpp"
#include "shared/config/hardware_config.hpp"
#include "sim/config/sim_config.hpp"

namespace coverbal::calibrate {

namespace fs = std::filesystem;
using scheduler::ArrivalFigures;
using scheduler::CalibrationError;

namespace {

std::string fmtMs(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f ms", s * 1e3);
  return buf;
}

ArrivalFigures figures(std::vector<double> v) {
  ArrivalFigures f;
  f.samples = static_cast<int>(v.size());
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  f.median_s = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  f.min_s = v.front();
  f.max_s = v.back();
  return f;
}

std::string nowUtc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The stretches of a run's trace in which the controller tracked a frame for the arm: command
// (the reference the target tracked at the tick) against the executed wrist at that instant (a
// row's actual values are those at the end of its tick: the previous row's are at its start).
void appendSegments(const perform::TraceSeries& ts, std::vector<scheduler::ServoSegment>& out) {
  for (int side = 0; side < 2; ++side) {
    const auto s = static_cast<std::size_t>(side);
    scheduler::ServoSegment seg;
    auto flush = [&] {
      if (seg.t_s.size() > 50) out.push_back(std::move(seg));
      seg = {};
    };
    for (std::size_t i = 1; i < ts.t_s.size(); ++i) {
      const bool tracked = ts.ref_valid[i] && ts.ref_active[s][i] && ts.p_ref_W[s][i].allFinite() &&
                           ts.p_act_W[s][i - 1].allFinite();
      if (!tracked) {
        flush();
        continue;
      }
      seg.t_s.push_back(ts.t_s[i]);
      seg.command_W.push_back(ts.p_ref_W[s][i]);
      seg.actual_W.push_back(ts.p_act_W[s][i - 1]);
    }
    flush();
  }
}

std::size_t utteranceCount(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ":0:0: error: cannot open the calibration moves");
  std::ostringstream s;
  s << in.rdbuf();
  const murml::ParseResult parsed = murml::parse(s.str(), path);
  if (!parsed.ok()) {
    std::string msg;
    for (const auto& d : parsed.diagnostics)
      if (d.severity == murml::Severity::kError) {
        if (!msg.empty()) msg += '\n';
        msg += d.str();
      }
    throw CalibrationError(msg);
  }
  if (parsed.document->utterances.empty())
    throw CalibrationError(path + ": error: the calibration moves hold no utterance");
  return parsed.document->utterances.size();
}

}  // namespace

std::string defaultMovesPath() {
  return std::string(COVERBAL_SOURCE_DIR) + "/host/calibrate/data/calibration.murml";
}

std::string simPlantName(const std::string& sim_config_path) {
  const sim::SimConfig c =
      sim::loadSimConfig(sim_config_path.empty() ? sim::defaultSimConfigPath() : sim_config_path);
  // The effective parameters, not the file's name: two files that say the same are one plant.
  return "sim " + sim::describe(c);
}

std::string targetPlantName(const perform::TargetOptions& target) {
  return "target " + (target.robot.empty() ? std::string("(default partition)") : target.robot);
}

CalibrateResult calibrate(const CalibrateOptions& o, const LogFn& log) {
  if (o.passes < 2)
    throw CalibrationError("calibrate: passes must be >= 2 (measure, then validate)");
  CalibrateResult r;
  scheduler::ForwardCalibration& c = r.calibration;
  const std::string moves = o.moves_path.empty() ? defaultMovesPath() : o.moves_path;
  const std::size_t utterances = utteranceCount(moves);
  c.urdf_path = o.urdf_path.empty() ? config::referenceUrdfPath() : o.urdf_path;
  c.hardware_path = o.hardware_path.empty() ? config::referenceHardwarePath() : o.hardware_path;
  {
    const config::HardwareConfig hw = config::loadHardwareConfig(c.hardware_path);
    const model::RobotModel robot = config::loadRobot(c.urdf_path, hw);
    c.robot = robot.name();
    r.robot_warnings = robot.warnings();
  }
  try {
    c.plant = o.on_target ? targetPlantName(o.target) : simPlantName(o.sim_config_path);
  } catch (const std::exception& e) {
    throw CalibrationError(e.what());
  }
  c.measured_at_utc = nowUtc();
  c.passes = o.passes;

  std::string work = o.work_dir;
  bool temporary = false;
  if (work.empty()) {
    work = (fs::temp_directory_path() /
            ("coverbal-calibrate-" + std::to_string(static_cast<long>(::getpid()))))
               .string();
    temporary = true;
  }

  // The figures so far live in `c` (pass 1 plans with none of them) and every pass plans with
  // them as perform will (scheduler::applyCalibration).
  std::vector<scheduler::ServoSegment> segments;  // pass 1's runs, for the response model
  for (int pass = 1; pass <= o.passes; ++pass) {
    std::vector<double> moving, rest;
    int within = 0, strokes = 0;
    for (std::size_t u = 0; u < utterances; ++u) {
      perform::PerformOptions po;
      po.murml_path = moves;
      po.utterance = u;
      po.urdf_path = o.urdf_path;
      po.hardware_path = o.hardware_path;
      po.sim_config_path = o.sim_config_path;
      po.speech.voice = o.voice;
      scheduler::applyCalibration(c, po.planner.forward);
      // The test moves are for timing, not fluency: speech waits as long as a preparation needs,
      // so no stroke is planned late.
      po.planner.max_speech_pause_s = std::numeric_limits<double>::infinity();
      // Measured open loop, on the frames run time produces: the feedback would hide the very
      // response the calibration identifies.
      po.runtime = true;
      po.feedback = false;
      po.out_dir =
          (fs::path(work) / ("pass" + std::to_string(pass)) / ("utterance" + std::to_string(u + 1)))
              .string();
      if (log)
        log("calibrate: pass " + std::to_string(pass) + " of " + std::to_string(o.passes) +
            ", test utterance " + std::to_string(u + 1) + " of " + std::to_string(utterances) +
            " (lead " + fmtMs(c.servo_lag_s) + ", rest allowance " + fmtMs(c.rest_arrival_early_s) +
            ")");
      perform::PerformResult pr;
      if (o.on_target) {
        perform::TargetRunResult t = perform::performOnTarget(po, o.target);
        for (auto& w : t.warnings) r.warnings.push_back(std::move(w));
        pr = std::move(t.result);
      } else {
        pr = perform::perform(po);
      }
      // (A target's joint states hold no command to identify a model against.)
      if (pass == 1 && !o.on_target)
        appendSegments(perform::readTraceSeries(pr.files.at("trace")), segments);
      for (const auto& g : pr.gestures) {
        if (g.arms.empty()) continue;  // head only: no wrist onset to time
        CalibrationStroke s;
        s.pass = pass;
        s.utterance = u;
        s.gesture = g.id;
        s.arrives_at_rest = g.arrives_at_rest;
        s.command_lead_s = c.servo_lag_s;
        s.rest_allowance_s = c.rest_arrival_early_s;
        s.error_s = g.errorS();
        ++strokes;
        if (s.error_s) {
          (g.arrives_at_rest ? rest : moving).push_back(*s.error_s);
          if (std::abs(*s.error_s) <= perform::kStrokeOnsetBound_s) ++within;
        } else {
          r.warnings.push_back("calibrate: pass " + std::to_string(pass) + ": " + g.id +
                               " missed its stroke start (" + g.note + "); left out");
        }
        r.strokes.push_back(std::move(s));
      }
    }
    if (moving.size() < 2 || rest.size() < 2)
      throw CalibrationError(
          "calibrate: pass " + std::to_string(pass) + " measured " + std::to_string(moving.size()) +
          " moving and " + std::to_string(rest.size()) +
          " rest arrivals; at least 2 of each are needed (the robot missed the others' stroke "
          "starts: see the warnings and the runs under " +
          work + ")");
    const ArrivalFigures fm = figures(moving), fr = figures(rest);
    if (pass == 1) {
      // Planned without lead: the error is the arrival's delay itself.
      c.moving_raw = fm;
      c.rest_raw = fr;
      c.servo_lag_s = fm.median_s;
      c.rest_arrival_early_s = fm.median_s - fr.median_s;
      // The response model, from pass 1's runs (identified on the increments, so the lead the
      // later passes plan with does not matter to it).
      try {
        const scheduler::ServoFit fit = scheduler::fitServoModel(segments);
        c.servo = fit.model;
        c.servo_fit_rms_m = fit.rms_m;
      } catch (const std::invalid_argument& e) {
        r.warnings.push_back(std::string("calibrate: ") + e.what() +
                             "; the forward model keeps the constant lag");
        c.servo = {};
      }
    } else if (pass < o.passes) {
      if (c.servo.valid()) {
        // The planner put each predicted entry on its affiliate: the residual is what the
        // executed entry does beyond the model, per kind of arrival (at a rest arrival the last
        // centimetre is crept through slowly, where a millimetre of static offset between the
        // target's hold and the plan's is tens of ms).
        c.entry_bias_moving_s += fm.median_s;
        c.entry_bias_rest_s += fr.median_s;
      } else {
        // error_rest = delay_rest − lag + early: a lag change dl moves it by −dl.
        const double dl = fm.median_s;
        c.servo_lag_s += dl;
        c.rest_arrival_early_s += dl - fr.median_s;
      }
    } else {
      c.moving_residual = fm;
      c.rest_residual = fr;
      c.within_bound = within;
      c.strokes = strokes;
    }
    // A servo cannot lead its command: a negative lag is measurement noise around zero.
    c.servo_lag_s = std::clamp(c.servo_lag_s, 0.0, 1.0);
    c.rest_arrival_early_s = std::clamp(c.rest_arrival_early_s, -0.5, 0.5);
  }
  if (temporary) {
    std::error_code ec;
    fs::remove_all(work, ec);
  }
  return r;
}

std::string calibrationReport(const CalibrateResult& r) {
  const auto& c = r.calibration;
  std::ostringstream o;
  auto fig = [&](const char* name, const ArrivalFigures& f) {
    o << "  " << name << ": " << f.samples << " strokes, median " << fmtMs(f.median_s) << " ["
      << fmtMs(f.min_s) << ", " << fmtMs(f.max_s) << "]\n";
  };
  o << "robot " << c.robot << " on " << c.plant.substr(0, c.plant.find(' ')) << "\n";
  o << "servo lag (command lead)   " << fmtMs(c.servo_lag_s) << "\n";
  o << "rest arrival allowance     " << fmtMs(c.rest_arrival_early_s) << "\n";
  if (c.servo.valid()) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "response model             ARX(%zu,%zu), dt %.0f ms, delay %d ms, fit %.3f mm "
                  "per sample\n",
                  c.servo.a.size(), c.servo.b.size(), c.servo.dt_s * 1e3,
                  static_cast<int>(std::lround(c.servo.delay_samples * c.servo.dt_s * 1e3)),
                  c.servo_fit_rms_m * 1e3);
    o << buf;
    o << "entry bias beyond the model moving " << fmtMs(c.entry_bias_moving_s) << ", rest "
      << fmtMs(c.entry_bias_rest_s) << "\n";
  } else {
    o << "response model             none (the constant lag places the onsets)\n";
  }
  o << "pass 1, planned without lead (raw arrival delays):\n";
  fig("moving arrivals", c.moving_raw);
  fig("rest arrivals  ", c.rest_raw);
  o << "pass " << c.passes << ", planned with these figures (stroke onset errors):\n";
  fig("moving arrivals", c.moving_residual);
  fig("rest arrivals  ", c.rest_residual);
  o << "  within +-20 ms: " << c.within_bound << " of " << c.strokes << "\n";
  o << "strokes:\n";
  for (const auto& s : r.strokes) {
    char line[200];
    std::snprintf(line, sizeof line, "  pass %d  utterance %zu  %-12s %-6s %s\n", s.pass,
                  s.utterance + 1, s.gesture.c_str(), s.arrives_at_rest ? "rest" : "moving",
                  s.error_s ? fmtMs(*s.error_s).c_str() : "MISSED");
    o << line;
  }
  return o.str();
}

}  // namespace coverbal::calibrate

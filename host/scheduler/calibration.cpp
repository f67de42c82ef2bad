#include "host/scheduler/calibration.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "shared/util/json.hpp"

namespace coverbal::scheduler {

namespace {

// Round-trip formatting of a double (17 significant digits).
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The response model as the file holds it (read back in parseCalibration).
std::string servoModelJson(const ServoModel& m) {
  std::string s = "{\"dt_s\": " + num(m.dt_s) +
                  ", \"delay_samples\": " + std::to_string(m.delay_samples) + ", \"a\": [";
  for (std::size_t i = 0; i < m.a.size(); ++i) s += (i ? ", " : "") + num(m.a[i]);
  s += "], \"b\": [";
  for (std::size_t i = 0; i < m.b.size(); ++i) s += (i ? ", " : "") + num(m.b[i]);
  return s + "]}";
}

std::string figuresJson(const ArrivalFigures& f) {
  return "{\"samples\": " + std::to_string(f.samples) + ", \"median_s\": " + num(f.median_s) +
         ", \"min_s\": " + num(f.min_s) + ", \"max_s\": " + num(f.max_s) + "}";
}

ArrivalFigures readFigures(const json::Value* v, const std::string& what) {
  ArrivalFigures f;
  if (!v) return f;
  if (!v->isObject()) throw json::Error(v->error(what + ": expected an object"));
  if (const auto* s = v->find("samples")) f.samples = static_cast<int>(s->asInt(what + ".samples"));
  f.median_s = v->numberOr("median_s", 0.0);
  f.min_s = v->numberOr("min_s", 0.0);
  f.max_s = v->numberOr("max_s", 0.0);
  return f;
}

// A figure of the forward model: finite and within what a servoed arm can show (s).
double readSeconds(const json::Value& root, const char* key, double lo, double hi) {
  const json::Value& v = root.at(key);
  const double x = v.asNumber(key);
  if (!std::isfinite(x) || x < lo || x > hi) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: expected seconds in [%g, %g], got %g", key, lo, hi, x);
    throw json::Error(v.error(buf));
  }
  return x;
}

}  // namespace

std::string defaultCalibrationPath(const std::string& hardware_path) {
  const std::string suffix = ".hardware.json";
  if (hardware_path.size() > suffix.size() &&
      hardware_path.compare(hardware_path.size() - suffix.size(), suffix.size(), suffix) == 0)
    return hardware_path.substr(0, hardware_path.size() - suffix.size()) + ".calibration.json";
  return hardware_path + ".calibration.json";
}

std::string simCalibrationPath(const std::string& hardware_path) {
  const std::string own = defaultCalibrationPath(hardware_path);
  return own.substr(0, own.size() - std::string(".calibration.json").size()) +
         ".sim.calibration.json";
}

ForwardCalibration parseCalibration(const std::string& text, const std::string& source_name) {
  try {
    const json::Value root = json::parse(text, source_name);
    if (!root.isObject()) throw json::Error(root.error("expected a calibration object"));
    const std::string format = root.stringOr("format", "");
    if (format != "coverbal-calibration-1")
      throw json::Error(
          root.error("expected \"format\": \"coverbal-calibration-1\" (a file written by coverbal "
                     "calibrate)"));
    ForwardCalibration c;
    c.source = source_name;
    c.robot = root.stringOr("robot", "");
    c.plant = root.stringOr("plant", "");
    c.urdf_path = root.stringOr("urdf", "");
    c.hardware_path = root.stringOr("hardware", "");
    c.measured_at_utc = root.stringOr("measured_at_utc", "");
    // Bounds: a lag beyond a second, or an arrival shift beyond half a second, is no servo's and
    // would only move every stroke off its word.
    c.servo_lag_s = readSeconds(root, "servo_lag_s", 0.0, 1.0);
    c.rest_arrival_early_s = readSeconds(root, "rest_arrival_early_s", -0.5, 0.5);
    if (const auto* m = root.find("servo_model")) {
      if (!m->isObject()) throw json::Error(m->error("servo_model: expected an object"));
      ServoModel sm;
      sm.dt_s = m->at("dt_s").asNumber("servo_model.dt_s");
      const auto d = m->at("delay_samples").asInt("servo_model.delay_samples");
      if (d < 0 || d > 10000)
        throw json::Error(
            m->at("delay_samples").error("servo_model.delay_samples: expected 0..10000"));
      sm.delay_samples = static_cast<int>(d);
      for (const auto& v : m->at("a").asArray("servo_model.a"))
        sm.a.push_back(v.asNumber("servo_model.a[]"));
      for (const auto& v : m->at("b").asArray("servo_model.b"))
        sm.b.push_back(v.asNumber("servo_model.b[]"));
      if (sm.a.size() > 8 || sm.b.size() > 8 || !(sm.dt_s > 0.0 && sm.dt_s <= 0.1) ||
          !servoModelUsable(sm))
        throw json::Error(m->error(
            "servo_model: expected a stable unit-gain response model (at most 8 coefficients "
            "each, dt in (0, 0.1] s) as coverbal calibrate writes it"));
      c.servo = std::move(sm);
      c.servo_fit_rms_m = root.numberOr("servo_fit_rms_m", 0.0);
      c.entry_bias_moving_s = readSeconds(root, "entry_bias_moving_s", -0.5, 0.5);
      c.entry_bias_rest_s = readSeconds(root, "entry_bias_rest_s", -0.5, 0.5);
    }
    c.moving_raw = readFigures(root.find("moving_raw"), "moving_raw");
    c.rest_raw = readFigures(root.find("rest_raw"), "rest_raw");
    c.moving_residual = readFigures(root.find("moving_residual"), "moving_residual");
    c.rest_residual = readFigures(root.find("rest_residual"), "rest_residual");
    if (const auto* p = root.find("passes")) c.passes = static_cast<int>(p->asInt("passes"));
    if (const auto* w = root.find("within_bound"))
      c.within_bound = static_cast<int>(w->asInt("within_bound"));
    if (const auto* s = root.find("strokes")) c.strokes = static_cast<int>(s->asInt("strokes"));
    return c;
  } catch (const json::Error& e) {
    throw CalibrationError(e.what());
  }
}

ForwardCalibration loadCalibration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CalibrationError(path +
                           ":0:0: error: cannot open the calibration file (make it with "
                           "coverbal calibrate)");
  std::ostringstream s;
  s << in.rdbuf();
  return parseCalibration(s.str(), path);
}

std::string calibrationJson(const ForwardCalibration& c) {
  std::ostringstream o;
  o << "{\n  \"format\": \"coverbal-calibration-1\",\n"
    << "  \"_comment\": "
    << json::quote(
           "Written by coverbal calibrate: the forward model's figures measured on this robot "
           "and plant. servo_lag_s: executed stroke onset behind the command where a "
           "preparation flows into a moving stroke (the command lead); rest_arrival_early_s: how "
           "much earlier than that lagged command the wrist enters the onset radius where a "
           "preparation comes to rest. *_raw: pass 1 (planned without lead), *_residual: the "
           "last pass's stroke onset errors with these figures. Units: s.")
    << ",\n  \"robot\": " << json::quote(c.robot) << ",\n  \"plant\": " << json::quote(c.plant)
    << ",\n  \"urdf\": " << json::quote(c.urdf_path)
    << ",\n  \"hardware\": " << json::quote(c.hardware_path)
    << ",\n  \"measured_at_utc\": " << json::quote(c.measured_at_utc)
    << ",\n  \"servo_lag_s\": " << num(c.servo_lag_s)
    << ",\n  \"rest_arrival_early_s\": " << num(c.rest_arrival_early_s)
    << (c.servo.valid() ? ",\n  \"servo_model\": " + servoModelJson(c.servo) +
                              ",\n  \"servo_fit_rms_m\": " + num(c.servo_fit_rms_m) +
                              ",\n  \"entry_bias_moving_s\": " + num(c.entry_bias_moving_s) +
                              ",\n  \"entry_bias_rest_s\": " + num(c.entry_bias_rest_s)
                        : std::string())
    << ",\n  \"moving_raw\": " << figuresJson(c.moving_raw)
    << ",\n  \"rest_raw\": " << figuresJson(c.rest_raw)
    << ",\n  \"moving_residual\": " << figuresJson(c.moving_residual)
    << ",\n  \"rest_residual\": " << figuresJson(c.rest_residual) << ",\n  \"passes\": " << c.passes
    << ",\n  \"within_bound\": " << c.within_bound << ",\n  \"strokes\": " << c.strokes << "\n}\n";
  return o.str();
}

void writeCalibration(const std::string& path, const ForwardCalibration& c) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::path(path).parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << calibrationJson(c);
    out.close();
    if (!out) throw CalibrationError(tmp + ": error: cannot write the calibration file");
  }
  fs::rename(tmp, path, ec);
  if (ec)
    throw CalibrationError(path + ": error: cannot write the calibration file (" + ec.message() +
                           ")");
}

void applyCalibration(const ForwardCalibration& c, ForwardModelConfig& config) {
  config.servo_lag_s = c.servo_lag_s;
  config.rest_arrival_early_s = c.rest_arrival_early_s;
  config.servo = c.servo;
  config.entry_bias_moving_s = c.entry_bias_moving_s;
  config.entry_bias_rest_s = c.entry_bias_rest_s;
}

}  // namespace coverbal::scheduler

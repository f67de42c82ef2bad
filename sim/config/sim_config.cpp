#include "sim/config/sim_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "shared/util/json.hpp"

#ifndef COVERBAL_SOURCE_DIR
#error "COVERBAL_SOURCE_DIR must be defined by the build"
#endif

namespace coverbal::sim {

namespace {

double number(const json::Value& obj, std::string_view key, double fallback, double lo, double hi,
              const std::string& what) {
  const json::Value* v = obj.find(key);
  if (!v) return fallback;
  const double x = v->asNumber(what);
  if (!std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream os;
    os << what << ": expected a number in [" << lo << ", " << hi << "], got " << x;
    throw json::Error(v->error(os.str()));
  }
  return x;
}

ServoTuning tuning(const json::Value& v, ServoTuning t, const std::string& what) {
  v.asObject(what);
  for (const auto& [k, _] : v.asObject(what))
    if (k != "bandwidth_hz" && k != "damping_ratio" && k != "velocity_feedforward" &&
        k != "integral_hz" && k != "torque_limit_scale" && k.rfind("_", 0) != 0)
      throw json::Error(v.find(k)->error(what + ": unknown member '" + k +
                                         "' (expected bandwidth_hz, damping_ratio, "
                                         "velocity_feedforward, integral_hz, torque_limit_scale)"));
  t.bandwidth_hz = number(v, "bandwidth_hz", t.bandwidth_hz, 0.1, 200.0, what + ".bandwidth_hz");
  t.damping_ratio =
      number(v, "damping_ratio", t.damping_ratio, 0.05, 10.0, what + ".damping_ratio");
  t.velocity_feedforward = number(v, "velocity_feedforward", t.velocity_feedforward, 0.0, 1.0,
                                  what + ".velocity_feedforward");
  t.integral_hz = number(v, "integral_hz", t.integral_hz, 0.0, 50.0, what + ".integral_hz");
  t.torque_limit_scale = number(v, "torque_limit_scale", t.torque_limit_scale, 1e-3, 1.0,
                                what + ".torque_limit_scale");
  return t;
}

}  // namespace

const char* integratorName(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kRungeKutta3:
      return "rk3";
    case IntegratorKind::kRungeKutta2:
      return "rk2";
    case IntegratorKind::kSemiExplicitEuler2:
      return "semi_explicit_euler2";
    case IntegratorKind::kVerlet:
      return "verlet";
  }
  return "?";
}

SimConfig parseSimConfig(const std::string& json_text, const std::string& source_name) {
  try {
    const json::Value root = json::parse(json_text, source_name);
    root.asObject("sim config");
    SimConfig c;
    c.source = source_name;
    if (const auto* in = root.find("integration")) {
      in->asObject("integration");
      if (const auto* k = in->find("integrator")) {
        const std::string& s = k->asString("integration.integrator");
        if (s == "rk3")
          c.integrator = IntegratorKind::kRungeKutta3;
        else if (s == "rk2")
          c.integrator = IntegratorKind::kRungeKutta2;
        else if (s == "semi_explicit_euler2")
          c.integrator = IntegratorKind::kSemiExplicitEuler2;
        else if (s == "verlet")
          c.integrator = IntegratorKind::kVerlet;
        else
          throw json::Error(
              k->error("integration.integrator: expected \"rk3\", \"rk2\", "
                       "\"semi_explicit_euler2\" or \"verlet\", got \"" +
                       s + "\""));
      }
      c.servo_rate_hz = number(*in, "servo_rate_hz", c.servo_rate_hz, 100.0, 100000.0,
                               "integration.servo_rate_hz");
      c.gravity_m_s2 =
          number(*in, "gravity_m_s2", c.gravity_m_s2, 0.0, 100.0, "integration.gravity_m_s2");
    }
    if (const auto* st = root.find("stops")) {
      st->asObject("stops");
      c.stop_frequency_hz =
          number(*st, "frequency_hz", c.stop_frequency_hz, 1.0, 10000.0, "stops.frequency_hz");
      c.stop_dissipation_s_rad = number(*st, "dissipation_s_rad", c.stop_dissipation_s_rad, 0.0,
                                        1000.0, "stops.dissipation_s_rad");
    }
    if (const auto* fr = root.find("friction")) {
      fr->asObject("friction");
      if (const auto* e = fr->find("enabled")) c.use_friction = e->asBool("friction.enabled");
      c.friction_smoothing_rad_s = number(*fr, "smoothing_rad_s", c.friction_smoothing_rad_s, 1e-4,
                                          10.0, "friction.smoothing_rad_s");
    }
    if (const auto* dr = root.find("drives")) {
      dr->asObject("drives");
      if (const auto* l = dr->find("command_latency_sync_periods")) {
        const auto n = l->asInt("drives.command_latency_sync_periods");
        if (n < 0 || n > 100)
          throw json::Error(l->error("drives.command_latency_sync_periods: expected 0..100"));
        c.command_latency_sync_periods = static_cast<int>(n);
      }
      c.velocity_filter_hz = number(*dr, "velocity_filter_hz", c.velocity_filter_hz, 1.0, 100000.0,
                                    "drives.velocity_filter_hz");
      if (const auto* a = dr->find("arm")) c.arm = tuning(*a, c.arm, "drives.arm");
      if (const auto* h = dr->find("hand")) c.hand = tuning(*h, c.hand, "drives.hand");
      if (const auto* h = dr->find("head")) c.head = tuning(*h, c.head, "drives.head");
      if (const auto* js = dr->find("joints"))
        for (const auto& [name, v] : js->asObject("drives.joints"))
          c.joint[name] = tuning(v, c.arm, "drives.joints." + name);
    }
    if (const auto* ip = root.find("initial_pose_rad"))
      for (const auto& [k, v] : ip->asObject("initial_pose_rad"))
        c.initial_pose_rad[k] = v.asNumber("initial_pose_rad." + k);
    return c;
  } catch (const json::Error& e) {
    throw SimConfigError(e.what());
  }
}

SimConfig loadSimConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SimConfigError(path + ": error: cannot open the sim config file");
  std::ostringstream text;
  text << in.rdbuf();
  return parseSimConfig(text.str(), path);
}

std::string defaultSimConfigPath() {
  return std::string(COVERBAL_SOURCE_DIR) + "/sim/config/default_sim.json";
}

std::string describe(const SimConfig& c) {
  std::ostringstream os;
  os.precision(17);
  auto t = [&](const ServoTuning& s) {
    os << "{\"bandwidth_hz\":" << s.bandwidth_hz << ",\"damping_ratio\":" << s.damping_ratio
       << ",\"velocity_feedforward\":" << s.velocity_feedforward
       << ",\"integral_hz\":" << s.integral_hz << ",\"torque_limit_scale\":" << s.torque_limit_scale
       << "}";
  };
  os << "{\"integrator\":\"" << integratorName(c.integrator)
     << "\",\"servo_rate_hz\":" << c.servo_rate_hz << ",\"gravity_m_s2\":" << c.gravity_m_s2
     << ",\"stop_frequency_hz\":" << c.stop_frequency_hz
     << ",\"stop_dissipation_s_rad\":" << c.stop_dissipation_s_rad
     << ",\"friction\":" << (c.use_friction ? "true" : "false")
     << ",\"friction_smoothing_rad_s\":" << c.friction_smoothing_rad_s
     << ",\"command_latency_sync_periods\":" << c.command_latency_sync_periods
     << ",\"velocity_filter_hz\":" << c.velocity_filter_hz << ",\"arm\":";
  t(c.arm);
  os << ",\"hand\":";
  t(c.hand);
  os << ",\"head\":";
  t(c.head);
  os << ",\"joints\":{";
  bool first = true;
  for (const auto& [name, s] : c.joint) {
    os << (first ? "" : ",") << json::quote(name) << ":";
    t(s);
    first = false;
  }
  os << "},\"initial_pose_rad\":{";
  first = true;
  for (const auto& [name, q] : c.initial_pose_rad) {
    os << (first ? "" : ",") << json::quote(name) << ":" << q;
    first = false;
  }
  os << "}}";
  return os.str();
}

}  // namespace coverbal::sim

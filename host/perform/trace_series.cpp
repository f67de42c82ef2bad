#include "host/perform/trace_series.hpp"

#include <algorithm>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string_view>

namespace coverbal::perform {

namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

double number(std::string_view s, const std::string& where) {
  if (s == "nan") return std::nan("");
  if (s == "inf") return HUGE_VAL;
  if (s == "-inf") return -HUGE_VAL;
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw std::runtime_error(where + ": error: expected a number, got '" + std::string(s) + "'");
  return v;
}

}  // namespace

TraceSeries readTraceSeries(const std::string& path, double limit_tolerance_rad,
                            const std::vector<std::string>& slewed_joints,
                            const std::vector<std::string>& actual_joints) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": error: cannot open the trace");
  TraceSeries ts;
  std::string line;
  int line_no = 0;
  std::map<std::string, std::size_t> col;
  std::vector<std::string> names;
  std::vector<std::pair<std::size_t, std::size_t>> ik_cmd;  // column pairs per joint
  std::vector<std::string> joint_names;
  std::size_t c_t = 0, c_valid = 0, c_sup = 0, c_drive = 0;
  std::array<std::size_t, 2> c_active{}, c_ref{}, c_act{};
  std::vector<std::pair<std::size_t, std::vector<double>*>> c_joint;  // act_<joint> columns
  std::string previous_state;
  bool in_episode = false;
  LimitEpisode episode;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      const std::string key = "# control_period_ns: ";
      if (line.rfind(key, 0) == 0)
        ts.control_period_ns = static_cast<std::int64_t>(number(line.substr(key.size()), where));
      continue;
    }
    const auto fields = split(line);
    if (col.empty()) {  // the column names
      for (std::size_t i = 0; i < fields.size(); ++i) {
        names.emplace_back(fields[i]);
        col[names.back()] = i;
      }
      auto need = [&](const std::string& name) {
        const auto it = col.find(name);
        if (it == col.end())
          throw std::runtime_error(where + ": error: the trace has no column '" + name + "'");
        return it->second;
      };
      c_t = need("t_s");
      c_valid = need("ref_valid");
      c_sup = need("supervisor");
      c_drive = need("drives");
      const char* side[2] = {"l", "r"};
      for (int s = 0; s < 2; ++s) {
        c_active[s] = need(std::string("ref_") + side[s] + "_active");
        c_ref[s] = need(std::string("ref_") + side[s] + "_px");
        c_act[s] = need(std::string("act_") + side[s] + "_wrist_px");
      }
      for (const auto& n : names)
        if (n.rfind("ik_", 0) == 0) {
          const std::string joint = n.substr(3);
          if (std::find(slewed_joints.begin(), slewed_joints.end(), joint) != slewed_joints.end())
            continue;
          ik_cmd.emplace_back(col[n], need("cmd_" + joint));
          joint_names.push_back(joint);
        }
      for (const auto& j : actual_joints) c_joint.emplace_back(need("act_" + j), &ts.q_act[j]);
      if (ts.control_period_ns <= 0)
        throw std::runtime_error(where + ": error: the trace header lacks control_period_ns");
      continue;
    }
    if (fields.size() != names.size())
      throw std::runtime_error(where + ": error: expected " + std::to_string(names.size()) +
                               " fields, got " + std::to_string(fields.size()));
    const double t = number(fields[c_t], where);
    ts.t_s.push_back(t);
    ts.ref_valid.push_back(number(fields[c_valid], where) != 0.0);
    for (int s = 0; s < 2; ++s) {
      ts.ref_active[s].push_back(number(fields[c_active[s]], where) != 0.0);
      Eigen::Vector3d r, a;
      for (int i = 0; i < 3; ++i) {
        r[i] = number(fields[c_ref[s] + static_cast<std::size_t>(i)], where);
        a[i] = number(fields[c_act[s] + static_cast<std::size_t>(i)], where);
      }
      ts.p_ref_W[s].push_back(r);
      ts.p_act_W[s].push_back(a);
    }
    ts.drive_return.push_back(static_cast<int>(number(fields[c_drive], where)));
    for (auto& [c, series] : c_joint) series->push_back(number(fields[c], where));
    const std::string state(fields[c_sup]);
    if (state != previous_state || ts.t_s.size() == 1) {
      ts.supervisor_events.push_back({t, previous_state, state});
      previous_state = state;
    }
    // Limits: where both IK and command are known and differ.
    double worst = 0.0;
    std::size_t worst_j = 0;
    for (std::size_t j = 0; j < ik_cmd.size(); ++j) {
      const double ik = number(fields[ik_cmd[j].first], where);
      const double cmd = number(fields[ik_cmd[j].second], where);
      if (std::isfinite(ik) && std::isfinite(cmd) && std::abs(ik - cmd) > worst) {
        worst = std::abs(ik - cmd);
        worst_j = j;
      }
    }
    if (worst > limit_tolerance_rad) {
      ++ts.limited_ticks;
      if (!in_episode) {
        episode = LimitEpisode{t, t, 0, joint_names[worst_j], 0.0};
        in_episode = true;
      }
      episode.t_end_s = t;
      ++episode.ticks;
      if (worst > episode.max_difference_rad) {
        episode.max_difference_rad = worst;
        episode.joint = joint_names[worst_j];
      }
    } else if (in_episode) {
      ts.limit_episodes.push_back(episode);
      in_episode = false;
    }
  }
  if (in_episode) ts.limit_episodes.push_back(episode);
  if (col.empty()) throw std::runtime_error(path + ": error: the trace has no column names");
  return ts;
}

}  // namespace coverbal::perform

// Helpers of the sim-in-loop tests: temp paths, the reference setup, trace columns by name and the
// built-in reference motions placed at the robot's rest pose.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sim/harness/sim_harness.hpp"

namespace coverbal::sim::testing {

inline SimSetup referenceSetup(DriveBackend backend = DriveBackend::kCia402) {
  SimSetup s;
  s.urdf_path = config::referenceUrdfPath();
  s.hardware_path = config::referenceHardwarePath();
  s.config = loadSimConfig(defaultSimConfigPath());
  s.backend = backend;
  return s;
}

inline std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("coverbal_sim_" + name + "_" + std::to_string(::getpid()) + ".csv"))
      .string();
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Columns of a trace by name (data rows only).
inline std::map<std::string, std::vector<std::string>> readColumns(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<std::string>> cols;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (names.empty()) {
      names = cells;
      continue;
    }
    for (std::size_t i = 0; i < names.size() && i < cells.size(); ++i)
      cols[names[i]].push_back(cells[i]);
  }
  return cols;
}

inline std::vector<double> numbers(const std::vector<std::string>& v) {
  std::vector<double> out;
  out.reserve(v.size());
  for (const auto& s : v) out.push_back(std::stod(s));
  return out;
}

inline ReferenceMotion motionFor(const SimHarness& h, ReferenceMotion::Kind kind) {
  ReferenceMotion m;
  m.kind = kind;
  model::ArmData d;
  for (int s = 0; s < 2; ++s) {
    const model::ArmChain& c = h.model().arm(static_cast<model::Side>(s));
    model::ArmJoints q;
    for (int i = 0; i < model::kArmDof; ++i)
      q[i] = h.initialPose()[static_cast<std::size_t>(c.joint_index[i])];
    model::forwardKinematics(c, q, d);
    (s == 0 ? m.p_W_rest_left : m.p_W_rest_right) = d.X_WT.translation();
    (s == 0 ? m.R_W_rest_left : m.R_W_rest_right) = Eigen::Quaterniond(d.X_WT.linear());
  }
  return m;
}

}  // namespace coverbal::sim::testing

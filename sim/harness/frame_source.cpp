#include "sim/harness/frame_source.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace coverbal::sim {

FunctionFrameSource::FunctionFrameSource(std::string description, double rate_hz, double duration_s,
                                         Function f, const void* params)
    : description_(std::move(description)),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))),
      end_ns_(static_cast<std::int64_t>(std::llround(duration_s * 1e9))),
      f_(f),
      params_(params) {
  if (!(rate_hz > 0.0) || period_ns_ <= 0)
    throw std::invalid_argument("frame source: rate must be > 0 Hz");
}

bool FunctionFrameSource::next(frames::TaskFrame& out) {
  const std::int64_t t_ns = static_cast<std::int64_t>(sequence_) * period_ns_;
  if (t_ns > end_ns_) return false;
  out = frames::TaskFrame{};
  out.utterance_id = 1;
  out.sequence = sequence_++;
  out.plan_time_ns = t_ns;
  f_(1e-9 * static_cast<double>(t_ns), params_, out);
  return true;
}

namespace {

void referenceAt(double t, const void* p, frames::TaskFrame& f) {
  const ReferenceMotion& m = *static_cast<const ReferenceMotion*>(p);
  for (int s = 0; s < 2; ++s) {
    frames::ArmGoal& g = f.arm[static_cast<std::size_t>(s)];
    g.active = true;
    g.p_WH = s == 0 ? m.p_W_rest_left : m.p_W_rest_right;
    g.R_WH = s == 0 ? m.R_W_rest_left : m.R_W_rest_right;
    g.w_position = 1.0;
    g.w_orientation_H = Eigen::Vector3d::Zero();  // position only: a 5-DOF arm's task
  }
  switch (m.kind) {
    case ReferenceMotion::Kind::kHold:
      break;
    case ReferenceMotion::Kind::kStep:
      if (t >= m.step_at_s) {
        // Minimum jerk: s(u) = 10u^3 - 15u^4 + 6u^5, u in [0, 1]; peak speed 1.875 |step| / T.
        const double u =
            m.step_duration_s > 0.0 ? std::min(1.0, (t - m.step_at_s) / m.step_duration_s) : 1.0;
        f.arm[1].p_WH += u * u * u * (10.0 - 15.0 * u + 6.0 * u * u) * m.step_m;
      }
      break;
    case ReferenceMotion::Kind::kCircle: {
      // Ease in over the first period so the reference starts at rest on the circle's edge.
      const double w = 6.283185307179586 / m.circle_period_s;
      const double ramp = std::min(1.0, t / m.circle_period_s);
      for (int s = 0; s < 2; ++s) {
        const double sign = s == 0 ? 1.0 : -1.0;
        Eigen::Vector3d c = m.circle_centre_offset_m;
        c.y() *= sign;
        const Eigen::Vector3d offset =
            ramp *
            (c + m.circle_radius_m * Eigen::Vector3d(std::cos(w * t) - 1.0, 0.0, std::sin(w * t)));
        f.arm[static_cast<std::size_t>(s)].p_WH += offset;
      }
      break;
    }
  }
}

}  // namespace

std::unique_ptr<FrameSource> makeReferenceSource(const ReferenceMotion& motion, double rate_hz,
                                                 double duration_s) {
  std::ostringstream d;
  d.precision(6);
  switch (motion.kind) {
    case ReferenceMotion::Kind::kHold:
      d << "hold (both wrists at rest)";
      break;
    case ReferenceMotion::Kind::kStep:
      d << "step of the right wrist by (" << motion.step_m.x() << ", " << motion.step_m.y() << ", "
        << motion.step_m.z() << ") m at " << motion.step_at_s << " s over "
        << motion.step_duration_s << " s (minimum jerk)";
      break;
    case ReferenceMotion::Kind::kCircle:
      d << "circle r " << motion.circle_radius_m << " m, period " << motion.circle_period_s
        << " s, both wrists";
      break;
  }
  d << ", " << rate_hz << " Hz frames";
  return std::make_unique<FunctionFrameSource>(d.str(), rate_hz, duration_s, &referenceAt, &motion);
}

bool parseReferenceKind(const std::string& name, ReferenceMotion::Kind& out) {
  if (name == "hold")
    out = ReferenceMotion::Kind::kHold;
  else if (name == "step")
    out = ReferenceMotion::Kind::kStep;
  else if (name == "circle")
    out = ReferenceMotion::Kind::kCircle;
  else
    return false;
  return true;
}

CsvFrameSource::CsvFrameSource(const std::string& path) : path_(path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": error: cannot open the frame file");
  std::string line;
  int line_no = 0;
  std::map<std::string, std::size_t> col;
  std::vector<std::string> cells;
  auto split = [&](const std::string& s) {
    cells.clear();
    std::string cell;
    std::istringstream ss(s);
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    split(line);
    if (col.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i) col[cells[i]] = i;
      for (const char* need : {"ref_plan_time_s", "ref_l_px", "ref_r_px"})
        if (!col.count(need))
          throw std::runtime_error(path + ":" + std::to_string(line_no) + ": error: no column '" +
                                   need +
                                   "' (expected the reference columns of a coverbal-sim trace)");
      continue;
    }
    auto num = [&](const std::string& name, double fallback) {
      auto it = col.find(name);
      if (it == col.end()) return fallback;
      if (it->second >= cells.size())
        throw std::runtime_error(path + ":" + std::to_string(line_no) +
                                 ": error: row has too few columns");
      const std::string& c = cells[it->second];
      double v = 0.0;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      if (r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v))
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": error: column '" + name +
                                 "': expected a finite number, got '" + c + "'");
      return v;
    };
    if (num("ref_valid", 1.0) == 0.0) continue;
    frames::TaskFrame f;
    f.utterance_id = static_cast<std::uint64_t>(num("ref_utterance", 1.0));
    f.sequence = static_cast<std::uint32_t>(frames_.size());
    f.plan_time_ns = static_cast<std::int64_t>(std::llround(num("ref_plan_time_s", 0.0) * 1e9));
    if (!frames_.empty() && f.plan_time_ns <= frames_.back().plan_time_ns)
      continue;  // a trace repeats frames per tick
    for (int s = 0; s < 2; ++s) {
      const std::string p = std::string("ref_") + (s == 0 ? "l" : "r") + "_";
      frames::ArmGoal& g = f.arm[static_cast<std::size_t>(s)];
      g.active = num(p + "active", 1.0) != 0.0;
      const double hand = num(p + "hand", 0.0);
      g.hand = hand == 1.0   ? frames::HandShape::kClosed
               : hand == 2.0 ? frames::HandShape::kPointing
                             : frames::HandShape::kOpen;
      g.p_WH = Eigen::Vector3d(num(p + "px", 0.0), num(p + "py", 0.0), num(p + "pz", 0.0));
      g.R_WH = Eigen::Quaterniond(num(p + "qw", 1.0), num(p + "qx", 0.0), num(p + "qy", 0.0),
                                  num(p + "qz", 0.0));
      if (g.R_WH.norm() < 1e-6)
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": error: zero quaternion");
      g.R_WH.normalize();
    }
    f.gaze_active = num("ref_gaze_active", 0.0) != 0.0;
    f.p_WG =
        Eigen::Vector3d(num("ref_gaze_x", 1.0), num("ref_gaze_y", 0.0), num("ref_gaze_z", 0.6));
    frames_.push_back(f);
  }
  if (frames_.empty()) throw std::runtime_error(path + ": error: no frames in the file");
}

bool CsvFrameSource::next(frames::TaskFrame& out) {
  if (index_ >= frames_.size()) return false;
  out = frames_[index_++];
  return true;
}

}  // namespace coverbal::sim

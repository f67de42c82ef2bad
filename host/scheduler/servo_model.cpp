#include "host/scheduler/servo_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coverbal::scheduler {

namespace {

// Linear interpolation of a segment onto the grid t0 + k dt.
void resample(const ServoSegment& s, double dt, std::vector<Eigen::Vector3d>& x,
              std::vector<Eigen::Vector3d>& y) {
  x.clear();
  y.clear();
  if (s.t_s.size() < 2) return;
  std::size_t i = 0;
  for (double t = s.t_s.front(); t <= s.t_s.back(); t += dt) {
    while (i + 2 < s.t_s.size() && s.t_s[i + 1] < t) ++i;
    const double span = s.t_s[i + 1] - s.t_s[i];
    const double w = span > 0.0 ? std::clamp((t - s.t_s[i]) / span, 0.0, 1.0) : 0.0;
    x.push_back((1.0 - w) * s.command_W[i] + w * s.command_W[i + 1]);
    y.push_back((1.0 - w) * s.actual_W[i] + w * s.actual_W[i + 1]);
  }
}

struct Grid {
  std::vector<Eigen::Vector3d> x, y;
};

double freeRunSquaredError(const ServoModel& m, const std::vector<Grid>& grids,
                           std::size_t* samples) {
  double sum = 0.0;
  std::size_t n = 0;
  std::vector<Eigen::Vector3d> sim;
  for (const Grid& g : grids) {
    simulateServo(m, g.x, sim);
    for (std::size_t k = 0; k < sim.size(); ++k) {
      const double e = (sim[k] - g.y[k]).squaredNorm();
      if (!std::isfinite(e)) return std::numeric_limits<double>::infinity();
      sum += e;
      ++n;
    }
  }
  if (samples) *samples = n;
  return sum;
}

}  // namespace

void simulateServo(const ServoModel& m, std::span<const Eigen::Vector3d> x,
                   std::vector<Eigen::Vector3d>& y) {
  y.assign(x.size(), Eigen::Vector3d::Zero());
  resimulateServo(m, x, y, 0);
}

void resimulateServo(const ServoModel& m, std::span<const Eigen::Vector3d> x,
                     std::vector<Eigen::Vector3d>& y, std::size_t from) {
  if (y.size() != x.size())
    throw std::invalid_argument("resimulateServo: the response must have the command's length");
  if (x.empty()) return;
  const int na = static_cast<int>(m.a.size()), nb = static_cast<int>(m.b.size());
  // Before x[0] everything rests at x[0].
  auto xs = [&](long k) { return x[static_cast<std::size_t>(std::max<long>(k, 0))]; };
  for (long k = static_cast<long>(from); k < static_cast<long>(x.size()); ++k) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 1; i <= na; ++i)
      v += m.a[static_cast<std::size_t>(i - 1)] *
           (k - i >= 0 ? y[static_cast<std::size_t>(k - i)] : x[0]);
    for (int j = 0; j < nb; ++j)
      v += m.b[static_cast<std::size_t>(j)] * xs(k - m.delay_samples - j);
    y[static_cast<std::size_t>(k)] = v;
  }
}

bool servoModelUsable(const ServoModel& m) {
  if (!m.valid() || !(m.dt_s > 0.0) || m.delay_samples < 0) return false;
  for (double v : m.a)
    if (!std::isfinite(v)) return false;
  for (double v : m.b)
    if (!std::isfinite(v)) return false;
  // A unit step, held 10 s: the response must settle at 1 (stable, unit gain).
  const auto n = static_cast<std::size_t>(std::ceil(10.0 / m.dt_s)) + 2;
  std::vector<Eigen::Vector3d> x(n, Eigen::Vector3d::Ones()), y;
  x[0].setZero();
  simulateServo(m, x, y);
  return y.back().allFinite() && std::abs(y.back().x() - 1.0) < 1e-3;
}

ServoFit fitServoModel(std::span<const ServoSegment> segments, int na, int nb, double dt_s,
                       double max_delay_s) {
  if (na < 1 || nb < 1 || !(dt_s > 0.0))
    throw std::invalid_argument("servo model: na, nb >= 1 and dt > 0 required");
  std::vector<Grid> grids;
  std::size_t total = 0;
  double travel_m = 0.0;
  for (const auto& s : segments) {
    if (s.t_s.size() != s.command_W.size() || s.t_s.size() != s.actual_W.size())
      throw std::invalid_argument("servo model: a segment's series differ in length");
    Grid g;
    resample(s, dt_s, g.x, g.y);
    if (g.x.size() < 20) continue;
    for (std::size_t k = 1; k < g.x.size(); ++k) travel_m += (g.x[k] - g.x[k - 1]).norm();
    // Identified on the increments: the model is linear, so it maps command increments to
    // executed increments as it maps positions, and a static offset between the two (the
    // residual of an orientation the arm cannot hold, a few mm of sag) drops out instead of
    // being fitted as slow dynamics.
    for (std::size_t k = g.x.size() - 1; k > 0; --k) {
      g.x[k] -= g.x[k - 1];
      g.y[k] -= g.y[k - 1];
    }
    g.x[0].setZero();
    g.y[0].setZero();
    total += g.x.size();
    grids.push_back(std::move(g));
  }
  // A few decimetres of commanded motion at least: too little motion identifies noise.
  if (grids.empty() || travel_m < 0.2)
    throw std::invalid_argument(
        "servo model: the calibration runs hold too little commanded wrist motion (" +
        std::to_string(travel_m) + " m) to identify the robot's response");
  const int p = na + nb - 1;  // a_1..a_na, b_1..b_{nb-1}; b_0 from the unit gain
  const int max_d = static_cast<int>(std::floor(max_delay_s / dt_s));
  ServoFit best;
  double best_err = std::numeric_limits<double>::infinity();
  for (int d = 0; d <= max_d; ++d) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(p, p);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p);
    Eigen::VectorXd f(p);
    const int k0 = std::max(na, d + nb - 1);
    for (const Grid& g : grids) {
      for (int k = k0; k < static_cast<int>(g.x.size()); ++k) {
        const auto K = static_cast<std::size_t>(k);
        for (int axis = 0; axis < 3; ++axis) {
          const double xd = g.x[K - static_cast<std::size_t>(d)][axis];
          // y[k] − x[k−d] = Σ a_i (y[k−i] − x[k−d]) + Σ_{j≥1} b_j (x[k−d−j] − x[k−d])
          for (int i = 1; i <= na; ++i) f[i - 1] = g.y[K - static_cast<std::size_t>(i)][axis] - xd;
          for (int j = 1; j < nb; ++j)
            f[na + j - 1] = g.x[K - static_cast<std::size_t>(d + j)][axis] - xd;
          const double z = g.y[K][axis] - xd;
          A.noalias() += f * f.transpose();
          rhs.noalias() += z * f;
        }
      }
    }
    const Eigen::VectorXd theta = A.ldlt().solve(rhs);
    if (!theta.allFinite()) continue;
    ServoModel m;
    m.dt_s = dt_s;
    m.delay_samples = d;
    m.a.assign(theta.data(), theta.data() + na);
    m.b.assign(1, 0.0);
    for (int j = 1; j < nb; ++j) m.b.push_back(theta[na + j - 1]);
    double sum = 0.0;
    for (double v : m.a) sum += v;
    for (int j = 1; j < nb; ++j) sum += m.b[static_cast<std::size_t>(j)];
    m.b[0] = 1.0 - sum;
    if (!servoModelUsable(m)) continue;
    std::size_t n = 0;
    const double err = freeRunSquaredError(m, grids, &n);
    if (err < best_err) {
      best_err = err;
      best.model = m;
      best.samples = n;
      best.rms_m = n ? std::sqrt(err / static_cast<double>(n)) : 0.0;
    }
  }
  if (!best.model.valid())
    throw std::invalid_argument(
        "servo model: no stable response model fits the calibration runs (" +
        std::to_string(total) + " samples)");
  return best;
}

std::optional<double> predictedEntry(const ServoModel& m, std::span<const Eigen::Vector3d> x,
                                     double t0_s, double from_s, const Eigen::Vector3d& p_W,
                                     double radius_m) {
  std::vector<Eigen::Vector3d> y;
  simulateServo(m, x, y);
  double previous = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = t0_s + static_cast<double>(k) * m.dt_s;
    const double d = (y[k] - p_W).norm();
    if (t >= from_s && d <= radius_m) {
      if (k == 0 || !std::isfinite(previous) || previous <= d) return t;
      // Between the samples the distance is taken as linear.
      return t - m.dt_s * (radius_m - d) / (previous - d);
    }
    previous = d;
  }
  return std::nullopt;
}

}  // namespace coverbal::scheduler

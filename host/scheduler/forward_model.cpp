#include "host/scheduler/forward_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <stdexcept>

namespace coverbal::scheduler {

double minimumJerkDuration(double distance_rad, double velocity_limit_rad_s,
                           double acceleration_limit_rad_s2) {
  const double d = std::fabs(distance_rad);
  if (d == 0.0) return 0.0;
  if (!(velocity_limit_rad_s > 0.0) || !(acceleration_limit_rad_s2 > 0.0))
    throw std::invalid_argument("minimumJerkDuration: limits must be positive");
  // Peak velocity of s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ is 1.875 d/T, peak acceleration 10/√3 d/T².
  const double t_velocity = 1.875 * d / velocity_limit_rad_s;
  const double t_acceleration = std::sqrt(10.0 / std::sqrt(3.0) * d / acceleration_limit_rad_s2);
  return std::max(t_velocity, t_acceleration);
}

ForwardModel::ForwardModel(const model::RobotModel& model, ForwardModelConfig config)
    : model_(&model), config_(config) {
  if (!(config_.limit_fraction > 0.0 && config_.limit_fraction <= 1.0))
    throw std::invalid_argument("forward model: limit_fraction must be in (0, 1]");
  if (config_.path_samples < 8 || !(config_.max_preparation_s > config_.min_preparation_s))
    throw std::invalid_argument(
        "forward model: path_samples must be >= 8 and max_preparation_s > min_preparation_s");
  setServoLag(config_.servo_lag_s);
  // Continuation along the path, as the target tracks: no restarts from other seeds (they
  // would jump branches), and the orientation the arm cannot meet does not count as failing.
  ik::IkConfig c = config_.tracking_ik;
  c.solve_restarts = 0;
  c.solve_orientation_tolerance_rad = 3.2;
  tracking_ = std::make_shared<const ik::IkSolver>(model, c);
}

std::pair<double, double> ForwardModel::usableLimits(model::Side side, int j) const {
  const model::ArmChain& chain = model_->arm(side);
  const model::JointLimits& lim =
      model_->joints()[static_cast<std::size_t>(chain.joint_index[static_cast<std::size_t>(j)])]
          .limits;
  return {config_.limit_fraction * lim.velocity_rad_s,
          config_.limit_fraction * lim.acceleration_rad_s2};
}

double ForwardModel::trackedArmDuration(const ArmMove& m, const model::ArmJoints& other_q,
                                        double at_least_s) const {
  const ik::IkSolver& solver = *tracking_;
  const std::size_t su = static_cast<std::size_t>(model::index(m.side));
  ik::IkData data(*model_);
  data.q_arm[su] = m.q_from;
  data.q_arm[1 - su] = other_q;
  const int n = config_.path_samples;
  std::vector<model::ArmJoints> q(static_cast<std::size_t>(n) + 1);
  q[0] = m.q_from;
  ik::ArmTarget t;
  t.w_orientation_H = m.w_orientation_H;
  for (int i = 1; i <= n; ++i) {
    const double tau = static_cast<double>(i) / n;
    const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    t.p_WH = m.p_from_W + s * (m.p_to_W - m.p_from_W);
    t.R_WH = m.R_from_W.slerp(s, m.R_to_W);
    solver.updateKinematics(data);
    solver.solveArm(m.side, t, data);  // from the previous sample's solution
    q[static_cast<std::size_t>(i)] = data.q_arm[su];
  }
  // Joint speed and acceleration per unit of normalised time τ = t / T: the move needs
  // T ≥ |q'| / v_max and T ≥ √(|q''| / a_max).
  const double T = std::max(std::max(at_least_s, config_.min_preparation_s),
                            timeScale(m.side, q, 1.0 / n, 1, config_.limit_fraction));
  return std::min(T, config_.max_preparation_s);
}

double ForwardModel::timeScale(model::Side side, const std::vector<model::ArmJoints>& q, double h,
                               std::size_t stride, double fraction) const {
  const std::size_t n = q.size(), m = stride;
  const double step = h * static_cast<double>(m);
  double scale = 0.0;
  for (int j = 0; j < model::kArmDof; ++j) {
    const model::JointLimits& lim =
        model_
            ->joints()[static_cast<std::size_t>(
                model_->arm(side).joint_index[static_cast<std::size_t>(j)])]
            .limits;
    const double v_max = fraction * lim.velocity_rad_s, a_max = fraction * lim.acceleration_rad_s2;
    for (std::size_t i = m; i + m < n; ++i) {
      const double dq = (q[i + m][j] - q[i - m][j]) / (2.0 * step);
      const double ddq = (q[i + m][j] - 2.0 * q[i][j] + q[i - m][j]) / (step * step);
      if (v_max > 0.0) scale = std::max(scale, std::abs(dq) / v_max);
      if (a_max > 0.0) scale = std::max(scale, std::sqrt(std::abs(ddq) / a_max));
    }
  }
  return scale;
}

double ForwardModel::pathSpeedMargin(model::Side side, std::span<const Eigen::Vector3d> p_W,
                                     std::span<const Eigen::Quaterniond> R_W,
                                     const Eigen::Vector3d& w_orientation_H,
                                     const model::ArmJoints& q_start,
                                     const model::ArmJoints& other_q, double duration_s,
                                     double fraction) const {
  const std::size_t n = p_W.size();
  if (n < 3 || R_W.size() != n || !(duration_s > 0.0) || !(fraction > 0.0))
    throw std::invalid_argument(
        "pathSpeedMargin: needs >= 3 poses with orientations, a duration > 0 and a fraction > 0");
  const ik::IkSolver& solver = *tracking_;
  const std::size_t su = static_cast<std::size_t>(model::index(side));
  ik::IkData data(*model_);
  data.q_arm[su] = q_start;
  data.q_arm[1 - su] = other_q;
  std::vector<model::ArmJoints> q(n);
  ik::ArmTarget t;
  t.w_orientation_H = w_orientation_H;
  for (std::size_t i = 0; i < n; ++i) {
    t.p_WH = p_W[i];
    t.R_WH = R_W[i];
    solver.updateKinematics(data);
    solver.solveArm(side, t, data);  // from the previous sample's solution
    q[i] = data.q_arm[su];
  }
  // Differences over a stride of samples at least kMinStencilFraction of the path apart: the
  // IK's per-sample convergence residual (~1e-4 rad) over a 5 ms step would read as tens of
  // rad/s² of acceleration that no joint makes.
  constexpr double kMinStencilFraction = 1.0 / 30.0;
  const std::size_t m = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(kMinStencilFraction * static_cast<double>(n - 1))));
  if (n < 2 * m + 1) throw std::invalid_argument("pathSpeedMargin: too few poses for the stencil");
  // Time-scaling by k multiplies the joints' speeds by k and accelerations by k².
  const double scale = timeScale(side, q, duration_s / static_cast<double>(n - 1), m, fraction);
  return scale > 0.0 ? 1.0 / scale : std::numeric_limits<double>::infinity();
}

double ForwardModel::jointMoveDuration(model::Side side, const model::ArmJoints& q_from,
                                       const model::ArmJoints& q_to,
                                       const model::ArmJoints& qdot_end, double at_least_s) const {
  // Per joint q(τ) = q0 + Δ h(τ) + c g(τ) with c = q̇_end T (motor/joint_move.hpp): speed
  // Δ h'(τ)/T + q̇_end g'(τ), acceleration Δ h''(τ)/T² + q̇_end g''(τ)/T. In x = 1/T both are 0
  // at x = 0 apart from the speed's second term, so each sample's limit holds from x = 0 up to
  // the first x where it is met: in closed form, the shortest T of a sample is 1/that x, and
  // the move's the largest over joints and samples (what a bisection on T converges to).
  // Non-finite joints (a failed solve upstream) would drop out of every comparison below and
  // leave the shortest preparation: the longest is the safe answer.
  if (!q_from.allFinite() || !q_to.allFinite() || !qdot_end.allFinite())
    return std::max(config_.max_preparation_s, std::max(at_least_s, config_.min_preparation_s));
  const model::ArmJoints delta = q_to - q_from;
  constexpr int kSamples = 64;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Smallest x > 0 with a x² + b x + c = 0 (kInf if none).
  auto firstRoot = [](double a, double b, double c) {
    double x = kInf;
    auto take = [&](double r) {
      if (r > 0.0 && r < x) x = r;
    };
    if (a == 0.0) {
      if (b != 0.0) take(-c / b);
      return x;
    }
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return x;
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    take(q / a);
    if (q != 0.0) take(c / q);
    return x;
  };
  double shortest = 0.0;
  for (int j = 0; j < model::kArmDof; ++j) {
    const auto [v_max, a_max] = usableLimits(side, j);
    for (int i = 0; i <= kSamples; ++i) {
      const double t = static_cast<double>(i) / kSamples, t2 = t * t, t3 = t2 * t;
      const double dh = 30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2;
      const double ddh = 60.0 * t - 180.0 * t2 + 120.0 * t3;
      const double dg = -12.0 * t2 + 28.0 * t3 - 15.0 * t2 * t2;
      const double ddg = -24.0 * t + 84.0 * t2 - 60.0 * t3;
      if (v_max > 0.0) {
        // |a x + b| <= v_max with a = Δ h', b = q̇_end g' (this term does not fall with T).
        const double a = delta[j] * dh, b = qdot_end[j] * dg;
        if (std::abs(b) > v_max) return config_.max_preparation_s;
        if (a != 0.0) {
          const double room = v_max - std::copysign(1.0, a) * b;
          if (!(room > 0.0)) return config_.max_preparation_s;
          shortest = std::max(shortest, std::abs(a) / room);
        }
      }
      if (a_max > 0.0) {
        // |a x² + b x| <= a_max with a = Δ h'', b = q̇_end g'': 0 at x = 0, first met at the
        // smallest positive root of either sign.
        const double a = delta[j] * ddh, b = qdot_end[j] * ddg;
        const double x = std::min(firstRoot(a, b, -a_max), firstRoot(a, b, a_max));
        if (x < kInf) shortest = std::max(shortest, 1.0 / x);
      }
    }
  }
  const double lo = std::max(at_least_s, config_.min_preparation_s);
  return std::clamp(shortest, lo, std::max(lo, config_.max_preparation_s));
}

void ForwardModel::setServoLag(double lag_s) {
  if (!(lag_s >= 0.0 && lag_s < 1.0))
    throw std::invalid_argument("forward model: servo lag must be in [0, 1) s, got " +
                                std::to_string(lag_s));
  config_.servo_lag_s = lag_s;
}

double ForwardModel::movementDuration(std::span<const double> q_from_rad,
                                      std::span<const double> q_to_rad) const {
  const auto& joints = model_->joints();
  if (q_from_rad.size() != joints.size() || q_to_rad.size() != joints.size())
    throw std::invalid_argument("forward model: joint vectors must have " +
                                std::to_string(joints.size()) + " entries");
  double t = 0.0;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const auto& l = joints[i].limits;
    t = std::max(t, minimumJerkDuration(q_to_rad[i] - q_from_rad[i],
                                        config_.limit_fraction * l.velocity_rad_s,
                                        config_.limit_fraction * l.acceleration_rad_s2));
  }
  return std::max(t, config_.min_preparation_s);
}

double estimateServoLag(std::span<const double> t_s, std::span<const double> reference,
                        std::span<const double> actual, int axes, double max_lag_s) {
  const std::size_t n = t_s.size();
  if (axes <= 0 || reference.size() != n * static_cast<std::size_t>(axes) ||
      actual.size() != reference.size())
    throw std::invalid_argument("estimateServoLag: series sizes do not match");
  if (n < 3) throw std::invalid_argument("estimateServoLag: need at least 3 samples");
  const double dt = (t_s[n - 1] - t_s[0]) / static_cast<double>(n - 1);
  if (!(dt > 0.0)) throw std::invalid_argument("estimateServoLag: time must increase");
  const std::size_t max_shift =
      std::min<std::size_t>(n / 2, static_cast<std::size_t>(std::floor(max_lag_s / dt)));
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_shift = 0;
  const std::size_t a = static_cast<std::size_t>(axes);
  for (std::size_t k = 0; k <= max_shift; ++k) {
    // actual(t + k dt) ≈ reference(t)
    double err = 0.0;
    for (std::size_t i = 0; i + k < n; ++i)
      for (std::size_t j = 0; j < a; ++j) {
        const double e = actual[(i + k) * a + j] - reference[i * a + j];
        err += e * e;
      }
    err /= static_cast<double>(n - k);
    if (err < best) {
      best = err;
      best_shift = k;
    }
  }
  return static_cast<double>(best_shift) * dt;
}

}  // namespace coverbal::scheduler

#include "shared/limits/joint_limiter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace coverbal::limits {
namespace {

// Largest speed v >= 0 toward a bound at distance dist >= 0 with q_prev + v dt + v^2/(2a) <= bound.
double brakingSpeed(double dist, double a, double dt) {
  if (!(dist > 0.0)) return 0.0;
  return a * (-dt + std::sqrt(dt * dt + 2.0 * dist / a));
}

}  // namespace

JointLimiter::JointLimiter(const model::RobotModel& model, double margin, double velocity_scale) {
  if (model.numJoints() > kMaxJoints)
    throw std::invalid_argument("JointLimiter: more than " + std::to_string(kMaxJoints) +
                                " joints");
  if (!(margin >= 0.0))
    throw std::invalid_argument("JointLimiter: position margin must be >= 0 rad");
  if (!(velocity_scale > 0.0 && velocity_scale <= 1.0))
    throw std::invalid_argument("JointLimiter: velocity scale must be in (0, 1]");
  n_ = model.numJoints();
  for (int i = 0; i < n_; ++i) {
    const model::Joint& j = model.joints()[static_cast<std::size_t>(i)];
    JointLimit& l = limits_[static_cast<std::size_t>(i)];
    l.lower_rad = j.limits.lower_rad + margin;
    l.upper_rad = j.limits.upper_rad - margin;
    l.velocity_rad_s = j.limits.velocity_rad_s * velocity_scale;
    l.acceleration_rad_s2 = j.limits.acceleration_rad_s2;
    if (!(l.lower_rad < l.upper_rad))
      throw std::invalid_argument("JointLimiter: margin " + std::to_string(margin) +
                                  " rad leaves no range for '" + j.name + "'");
    if (!(l.velocity_rad_s > 0.0) || !(l.acceleration_rad_s2 > 0.0))
      throw std::invalid_argument("JointLimiter: joint '" + j.name +
                                  "' needs velocity and acceleration limits > 0");
  }
}

void JointLimiter::reset(const double* q_rad, LimiterState& s) const {
  s.n = n_;
  for (int i = 0; i < n_; ++i) {
    const JointLimit& l = limits_[static_cast<std::size_t>(i)];
    const double q = q_rad[i];
    // A non-finite measurement cannot be a reference: take the nearest bound's middle.
    s.q_rad[static_cast<std::size_t>(i)] = std::isfinite(q) ? q : 0.5 * (l.lower_rad + l.upper_rad);
    s.v_rad_s[static_cast<std::size_t>(i)] = 0.0;
  }
}

int JointLimiter::step(const double* target_rad, double dt, LimiterState& s, double cap,
                       std::uint32_t approach_mask, std::uint32_t* changed_mask) const {
  int changed = 0;
  std::uint32_t mask = 0;
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const JointLimit& l = limits_[k];
    const double q0 = s.q_rad[k];
    const double v0 = s.v_rad_s[k];
    const double a = l.acceleration_rad_s2;
    // Position box; a previous command outside it (start-up) widens it so nothing jumps.
    const double lo = std::min(l.lower_rad, q0);
    const double hi = std::max(l.upper_rad, q0);
    double vmax = l.velocity_rad_s;
    if (cap > 0.0) vmax = std::min(vmax, cap);
    // Feasible velocity window.
    double v_hi = std::min({vmax, v0 + a * dt, brakingSpeed(hi - q0, a, dt)});
    double v_lo = std::max({-vmax, v0 - a * dt, -brakingSpeed(q0 - lo, a, dt)});
    if (v_lo > v_hi) {
      // Only reachable from an inconsistent previous state (e.g. the velocity cap just dropped
      // below the current speed): decelerate as hard as allowed, toward zero.
      const double v = v0 > 0.0 ? std::max(v0 - a * dt, 0.0) : std::min(v0 + a * dt, 0.0);
      v_lo = v_hi = v;
    }
    const double t = target_rad[i];
    double v_req;
    if (!std::isfinite(t)) {
      v_req = 0.0;  // hold
    } else {
      const double tc = std::clamp(t, l.lower_rad, l.upper_rad);
      v_req = (tc - q0) / dt;
      if (approach_mask & (std::uint32_t{1} << i)) {
        // Arrive at a static target without overshoot: same braking rule as for the bounds.
        const double b = brakingSpeed(std::abs(tc - q0), a, dt);
        v_req = std::clamp(v_req, -b, b);
      }
    }
    const double v = std::clamp(v_req, v_lo, v_hi);
    if (v != v_req || (std::isfinite(t) && (t < l.lower_rad || t > l.upper_rad))) {
      ++changed;
      mask |= std::uint32_t{1} << i;
    }
    s.q_rad[k] = q0 + v * dt;
    s.v_rad_s[k] = v;
  }
  if (changed_mask) *changed_mask = mask;
  return changed;
}

void JointLimiter::brake(double dt, LimiterState& s) const {
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double a = limits_[k].acceleration_rad_s2;
    const double v0 = s.v_rad_s[k];
    const double v = v0 > 0.0 ? std::max(v0 - a * dt, 0.0) : std::min(v0 + a * dt, 0.0);
    s.q_rad[k] += v * dt;
    s.v_rad_s[k] = v;
  }
}

bool JointLimiter::stopped(const LimiterState& s) {
  for (int i = 0; i < s.n; ++i)
    if (s.v_rad_s[static_cast<std::size_t>(i)] != 0.0) return false;
  return true;
}

}  // namespace coverbal::limits

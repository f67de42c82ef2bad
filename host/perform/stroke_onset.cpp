#include "host/perform/stroke_onset.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace coverbal::perform {

StrokeOnsetMeasurement measureStrokeOnset(const std::vector<double>& t_s,
                                          const std::vector<Eigen::Vector3d>& p_W,
                                          const Eigen::Vector3d& p_star_W, double search_from_s,
                                          double planned_onset_s, const StrokeOnsetCriterion& c) {
  if (t_s.size() != p_W.size())
    throw std::invalid_argument("measureStrokeOnset: times and positions differ in length");
  StrokeOnsetMeasurement m;
  m.closest_m = std::numeric_limits<double>::infinity();
  const double search_to_s = planned_onset_s + c.window_after_s;
  bool have_previous = false;
  double previous_d = 0.0, previous_t = 0.0;
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    const double t = t_s[i];
    if (t < search_from_s) continue;
    if (t > search_to_s) break;
    const double d = (p_W[i] - p_star_W).norm();
    if (d < m.closest_m) {
      m.closest_m = d;
      m.closest_at_s = t;
    }
    if (d <= c.radius_m) {
      if (!have_previous) {
        m.inside_at_search_start = true;
        m.onset_s = t;
      } else {
        // Linear in distance between the last sample outside and this one inside.
        const double f = (previous_d - c.radius_m) / (previous_d - d);
        m.onset_s = previous_t + f * (t - previous_t);
      }
      return m;
    }
    have_previous = true;
    previous_d = d;
    previous_t = t;
  }
  return m;
}

std::optional<double> velocityAlignmentLag(const std::vector<double>& t_s,
                                           const std::vector<Eigen::Vector3d>& p_act_W,
                                           const std::vector<Eigen::Vector3d>& p_plan_W,
                                           double from_s, double to_s, double max_shift_s) {
  const std::size_t n = t_s.size();
  if (n < 3 || p_act_W.size() != n || p_plan_W.size() != n)
    throw std::invalid_argument("velocityAlignmentLag: times and positions differ in length");
  const double dt = (t_s.back() - t_s.front()) / static_cast<double>(n - 1);
  if (!(dt > 0.0)) return std::nullopt;
  auto vel = [&](const std::vector<Eigen::Vector3d>& p, std::size_t i) -> Eigen::Vector3d {
    return (p[i + 1] - p[i - 1]) / (2.0 * dt);
  };
  std::size_t i0 = 1, i1 = n - 2;
  while (i0 < n - 1 && t_s[i0] < from_s) ++i0;
  while (i1 > i0 && t_s[i1] > to_s) --i1;
  if (i1 <= i0 + 10) return std::nullopt;
  const auto k_max = static_cast<long>(std::llround(max_shift_s / dt));
  std::vector<double> cost(static_cast<std::size_t>(2 * k_max + 1),
                           std::numeric_limits<double>::infinity());
  double planned_motion = 0.0;
  for (std::size_t i = i0; i <= i1; ++i)
    if (p_plan_W[i - 1].allFinite() && p_plan_W[i + 1].allFinite())
      planned_motion += vel(p_plan_W, i).squaredNorm();
  if (planned_motion < 1e-6) return std::nullopt;  // the plan does not move: nothing to time
  for (long k = -k_max; k <= k_max; ++k) {
    double c = 0.0;
    std::size_t used = 0;
    for (std::size_t i = i0; i <= i1; ++i) {
      // The actual at t against the plan at t − Δ: plan sample index i − k.
      const long j = static_cast<long>(i) - k;
      if (j < 1 || j > static_cast<long>(n) - 2) continue;
      const auto ju = static_cast<std::size_t>(j);
      if (!p_plan_W[ju - 1].allFinite() || !p_plan_W[ju + 1].allFinite() ||
          !p_act_W[i - 1].allFinite() || !p_act_W[i + 1].allFinite())
        continue;
      c += (vel(p_act_W, i) - vel(p_plan_W, ju)).squaredNorm();
      ++used;
    }
    // Shifts that compare only part of the window are not comparable: require 90 %.
    if (used * 10 >= (i1 - i0 + 1) * 9) cost[static_cast<std::size_t>(k + k_max)] = c / used;
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < cost.size(); ++k)
    if (cost[k] < cost[best]) best = k;
  // No minimum inside the range (the actual path does not follow the plan's): no alignment.
  if (!std::isfinite(cost[best]) || best == 0 || best + 1 == cost.size()) return std::nullopt;
  double shift = static_cast<double>(static_cast<long>(best) - k_max);
  if (best > 0 && best + 1 < cost.size() && std::isfinite(cost[best - 1]) &&
      std::isfinite(cost[best + 1])) {
    const double a = cost[best - 1], b = cost[best], c = cost[best + 1];
    const double den = a - 2.0 * b + c;
    if (den > 0.0) shift += 0.5 * (a - c) / den;
  }
  return shift * dt;
}

}  // namespace coverbal::perform

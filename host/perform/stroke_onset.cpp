#include "host/perform/stroke_onset.hpp"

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

}  // namespace coverbal::perform

#include "host/perform/stroke_fidelity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coverbal::perform {

namespace {

// A wrist within the radius is inside; it is outside again only beyond radius · (1 + this), so
// a wrist that hovers on the boundary (servo ripple, a sensor's noise) does not count as leaving
// and re-entering. A quarter of the 10 mm radius is well above the plant's sub-mm ripple.
constexpr double kHysteresis = 0.25;

// Entries into the ball of radius r about p over samples [i0, i1], starting in state `inside`.
// Calls on_entry(time) for each entry; stops when it returns true. Returns the number of entries.
template <class OnEntry>
int forEachEntry(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& p_W,
                 const Eigen::Vector3d& p, double r, std::size_t i0, std::size_t i1, bool inside,
                 OnEntry&& on_entry) {
  int entries = 0;
  bool have_previous = false;
  double previous_d = 0.0, previous_t = 0.0;
  for (std::size_t i = i0; i <= i1 && i < t_s.size(); ++i) {
    if (!p_W[i].allFinite()) {
      have_previous = false;
      continue;
    }
    const double d = (p_W[i] - p).norm();
    if (inside) {
      if (d > r * (1.0 + kHysteresis)) inside = false;
    } else if (d <= r) {
      inside = true;
      ++entries;
      double t = t_s[i];
      if (have_previous && previous_d > d) {
        const double f = std::clamp((previous_d - r) / (previous_d - d), 0.0, 1.0);
        t = previous_t + f * (t_s[i] - previous_t);
      }
      if (on_entry(t)) return entries;
    }
    have_previous = true;
    previous_d = d;
    previous_t = t_s[i];
  }
  return entries;
}

std::size_t firstAtOrAfter(const std::vector<double>& t_s, double t) {
  std::size_t i = 0;
  while (i < t_s.size() && t_s[i] < t) ++i;
  return i;
}

}  // namespace

StrokeFidelity measureStrokeFidelity(const std::vector<double>& t_s,
                                     const std::vector<Eigen::Vector3d>& p_act_W,
                                     const std::vector<Eigen::Vector3d>& p_plan_W,
                                     const Eigen::Vector3d& p_end_W, double planned_start_s,
                                     double planned_end_s, double search_from_s,
                                     const StrokeOnsetCriterion& c) {
  if (p_act_W.size() != t_s.size() || p_plan_W.size() != t_s.size())
    throw std::invalid_argument("measureStrokeFidelity: times and positions differ in length");
  StrokeFidelity f;
  f.planned_start_s = planned_start_s;
  f.planned_end_s = planned_end_s;
  if (t_s.empty() || !(planned_end_s >= planned_start_s)) return f;
  const double r = c.radius_m;

  // Stroke-phase error.
  double sum = 0.0;
  for (std::size_t i = firstAtOrAfter(t_s, planned_start_s);
       i < t_s.size() && t_s[i] <= planned_end_s; ++i) {
    if (!p_plan_W[i].allFinite() || !p_act_W[i].allFinite()) continue;
    const double e = (p_act_W[i] - p_plan_W[i]).norm();
    sum += e * e;
    ++f.samples;
    if (e > f.max_m) {
      f.max_m = e;
      f.max_at_s = t_s[i];
    }
  }
  if (f.samples > 0) f.rms_m = std::sqrt(sum / static_cast<double>(f.samples));
  f.path_lag_s = velocityAlignmentLag(t_s, p_act_W, p_plan_W, planned_start_s, planned_end_s, 0.5);

  // The plan's entries into the end's ball over the stroke; the last one is its stroke end.
  const std::size_t s0 = firstAtOrAfter(t_s, planned_start_s);
  std::size_t s1 = firstAtOrAfter(t_s, planned_end_s);
  if (s1 >= t_s.size()) s1 = t_s.size() - 1;
  if (s0 >= t_s.size() || !p_plan_W[s0].allFinite()) return f;
  const bool plan_inside_at_start = (p_plan_W[s0] - p_end_W).norm() <= r;
  f.planned_entries =
      forEachEntry(t_s, p_plan_W, p_end_W, r, s0, s1, plan_inside_at_start, [&](double t) {
        f.planned_end_entry_s = t;
        return false;
      });
  // The plan's path can end a hair outside the radius of its own end only if the stroke's last
  // sample falls before S1 (a sampling edge): then its end is S1 itself.
  if (f.planned_entries == 0 && !plan_inside_at_start) {
    f.planned_entries = 1;
    f.planned_end_entry_s = planned_end_s;
  }

  // The actual's k-th entry, from its onset, starting in the plan's state at S0.
  f.end_closest_m = std::numeric_limits<double>::infinity();
  const std::size_t a0 = firstAtOrAfter(t_s, std::min(search_from_s, planned_end_s));
  std::size_t a1 = firstAtOrAfter(t_s, planned_end_s + c.window_after_s);
  if (a1 >= t_s.size()) a1 = t_s.size() - 1;
  for (std::size_t i = firstAtOrAfter(t_s, planned_start_s); i <= a1 && i < t_s.size(); ++i) {
    if (!p_act_W[i].allFinite()) continue;
    const double d = (p_act_W[i] - p_end_W).norm();
    if (d < f.end_closest_m) {
      f.end_closest_m = d;
      f.end_closest_at_s = t_s[i];
    }
  }
  if (f.planned_entries == 0 || a0 >= t_s.size()) return f;
  int seen = 0;
  // A plan that starts outside while the actual is already inside at its onset (a stroke
  // start within a radius of its end): that is its first entry, at the onset.
  if (!plan_inside_at_start && p_act_W[a0].allFinite() && (p_act_W[a0] - p_end_W).norm() <= r) {
    seen = 1;
    if (seen == f.planned_entries) {
      f.end_reached_s = t_s[a0];
    }
  }
  if (!f.end_reached_s) {
    const bool start_inside = plan_inside_at_start || seen == 1;
    forEachEntry(t_s, p_act_W, p_end_W, r, a0, a1, start_inside, [&](double t) {
      if (++seen < f.planned_entries) return false;
      f.end_reached_s = t;
      return true;
    });
  }
  if (!f.end_reached_s) return f;
  f.end_lag_s = velocityAlignmentLag(t_s, p_act_W, p_plan_W,
                                     std::max(planned_start_s, planned_end_s - kEndWindow_s),
                                     planned_end_s + kEndTail_s, 0.5);
  if (f.end_lag_s)
    f.executed_end_s = planned_end_s + *f.end_lag_s;
  else if (f.planned_end_entry_s)
    f.executed_end_s = planned_end_s + (*f.end_reached_s - *f.planned_end_entry_s);
  return f;
}

}  // namespace coverbal::perform

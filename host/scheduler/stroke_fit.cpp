#include "host/scheduler/stroke_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "host/motor/motor_error.hpp"
#include "host/motor/symmetry.hpp"
#include "host/scheduler/chunk_timing.hpp"

namespace coverbal::scheduler {

namespace {

// Where the stroke is planned alone: late enough for a preparation from rest before it (its
// path does not depend on when it runs).
constexpr double kStrokeStart_s = 10.0;
// Lengthening or shrinking that leaves the error above the bound is kept only if it brings the
// error to this fraction of the original or below: a change the user is told about must buy a
// clearly better stroke, not a few percent.
constexpr double kClearlyBetter = 0.75;

bool movesAStroke(const GestureForm& form) {
  // A head-only animation (a nod) has no wrist to follow.
  if (!(form.stroke_duration_s > 0.0) || !(form.effectors & (kLeftArm | kRightArm))) return false;
  if (form.spec.keyframes) return form.spec.keyframes->frames.size() > 1;
  for (const motor::ArmMovement& a : form.spec.arms)
    if (!a.segments.empty()) return true;
  return false;
}

// The centre of an arm's stroke path: the mean of its start, via points and segment ends.
Eigen::Vector3d pathCentre(const motor::ArmMovement& a) {
  Eigen::Vector3d sum = a.p_WH_start, cursor = a.p_WH_start;
  double n = 1.0;
  for (const motor::MovementSegment& s : a.segments) {
    for (const Eigen::Vector3d& v : s.via_W) {
      sum += v;
      n += 1.0;
    }
    if (s.kind == motor::MovementSegment::Kind::kChop) continue;  // turns about the elbow
    cursor = s.p_W_end ? *s.p_W_end : cursor + s.direction_W * s.distance_m;
    sum += cursor;
    n += 1.0;
  }
  return sum / n;
}

// The arm's stroke path scaled by `alpha` about its centre c: every point p → c + α (p − c),
// directed distances × α; directions, curve shapes and orientations as they were.
void scaleArm(motor::ArmMovement& a, double alpha) {
  const Eigen::Vector3d c = pathCentre(a);
  auto scaled = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return c + alpha * (p - c); };
  a.p_WH_start = scaled(a.p_WH_start);
  for (motor::MovementSegment& s : a.segments) {
    for (Eigen::Vector3d& v : s.via_W) v = scaled(v);
    if (s.p_W_end) s.p_W_end = scaled(*s.p_W_end);
    s.distance_m *= alpha;
    s.chop_radius_m *= alpha;
  }
}

// The stroke alone, time-scaled by `scale` and its amplitude by `alpha`; the commanded wrist's
// RMS error against the plan over the stroke (the worse arm), m. NaN: it cannot be
// planned (plan() reports that with the gesture's name elsewhere).
double predictedError(const motor::MotorPlanner& motor, const GestureForm& form, double scale,
                      double alpha, const StrokeFitConfig& c) {
  motor::MotorRequest r;
  r.gestures.push_back(form.spec);
  motor::GestureSpec& g = r.gestures.back();
  if (alpha < 1.0)
    for (motor::ArmMovement& a : g.arms) scaleArm(a, alpha);
  if (g.keyframes) {
    // Key times are relative to the stroke onset (the scheduler shifts them so too).
    for (motor::Keyframe& k : g.keyframes->frames) k.time_s += kStrokeStart_s;
    g.keyframes->amplitude *= alpha;
  }
  const double stroke_end_s = kStrokeStart_s + form.stroke_duration_s * scale;
  g.timing = motor::PhaseTimes{};
  g.timing.stroke_start_s = kStrokeStart_s;
  g.timing.stroke_end_s = stroke_end_s;
  g.timing.retract = false;
  motor::MotorPlan plan;
  try {
    plan = motor.plan(r, false);
  } catch (const motor::MotorError&) {
    return std::nan("");
  }
  // The commands from the stroke's start, each arm settled in its stroke-start pose (where its
  // preparation brings it, MotorPlanner::settledJoints), so only the stroke's own following is
  // judged, not a preparation the single plan made up.
  motor::PlanSample at_start;
  plan.evaluate(kStrokeStart_s, at_start, false);
  std::array<model::ArmJoints, 2> q_start{motor.restJoints(model::Side::kLeft),
                                          motor.restJoints(model::Side::kRight)};
  for (int s = 0; s < 2; ++s) {
    const motor::ArmSample& a = at_start.arm[static_cast<std::size_t>(s)];
    if (!a.active) continue;
    const auto side = static_cast<model::Side>(s);
    const model::ArmJoints other = q_start[static_cast<std::size_t>(1 - s)];
    q_start[static_cast<std::size_t>(s)] = motor.settledJoints(
        side, motor.restJoints(side), a.p_WH, a.R_WH.normalized(), a.w_orientation_H, &other);
  }
  motor::MotorPlanner::TrackedWrists tracked;
  motor.trackedWrists(plan, kStrokeStart_s, q_start, stroke_end_s, c.control_period_s, tracked);
  std::array<double, 2> sum{0.0, 0.0};
  std::array<std::size_t, 2> count{0, 0};
  motor::PlanSample ps;
  const auto n =
      static_cast<std::size_t>(std::floor((stroke_end_s - kStrokeStart_s) / c.control_period_s));
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = kStrokeStart_s + static_cast<double>(k) * c.control_period_s;
    plan.evaluate(t, ps, false);
    for (int s = 0; s < 2; ++s) {
      const motor::ArmSample& a = ps.arm[static_cast<std::size_t>(s)];
      if (!a.active) continue;
      sum[static_cast<std::size_t>(s)] += (tracked.at(s, t) - a.p_WH).squaredNorm();
      ++count[static_cast<std::size_t>(s)];
    }
  }
  double worst = 0.0;
  for (int s = 0; s < 2; ++s)
    if (count[static_cast<std::size_t>(s)] > 0)
      worst = std::max(worst, std::sqrt(sum[static_cast<std::size_t>(s)] /
                                        static_cast<double>(count[static_cast<std::size_t>(s)])));
  return worst;
}

}  // namespace

StrokeFit fitStroke(const motor::MotorPlanner& motor, const GestureForm& form,
                    const StrokeFitConfig& c, double window_s, StrokeFit* within) {
  StrokeFit fit;
  fit.natural_s = fit.duration_s = form.stroke_duration_s;
  if (within) *within = fit;
  if (!movesAStroke(form) || !(c.control_period_s > 0.0)) return fit;
  const double e0 = predictedError(motor, form, 1.0, 1.0, c);
  if (!std::isfinite(e0)) return fit;
  fit.checked = true;
  fit.error_m = fit.fitted_error_m = e0;
  if (within) *within = fit;
  if (e0 <= c.bound_m) return fit;

  struct Candidate {
    double scale, alpha, error_m;
  };
  std::vector<Candidate> tried{{1.0, 1.0, e0}};
  auto errorAt = [&](double scale, double alpha) {
    for (const Candidate& k : tried)
      if (k.scale == scale && k.alpha == alpha) return k.error_m;
    const double e = predictedError(motor, form, scale, alpha, c);
    tried.push_back({scale, alpha, std::isfinite(e) ? e : std::numeric_limits<double>::infinity()});
    return tried.back().error_m;
  };
  // The search of the header's order over scales up to max_scale.
  auto search = [&](double max_scale) -> Candidate {
    Candidate best{1.0, 1.0, e0};
    auto take = [&](double scale, double alpha) {
      const double e = errorAt(scale, alpha);
      if (e < best.error_m) best = {scale, alpha, e};
      return e <= c.bound_m;
    };
    // 1. Slower, in quarters of the natural duration, the last step to max_scale itself. A
    // keyframe animation keeps its keys' times (its rhythm is its meaning: a wave, a nod).
    if (max_scale > 1.0 + 1e-9 && !form.spec.keyframes) {
      std::vector<double> scales;
      for (double s = 1.25; s < max_scale - 1e-9; s += 0.25) scales.push_back(s);
      scales.push_back(max_scale);
      for (double s : scales)
        if (take(s, 1.0)) return best;
    }
    // 2. Smaller, at the longest scale where lengthening helped.
    const double at_scale = best.error_m <= kClearlyBetter * e0 ? best.scale : 1.0;
    for (double alpha : {0.75, 0.5})
      if (take(at_scale, alpha)) return best;
    // 3. Neither is enough: the best, if clearly better — not for keyframes, whose smaller
    // animation starts elsewhere (a longer preparation) and is still not the gesture.
    return best.error_m <= kClearlyBetter * e0 && !form.spec.keyframes ? best
                                                                       : Candidate{1.0, 1.0, e0};
  };
  auto asFit = [&](const Candidate& k) {
    StrokeFit f = fit;
    f.duration_s = form.stroke_duration_s * k.scale;
    f.amplitude = k.alpha;
    f.fitted_error_m = k.error_m;
    return f;
  };
  const StrokeFit longest = asFit(search(c.max_time_scale));
  if (within) {
    const double window_scale =
        std::clamp(window_s / form.stroke_duration_s, 1.0, c.max_time_scale);
    *within = longest.duration_s <= form.stroke_duration_s * window_scale + 1e-9
                  ? longest
                  : asFit(search(window_scale));
  }
  return longest;
}

void applyStrokeFit(const StrokeFit& fit, GestureForm& form) {
  if (!fit.changed()) return;
  form.stroke_duration_s = fit.duration_s;
  if (fit.amplitude < 1.0 && form.spec.keyframes) form.spec.keyframes->amplitude *= fit.amplitude;
  if (fit.amplitude < 1.0) {
    for (motor::ArmMovement& a : form.spec.arms) {
      const Eigen::Vector3d c = pathCentre(a);
      scaleArm(a, fit.amplitude);
      const auto s = static_cast<std::size_t>(model::index(a.side));
      for (auto* p : {&form.p_start_W[s], &form.p_end_W[s]})
        if (*p) **p = c + fit.amplitude * (**p - c);
      // A mirrored arm's points are the mirror images of the dominant's (scaling about c
      // commutes with the reflection: its own about the mirrored centre).
      if (form.spec.symmetry) {
        const Eigen::Vector3d c_o = motor::mirrorPoint(*form.spec.symmetry, c);
        for (auto* p : {&form.p_start_W[1 - s], &form.p_end_W[1 - s]})
          if (*p) **p = c_o + fit.amplitude * (**p - c_o);
      }
    }
  }
}

}  // namespace coverbal::scheduler

// The interpolation the target applies between the task frames it holds, defined once here so the
// host's sampler (which must predict what the target will do with its samples) and the target's RT
// loop run the very same code.
//
// Between two consecutive frames a (time t_a) and b (t_b), at a time t in [t_a, t_b]:
//  - positions (wrist p_WH of each arm, gaze target p_WG): cubic Hermite through p_a, p_b with
//    tangents from the neighbouring frames (three-point, non-uniform: exact for quadratics). A
//    frame without a neighbour on one side (first or last of a stream) gets a zero tangent: streams
//    begin and end at rest, and a missing neighbour must never make the hand overshoot.
//  - orientations R_WH: slerp (shortest arc) from a to b, linear in time.
//  - discrete fields (hand shape, active flags, task weights): those of a on [t_a, t_b), of b at
//    t_b. A switch therefore happens exactly at the time of the frame that carries it.
// Header-only, allocation-free, exception-free: safe on the RT path.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "shared/frames/task_frame.hpp"

namespace coverbal::frames {

// Tangent (m/s) at a knot p (time t_s) from its neighbours; has_prev/has_next false: that side is
// missing. Two sides: the derivative of the parabola through the three knots at t. Times in s,
// strictly increasing (precondition; a non-positive step yields a zero tangent, never NaN).
inline Eigen::Vector3d hermiteTangent(bool has_prev, const Eigen::Vector3d& p_prev, double t_prev_s,
                                      const Eigen::Vector3d& p, double t_s, bool has_next,
                                      const Eigen::Vector3d& p_next, double t_next_s) {
  if (!has_prev || !has_next) return Eigen::Vector3d::Zero();
  const double h0 = t_s - t_prev_s;
  const double h1 = t_next_s - t_s;
  if (!(h0 > 0.0) || !(h1 > 0.0)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d d0 = (p - p_prev) / h0;
  const Eigen::Vector3d d1 = (p_next - p) / h1;
  return (d0 * h1 + d1 * h0) / (h0 + h1);
}

// Cubic Hermite on [t_a, t_b] with end values p_a, p_b and end tangents v_a, v_b (m/s).
inline Eigen::Vector3d hermitePosition(const Eigen::Vector3d& p_a, const Eigen::Vector3d& v_a,
                                       double t_a_s, const Eigen::Vector3d& p_b,
                                       const Eigen::Vector3d& v_b, double t_b_s, double t_s) {
  const double h = t_b_s - t_a_s;
  if (!(h > 0.0)) return p_b;
  double u = (t_s - t_a_s) / h;
  u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
  const double u2 = u * u;
  const double u3 = u2 * u;
  const double h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
  const double h10 = u3 - 2.0 * u2 + u;
  const double h01 = -2.0 * u3 + 3.0 * u2;
  const double h11 = u3 - u2;
  return h00 * p_a + (h10 * h) * v_a + h01 * p_b + (h11 * h) * v_b;
}

// Shortest-arc slerp, u in [0, 1] (clamped).
inline Eigen::Quaterniond slerpOrientation(const Eigen::Quaterniond& q_a,
                                           const Eigen::Quaterniond& q_b, double u) {
  u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
  return q_a.slerp(u, q_b).normalized();
}

// slerpOrientation between two fixed orientations, evaluated at many u: the arc's angle (acos,
// sin) is computed once. at(u) equals slerpOrientation(q_a, q_b, u) bit for bit — the same
// arithmetic as Eigen's QuaternionBase::slerp, with theta and sin(theta) hoisted.
class SlerpArc {
 public:
  SlerpArc() = default;
  SlerpArc(const Eigen::Quaterniond& q_a, const Eigen::Quaterniond& q_b)
      : a_(q_a.coeffs()), b_(q_b.coeffs()), d_(q_a.dot(q_b)) {
    const double one = 1.0 - Eigen::NumTraits<double>::epsilon();
    linear_ = std::abs(d_) >= one;
    if (!linear_) {
      theta_ = std::acos(std::abs(d_));
      sin_theta_ = std::sin(theta_);
    }
  }
  Eigen::Quaterniond at(double u) const {
    u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    double scale0, scale1;
    if (linear_) {
      scale0 = 1.0 - u;
      scale1 = u;
    } else {
      scale0 = std::sin((1.0 - u) * theta_) / sin_theta_;
      scale1 = std::sin(u * theta_) / sin_theta_;
    }
    if (d_ < 0.0) scale1 = -scale1;
    return Eigen::Quaterniond(scale0 * a_ + scale1 * b_).normalized();
  }

 private:
  Eigen::Vector4d a_ = Eigen::Quaterniond::Identity().coeffs();
  Eigen::Vector4d b_ = Eigen::Quaterniond::Identity().coeffs();
  double d_ = 1.0, theta_ = 0.0, sin_theta_ = 0.0;
  bool linear_ = true;
};

// Plan time of a frame in s relative to a reference, exact for differences below ~100 days.
inline double frameSeconds(const TaskFrame& f, std::int64_t t_ref_ns) {
  return static_cast<double>(f.plan_time_ns - t_ref_ns) * 1e-9;
}

// The interpolation between two consecutive frames a and b, prepared once (knot times and the
// Hermite tangents of every interpolated path) for evaluation at many times t_ns (t_a ≤ t_ns ≤
// t_b): the host's sampler scans each window at its check rate. prev / next are the frames before a
// and after b, nullptr when absent. The span refers to a and b (they must outlive it), not to prev
// and next. interpolateFrames below is the same span evaluated once.
class FrameSpan {
 public:
  FrameSpan(const TaskFrame* prev, const TaskFrame& a, const TaskFrame& b, const TaskFrame* next)
      : a_(&a), b_(&b) {
    const std::int64_t t_ref = a.plan_time_ns;
    tb_ = frameSeconds(b, t_ref);
    const double tp = prev != nullptr ? frameSeconds(*prev, t_ref) : 0.0;
    const double tn = next != nullptr ? frameSeconds(*next, t_ref) : 0.0;
    for (int i = 0; i < 2; ++i) {
      const ArmGoal& ga = a.arm[i];
      const ArmGoal& gb = b.arm[i];
      // The path is interpolated only while both ends command the arm; at an activity change the
      // discrete rule applies to the pose too (the target holds or rests the arm itself).
      arm_path_[i] = ga.active && gb.active;
      if (!arm_path_[i]) continue;
      const bool p_ok = prev != nullptr && prev->arm[i].active;
      const bool n_ok = next != nullptr && next->arm[i].active;
      v_a_[i] = hermiteTangent(p_ok, p_ok ? prev->arm[i].p_WH : ga.p_WH, tp, ga.p_WH, kTa, true,
                               gb.p_WH, tb_);
      v_b_[i] = hermiteTangent(true, ga.p_WH, kTa, gb.p_WH, tb_, n_ok,
                               n_ok ? next->arm[i].p_WH : gb.p_WH, tn);
      arc_[i] = SlerpArc(ga.R_WH, gb.R_WH);
    }
    gaze_path_ = a.gaze_active && b.gaze_active;
    if (gaze_path_) {
      const bool p_ok = prev != nullptr && prev->gaze_active;
      const bool n_ok = next != nullptr && next->gaze_active;
      gaze_v_a_ =
          hermiteTangent(p_ok, p_ok ? prev->p_WG : a.p_WG, tp, a.p_WG, kTa, true, b.p_WG, tb_);
      gaze_v_b_ =
          hermiteTangent(true, a.p_WG, kTa, b.p_WG, tb_, n_ok, n_ok ? next->p_WG : b.p_WG, tn);
    }
  }

  // The interpolated frame at t_ns. Identity fields (utterance, sequence) are a's.
  void at(std::int64_t t_ns, TaskFrame& out) const {
    const TaskFrame& a = *a_;
    const TaskFrame& b = *b_;
    const double t = static_cast<double>(t_ns - a.plan_time_ns) * 1e-9;
    const bool at_b = t_ns >= b.plan_time_ns;
    const TaskFrame& discrete = at_b ? b : a;
    out.utterance_id = a.utterance_id;
    out.sequence = discrete.sequence;
    out.plan_time_ns = t_ns;
    const double u = tb_ > 0.0 ? (t - kTa) / tb_ : 1.0;
    for (int i = 0; i < 2; ++i) {
      ArmGoal& g = out.arm[i];
      g = discrete.arm[i];
      if (!arm_path_[i]) continue;
      g.p_WH = hermitePosition(a.arm[i].p_WH, v_a_[i], kTa, b.arm[i].p_WH, v_b_[i], tb_, t);
      g.R_WH = arc_[i].at(u);
    }
    out.gaze_active = discrete.gaze_active;
    out.p_WG = discrete.p_WG;
    if (gaze_path_) out.p_WG = hermitePosition(a.p_WG, gaze_v_a_, kTa, b.p_WG, gaze_v_b_, tb_, t);
  }

 private:
  static constexpr double kTa = 0.0;  // times are relative to a's
  const TaskFrame* a_;
  const TaskFrame* b_;
  double tb_ = 0.0;
  bool arm_path_[2] = {false, false};
  Eigen::Vector3d v_a_[2], v_b_[2];  // arm tangents (m/s), where arm_path_
  SlerpArc arc_[2];                  // arm orientations, where arm_path_
  bool gaze_path_ = false;
  Eigen::Vector3d gaze_v_a_, gaze_v_b_;
};

// The interpolated frame at t_ns between a and b (t_a ≤ t_ns ≤ t_b). prev / next are the frames
// before a and after b, nullptr when absent. Identity fields (utterance, sequence) are a's.
inline void interpolateFrames(const TaskFrame* prev, const TaskFrame& a, const TaskFrame& b,
                              const TaskFrame* next, std::int64_t t_ns, TaskFrame& out) {
  FrameSpan(prev, a, b, next).at(t_ns, out);
}

}  // namespace coverbal::frames

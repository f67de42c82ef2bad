#include "host/motor/motor_planner.hpp"

#include <algorithm>
#include <array>
#include <functional>
#include <mutex>
#include <optional>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "host/motor/ik_feasibility.hpp"
#include "host/motor/motor_error.hpp"
#include "host/motor/symmetry.hpp"
#include "host/util/job_runner.hpp"
#include "shared/ik/tracking_config.hpp"
#include "shared/ik/tracking_step.hpp"
#include "shared/limits/joint_limiter.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::motor {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = std::numbers::pi / 180.0;
// A static posture held farther than this from where it was asked is reported as projected.
constexpr double kPostureProjectionReport_m = 0.005;

std::string gestureName(const GestureSpec& g) {
  return g.id.empty() ? "(unnamed)" : g.id;
}

[[noreturn]] void fail(const GestureSpec& g, const std::string& what) {
  throw MotorError("gesture '" + gestureName(g) + "': " + what);
}

const char* sideName(model::Side s) {
  return s == model::Side::kLeft ? "left" : "right";
}

frames::HandShape nearestPreset(double q, const config::HandPresets& p) {
  const double d_open = std::abs(q - p.open_rad);
  const double d_point = std::abs(q - p.pointing_rad);
  const double d_closed = std::abs(q - p.closed_rad);
  if (d_open <= d_point && d_open <= d_closed) return frames::HandShape::kOpen;
  return d_point <= d_closed ? frames::HandShape::kPointing : frames::HandShape::kClosed;
}

LocalMotorProgram tagged(LocalMotorProgram l, const GestureSpec& g, Phase p) {
  l.gesture = gestureName(g);
  l.phase = p;
  return l;
}

// A quintic move that continues a limb's state (position, velocity, acceleration) and comes to
// rest at p1: the handover of the MCP to the next gesture.
QuinticMove continuing(const PointState& from, const Eigen::Vector3d& p1) {
  QuinticMove m;
  m.p0 = from.p;
  m.v0 = from.v;
  m.a0 = from.a;
  m.p1 = p1;
  return m;
}

// The movement moved by shift (W, m): its start, segment ends and via points; directions kept.
ArmMovement translated(ArmMovement a, const Eigen::Vector3d& shift) {
  a.p_WH_start += shift;
  for (MovementSegment& m : a.segments) {
    if (m.p_W_end) *m.p_W_end += shift;
    for (Eigen::Vector3d& v : m.via_W) v += shift;
  }
  return a;
}

OrientationPriority priorityOf(const ArmMovement& a) {
  if (a.priority) return *a.priority;
  return a.hand_shape == frames::HandShape::kPointing ? OrientationPriority::kFinger
                                                      : OrientationPriority::kPalm;
}
}  // namespace

struct MotorPlanner::TrackingIk {
  explicit TrackingIk(const model::RobotModel& m, const std::vector<double>& rest_q)
      : model(m),
        solver(model, config(m, rest_q)),
        limiter(model, limits::kDefaultPositionMarginRad),
        rest(rest_q) {}
  static ik::IkConfig config(const model::RobotModel& m, const std::vector<double>& rest_q) {
    // The target's tracking IK, its null-space pull toward the rest posture included.
    ik::IkConfig c = ik::withRestPosture(ik::trackingIkConfig(), m, rest_q);
    c.solve_restarts = 0;  // stay on the seed's branch, as the target's continuation does
    c.solve_orientation_tolerance_rad = 3.2;  // position first; settling does the rest
    // The solve only brings the wrist near the goal for the settling steps, which decide where
    // the arm ends: most goals here are compromises it does not converge on (an orientation a
    // 5-DOF arm cannot hold there, or a position beyond reach), where the full budget crept on
    // for hundreds of iterations while the settled result moved by hundredths of a radian.
    c.solve_max_iterations = 80;
    return c;
  }
  model::RobotModel model;
  ik::IkSolver solver;
  limits::JointLimiter limiter;  // the target's, at its default margin and speed
  std::vector<double> rest;
  // settledJoints() memo: the scheduler's estimate and each of its re-plans (the arrival
  // iterations) ask for the same poses. Exact keys; the oldest entries go first.
  struct Entry {
    model::Side side;
    model::ArmJoints seed, other;
    Eigen::Vector3d p, w;
    Eigen::Vector4d R;
    model::ArmJoints q;
  };
  static constexpr std::size_t kCacheSize = 256;
  mutable std::mutex mutex;
  mutable std::vector<Entry> cache;
  mutable std::size_t next = 0;
};

struct MotorPlanner::Segment {
  StrokePath path;
  double duration_s = 0.0;  // natural (from spec or amplitude law), later the planned one
  bool fixed = false;
  std::optional<HandOrientation> orientation_end;
  std::optional<frames::HandShape> hand_shape;
};

struct MotorPlanner::Timing {
  double stroke_start_s = 0.0;
  double stroke_end_s = 0.0;
  double hold_end_s = 0.0;
  // Two-armed gestures: where the other arm settles on its own stroke start (against this one at
  // rest), so that each arm's settled configuration keeps the target's clearance from the other
  // arm where it will be, not where it hangs at rest.
  std::array<std::optional<model::ArmJoints>, 2> partner_q;
};

struct MotorPlanner::TwoArmed {
  std::array<model::ArmJoints, 2> first;
  std::array<Eigen::Quaterniond, 2> R;
  std::array<Eigen::Vector3d, 2> w;
};

MotorPlanner::TwoArmed MotorPlanner::settleEachAgainstRest(
    const GestureSpec& g, const std::vector<ArmMovement>& arms) const {
  TwoArmed t;
  for (std::size_t i = 0; i < 2; ++i) {
    const ArmMovement& a = arms[i];
    const OrientationPriority prio = priorityOf(a);
    try {
      t.R[i] = handRotation(a.orientation, prio);
    } catch (const MotorError& e) {
      fail(g, std::string(sideName(a.side)) + " arm: " + e.what());
    }
    t.w[i] = orientationWeights(prio, options_.secondary_orientation_weight);
    t.first[i] =
        settledJoints(a.side, rest_q_arm_[model::index(a.side)], a.p_WH_start, t.R[i], t.w[i]);
  }
  return t;
}

Eigen::Vector3d MotorPlanner::heldApart(const std::vector<ArmMovement>& arms, const TwoArmed& t,
                                        std::size_t i) const {
  const ArmMovement& a = arms[i];
  const model::ArmJoints q = settledJoints(a.side, rest_q_arm_[model::index(a.side)], a.p_WH_start,
                                           t.R[i], t.w[i], &t.first[1 - i]);
  model::ArmData d;
  model::forwardKinematics(model_.arm(a.side), q, d);
  return d.X_WT.translation() - a.p_WH_start;
}

MotorPlanner::MotorPlanner(const model::RobotModel& model, const std::vector<double>& rest_q,
                           const config::HandPresets& presets, VirtualHuman skeleton,
                           std::shared_ptr<const FeasibilityChecker> checker,
                           const PlannerOptions& options)
    : model_(model),
      skeleton_(std::move(skeleton)),
      checker_(std::move(checker)),
      options_(options) {
  if (static_cast<int>(rest_q.size()) != model_.numJoints()) {
    throw MotorError("motor planner: rest pose has " + std::to_string(rest_q.size()) +
                     " joints, the model " + std::to_string(model_.numJoints()));
  }
  if (!checker_) {
    IkFeasibilityOptions o;
    for (int s = 0; s < 2; ++s) {
      const model::ArmChain& chain = model_.arm(static_cast<model::Side>(s));
      auto& rest = s == 0 ? o.rest_left_rad : o.rest_right_rad;
      for (int j = 0; j < model::kArmDof; ++j)
        rest.push_back(
            rest_q[static_cast<std::size_t>(chain.joint_index[static_cast<std::size_t>(j)])]);
    }
    checker_ = std::make_shared<IkFeasibility>(model_, o);
  }
  tracking_ik_ = std::make_shared<const TrackingIk>(model_, rest_q);
  for (int s = 0; s < 2; ++s) {
    const model::Side side = static_cast<model::Side>(s);
    const model::ArmChain& chain = model_.arm(side);
    model::ArmJoints q;
    for (int j = 0; j < model::kArmDof; ++j) {
      q[j] = rest_q[static_cast<std::size_t>(chain.joint_index[static_cast<std::size_t>(j)])];
    }
    model::ArmData data;
    model::forwardKinematics(chain, q, data);
    rest_[s].p = data.X_WT.translation();
    rest_[s].R = Eigen::Quaterniond(data.X_WT.linear()).normalized();
    rest_q_arm_[s] = q;
    const int hj = model_.handJoint(side);
    rest_[s].hand = hj >= 0 ? nearestPreset(rest_q[static_cast<std::size_t>(hj)], presets)
                            : frames::HandShape::kOpen;
    // Forearm: elbow (the last joint before the wrist) to the tip, at the zero pose.
    model::forwardKinematics(chain, model::ArmJoints::Zero(), data);
    forearm_m_[s] = (data.X_WT.translation() - data.X_WJ[model::kArmDof - 2].translation()).norm();
  }
  const model::HeadChain& head = model_.head();
  model::HeadJoints qh;
  for (int j = 0; j < model::kHeadDof; ++j) {
    qh[j] = rest_q[static_cast<std::size_t>(head.joint_index[static_cast<std::size_t>(j)])];
  }
  model::HeadData hd;
  model::forwardKinematics(head, qh, hd);
  // Rest gaze: 1 m along the head's forward axis.
  gaze_rest_.p = hd.X_WT.translation() + hd.X_WT.linear().col(0);
  gaze_origin_W_ = hd.X_WT.translation();
  head_speed_rad_s_ = kInf;
  for (const auto& l : head.limits)
    head_speed_rad_s_ = std::min(head_speed_rad_s_, l.velocity_rad_s);
  head_speed_rad_s_ *= options_.head_velocity_fraction;
  if (!(head_speed_rad_s_ > 0.0)) {
    throw MotorError("motor planner: the head's joints need velocity limits > 0");
  }
  // Head keys stay within the bounds the target's IK and joint limiter hold the head in.
  const double margin =
      std::max(ik::trackingIkConfig().position_margin_rad, limits::kDefaultPositionMarginRad);
  for (int j = 0; j < model::kHeadDof; ++j) {
    const auto& l = head.limits[static_cast<std::size_t>(j)];
    head_lower_[j] = std::min(l.lower_rad + margin, 0.5 * (l.lower_rad + l.upper_rad));
    head_upper_[j] = std::max(l.upper_rad - margin, 0.5 * (l.lower_rad + l.upper_rad));
  }
}

std::vector<MotorPlanner::Segment> MotorPlanner::buildSegments(const GestureSpec& g,
                                                               const ArmMovement& arm) const {
  std::vector<Segment> out;
  Eigen::Vector3d p = arm.p_WH_start;
  if (!p.allFinite()) fail(g, "start location is not finite");
  for (std::size_t i = 0; i < arm.segments.size(); ++i) {
    const MovementSegment& m = arm.segments[i];
    const std::string where =
        std::string(sideName(arm.side)) + " arm, segment " + std::to_string(i + 1);
    Segment s;
    try {
      switch (m.kind) {
        case MovementSegment::Kind::kLinear: {
          Eigen::Vector3d end;
          if (m.p_W_end) {
            end = *m.p_W_end;
          } else {
            if (m.direction_W.norm() < 1e-9 || !m.direction_W.allFinite() ||
                !std::isfinite(m.distance_m)) {
              fail(g, where + ": linear movement needs an end point or a direction and distance");
            }
            end = p + m.direction_W.normalized() * m.distance_m;
          }
          s.path = StrokePath::line(p, end);
          break;
        }
        case MovementSegment::Kind::kCurve:
          if (!m.p_W_end) fail(g, where + ": curve needs an end point");
          s.path = StrokePath::curve(p, *m.p_W_end, m.normal_W, m.shape, m.extent, m.roundness,
                                     m.skewedness);
          break;
        case MovementSegment::Kind::kChop:
          s.path = StrokePath::arc(
              p, m.chop_start_dir_W, m.chop_end_dir_W,
              m.chop_radius_m > 0.0 ? m.chop_radius_m : forearm_m_[model::index(arm.side)]);
          break;
        case MovementSegment::Kind::kVia:
          if (!m.p_W_end) fail(g, where + ": via movement needs an end point");
          s.path = StrokePath::spline(p, m.via_W, *m.p_W_end);
          break;
      }
    } catch (const MotorError& e) {
      const std::string msg = e.what();
      if (msg.rfind("gesture '", 0) == 0) throw;
      fail(g, where + ": " + msg);
    }
    if (s.path.length() < 1e-6) continue;  // nothing to move (e.g. distance 0)
    s.fixed = std::isfinite(m.duration_s);
    if (s.fixed && !(m.duration_s > 0.0)) fail(g, where + ": duration must be > 0");
    s.duration_s =
        s.fixed ? m.duration_s : std::max(options_.min_phase_s, amplitudeDuration(s.path.length()));
    s.orientation_end = m.orientation_end;
    s.hand_shape = m.hand_shape;
    p = s.path.end();
    out.push_back(std::move(s));
  }
  return out;
}

MotorPlanner::Timing MotorPlanner::timing(const GestureSpec& g,
                                          const std::vector<std::vector<Segment>>& arm_segments,
                                          bool keyframed) const {
  Timing t;
  const PhaseTimes& pt = g.timing;
  if (!std::isfinite(pt.stroke_start_s)) fail(g, "stroke onset is not a finite time");
  t.stroke_start_s = pt.stroke_start_s;
  double natural = 0.0;
  for (const auto& segs : arm_segments) {
    double d = 0.0;
    for (const auto& s : segs) d += s.duration_s;
    natural = std::max(natural, d);
  }
  if (keyframed && g.keyframes && !g.keyframes->frames.empty()) {
    natural =
        std::max(natural, g.keyframes->frames.back().time_s - g.keyframes->frames.front().time_s);
  }
  if (std::isfinite(pt.stroke_end_s)) {
    if (pt.stroke_end_s < pt.stroke_start_s) fail(g, "stroke ends before it starts");
    t.stroke_end_s = pt.stroke_end_s;
  } else {
    t.stroke_end_s = t.stroke_start_s + natural;
  }
  if (!(pt.hold_s >= 0.0) || !std::isfinite(pt.hold_s)) fail(g, "hold duration must be >= 0");
  t.hold_end_s = t.stroke_end_s + pt.hold_s;
  return t;
}

double MotorPlanner::preparationStart(const GestureSpec& g, const MotorControlProgram& mcp,
                                      const Eigen::Vector3d& p_target, double t_stroke) const {
  if (std::isfinite(g.timing.preparation_start_s)) {
    if (g.timing.preparation_start_s > t_stroke) fail(g, "preparation starts after the stroke");
    return g.timing.preparation_start_s;
  }
  // The preparation's amplitude depends on where the hand is when it starts, which depends on the
  // start: two fixed-point steps from the hand's position at the stroke onset.
  double t = t_stroke;
  for (int k = 0; k < 2; ++k) {
    const double A = (p_target - mcp.point(t).p).norm();
    t = t_stroke - std::max(options_.min_phase_s, amplitudeDuration(A));
  }
  return t;
}

model::ArmJoints MotorPlanner::settledJoints(model::Side side, const model::ArmJoints& seed,
                                             const Eigen::Vector3d& p_WH,
                                             const Eigen::Quaterniond& R_WH,
                                             const Eigen::Vector3d& w_orientation_H,
                                             const model::ArmJoints* other_q) const {
  const TrackingIk& tk = *tracking_ik_;
  const Eigen::Vector4d R_key = R_WH.coeffs();
  const int s = model::index(side);
  const model::ArmJoints other = other_q ? *other_q : rest_q_arm_[1 - s];
  {
    const std::lock_guard<std::mutex> lock(tk.mutex);
    for (const auto& e : tk.cache)
      if (e.side == side && e.seed == seed && e.p == p_WH && e.R == R_key &&
          e.w == w_orientation_H && e.other == other)
        return e.q;
  }
  ik::IkData data(tk.model);
  data.q_arm[s] = seed;
  data.q_arm[1 - s] = other;
  ik::ArmTarget t;
  t.p_WH = p_WH;
  t.R_WH = R_WH.normalized();
  t.w_orientation_H = w_orientation_H;
  tk.solver.updateKinematics(data);
  tk.solver.solveArm(side, t, data);
  // The tracking steps toward their fixed point (the target holds a static frame this way), for
  // at most a second of the IK's time: what the target reaches while it holds a pose (a fixed
  // point further off, along a direction the damping slows, the target does not reach either).
  constexpr double kDt_s = 0.01;
  constexpr int kSettleSteps = 100;
  for (int i = 0; i < kSettleSteps; ++i) {
    tk.solver.stepArm(side, t, kDt_s, data);
    // Settled: under 1 mrad/s of drift left (the wrist moves micrometres more).
    if (data.dq_arm[s].cwiseAbs().maxCoeff() * kDt_s < 1e-5) break;
  }
  const std::lock_guard<std::mutex> lock(tk.mutex);
  const TrackingIk::Entry e{side, seed, other, p_WH, w_orientation_H, R_key, data.q_arm[s]};
  if (tk.cache.size() < TrackingIk::kCacheSize)
    tk.cache.push_back(e);
  else
    tk.cache[tk.next++ % TrackingIk::kCacheSize] = e;
  return data.q_arm[s];
}

Eigen::Vector3d MotorPlanner::TrackedWrists::at(int side, double t_s) const {
  const std::vector<Eigen::Vector3d>& v = p_W[static_cast<std::size_t>(side)];
  const double u = std::clamp((t_s - t0_s) / dt_s, 0.0, static_cast<double>(v.size() - 1));
  const auto i = static_cast<std::size_t>(u);
  const std::size_t j = std::min(i + 1, v.size() - 1);
  const double f = u - static_cast<double>(i);
  return (1.0 - f) * v[i] + f * v[j];
}

void MotorPlanner::trackedWrists(const MotorPlan& plan, double t_end_s, double dt_s,
                                 TrackedWrists& out) const {
  trackedWristsFrom(plan, plan.startTime(), tracking_ik_->rest, t_end_s, dt_s, out);
}

void MotorPlanner::trackedWrists(const MotorPlan& plan, double t_begin_s,
                                 const std::array<model::ArmJoints, 2>& q_arm_start, double t_end_s,
                                 double dt_s, TrackedWrists& out) const {
  std::vector<double> q = tracking_ik_->rest;
  for (int s = 0; s < 2; ++s) {
    const model::ArmChain& ch = model_.arm(static_cast<model::Side>(s));
    for (int i = 0; i < model::kArmDof; ++i)
      q[static_cast<std::size_t>(ch.joint_index[static_cast<std::size_t>(i)])] =
          q_arm_start[static_cast<std::size_t>(s)][i];
  }
  trackedWristsFrom(plan, t_begin_s, q, t_end_s, dt_s, out);
}

void MotorPlanner::trackedWristsFrom(const MotorPlan& plan, double t0,
                                     const std::vector<double>& q_start_rad, double t_end_s,
                                     double dt_s, TrackedWrists& out) const {
  if (!(dt_s > 0.0)) throw MotorError("trackedWrists: the step must be > 0 s");
  out.t0_s = t0;
  out.dt_s = dt_s;
  std::array<std::vector<Eigen::Vector3d>, 2>& p_W = out.p_W;
  const TrackingIk& tk = *tracking_ik_;
  const std::size_t n =
      t_end_s > t0 ? static_cast<std::size_t>(std::floor((t_end_s - t0) / dt_s)) + 1 : 1;
  // As target::Controller::track: the IK integrates from the previous limited command, the
  // joint limiter turns its output into the next command.
  limits::LimiterState cmd;
  tk.limiter.reset(q_start_rad.data(), cmd);
  std::vector<double> target(tk.rest.size());
  ik::IkData data(tk.model);
  PlanSample now, ahead;
  plan.evaluate(t0, ahead, false);
  for (auto& v : p_W) v.resize(n);
  std::array<bool, 2> active{};
  std::array<ik::ArmTarget, 2> arm{};
  for (std::size_t k = 0; k < n; ++k) {
    now = ahead;
    plan.evaluate(t0 + static_cast<double>(k + 1) * dt_s, ahead, false);
    for (std::size_t s = 0; s < 2; ++s) {
      const ArmSample& a = now.arm[s];
      active[s] = a.active;
      if (!a.active) continue;
      ik::ArmTarget& t = arm[s];
      t = ik::ArmTarget{};
      t.p_WH = a.p_WH;
      t.R_WH = a.R_WH.normalized();
      t.w_position = plan.w_position_;
      t.w_orientation_H = a.w_orientation_H;
      if (ahead.arm[s].active) {
        t.v_WH = (ahead.arm[s].p_WH - a.p_WH) / dt_s;
        t.w_WH = ik::orientationError(ahead.arm[s].R_WH.normalized(), t.R_WH) / dt_s;
      }
    }
    // The head's capsules are obstacles to the arms.
    ik::trackingStep(tk.solver, cmd.q_rad.data(), active, arm,
                     ik::GazeTarget{now.gaze_active, now.p_WG}, dt_s, data, target.data());
    tk.limiter.step(target.data(), dt_s, cmd);
    for (int s = 0; s < 2; ++s) {
      const model::ArmChain& ch = model_.arm(static_cast<model::Side>(s));
      model::ArmJoints q;
      for (int i = 0; i < model::kArmDof; ++i)
        q[i] = cmd.q_rad[static_cast<std::size_t>(ch.joint_index[static_cast<std::size_t>(i)])];
      model::ArmData ad;
      model::forwardKinematics(ch, q, ad);
      p_W[static_cast<std::size_t>(s)][k] = ad.X_WT.translation();
    }
  }
}

void MotorPlanner::prefetchFromRest(const GestureSpec& g) const {
  if (!options_.joint_space_moves) return;
  std::vector<ArmMovement> arms = g.arms;
  if (g.symmetry) {
    if (arms.size() != 1) return;
    try {
      arms.push_back(mirrorArm(arms.front(), *g.symmetry));
    } catch (const MotorError&) {
      return;
    }
  }
  if (arms.size() != 2 || arms[0].side == arms[1].side) return;
  // The keys plan() asks for (its two-armed block and addPreparation from rest).
  for (const ArmMovement& a : arms)
    if (!a.p_WH_start.allFinite()) return;
  TwoArmed t;
  try {
    t = settleEachAgainstRest(g, arms);
  } catch (const MotorError&) {
    return;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const ArmMovement& a = arms[i];
    const Eigen::Vector3d shift = heldApart(arms, t, i);  // a posture's preparation goes there
    if (!a.segments.empty() && shift.norm() > kPostureProjectionReport_m)
      settledJoints(a.side, rest_q_arm_[model::index(a.side)], translated(a, shift).p_WH_start,
                    t.R[i], t.w[i], &t.first[1 - i]);
  }
}

void MotorPlanner::clearSettledCache() const {
  const std::lock_guard<std::mutex> lock(tracking_ik_->mutex);
  tracking_ik_->cache.clear();
  tracking_ik_->next = 0;
}

std::pair<double, Eigen::Vector3d> MotorPlanner::strokeEntry(
    const std::vector<Segment>& segs) const {
  if (segs.empty() || !(options_.stroke_entry_speed > 0.0)) return {0.0, Eigen::Vector3d::Zero()};
  Eigen::Vector3d p, d_in;
  segs[0].path.evaluate(0.0, p, d_in);
  if (!(d_in.norm() > 1e-9)) return {0.0, Eigen::Vector3d::Zero()};
  const double a = std::min(options_.stroke_entry_speed, TimeLaw::kMaxBoundarySpeed);
  return {a, d_in * (a / segs[0].duration_s)};
}

Eigen::Vector3d MotorPlanner::strokeEntryVelocity(const GestureSpec& g,
                                                  const ArmMovement& arm) const {
  return strokeEntry(buildSegments(g, arm)).second;
}

double MotorPlanner::addPreparation(const GestureSpec& g, model::Side side,
                                    MotorControlProgram& mcp, const Timing& tm,
                                    const Eigen::Vector3d& p_start,
                                    const Eigen::Quaterniond& q_start, frames::HandShape hand,
                                    const Eigen::Vector3d& weights, const Eigen::Vector3d& v_end_W,
                                    bool settle_position, const HeldJoints& held,
                                    model::ArmJoints& q_arrive, Eigen::Vector3d& p_arrive,
                                    Eigen::Quaterniond& R_arrive) const {
  // The MCP hands the arm over from whatever it does at t_prep (position, velocity and
  // acceleration continue into the quintic move).
  const double t_prep = preparationStart(g, mcp, p_start, tm.stroke_start_s);
  const PointState from = mcp.point(t_prep);
  const Eigen::Quaterniond q_from = mcp.orientation(t_prep);
  const int s = model::index(side);
  const RestState& rest = rest_[s];
  q_arrive = rest_q_arm_[s];
  p_arrive = p_start;
  R_arrive = q_start;
  // At a standstill (at rest, or holding the previous gesture's last pose) the move is planned
  // in joint space from where the target's IK holds the arm; a moving hand is taken over by a
  // task-space quintic that continues its velocity and acceleration.
  const bool standstill = from.v.norm() < 1e-6 && from.a.norm() < 1e-3;
  const bool at_rest =
      standstill && (from.p - rest.p).norm() < 1e-6 && q_from.angularDistance(rest.R) < 1e-6;
  const Eigen::Vector3d w_from = mcp.orientationWeights(t_prep);
  mcp.handOver(t_prep);
  const double T = tm.stroke_start_s - t_prep;
  // The joints the arm stands with where it still stands where the planner last left it.
  const bool stands_held = standstill && held.valid && (from.p - held.p_W).norm() < 1e-6;
  const model::ArmJoints& seed = stands_held ? held.q : rest_q_arm_[s];
  const auto& partner = tm.partner_q[static_cast<std::size_t>(s)];
  if (options_.joint_space_moves && standstill && T > 1e-6) {
    const model::ArmChain& chain = model_.arm(side);
    const model::ArmJoints q_from_j =
        at_rest ? rest_q_arm_[s] : settledJoints(side, seed, from.p, q_from, w_from);
    q_arrive =
        settledJoints(side, q_from_j, p_start, q_start, weights, partner ? &*partner : nullptr);
    const model::ArmJoints qdot_end = jointVelocityFor(chain, q_arrive, v_end_W);
    if (settle_position) {
      model::ArmData d;
      model::forwardKinematics(chain, q_arrive, d);
      p_arrive = d.X_WT.translation();
      R_arrive = Eigen::Quaterniond(d.X_WT.linear()).normalized();
    }
    auto jm = std::make_shared<const JointMove>(
        makeJointMove(chain, T, q_from_j, q_arrive, qdot_end, from.p, q_from, p_arrive, R_arrive));
    mcp.add(
        tagged(LocalMotorProgram::joint(Channel::kPosition, t_prep, jm), g, Phase::kPreparation));
    mcp.add(tagged(LocalMotorProgram::joint(Channel::kOrientation, t_prep, jm, weights), g,
                   Phase::kPreparation));
  } else {
    // The target's IK tracks a task-space move from the configuration it has: where it arrives
    // is, to the settle's accuracy, where it settles the arrival pose from there — from the
    // joints of where the planner last left the arm standing, or is bringing it (a hand taken
    // over on its way there), else rest's.
    if (options_.joint_space_moves)
      q_arrive = settledJoints(side, held.valid ? held.q : rest_q_arm_[s], p_start, q_start,
                               weights, partner ? &*partner : nullptr);
    QuinticMove move = continuing(from, p_start);
    move.v1 = v_end_W;
    mcp.add(tagged(LocalMotorProgram::move(Channel::kPosition, t_prep, tm.stroke_start_s, move), g,
                   Phase::kPreparation));
    mcp.add(
        tagged(LocalMotorProgram::slerp(t_prep, tm.stroke_start_s, q_from, q_start, {}, weights), g,
               Phase::kPreparation));
  }
  mcp.add(tagged(LocalMotorProgram::hand(t_prep, tm.stroke_start_s, hand), g, Phase::kPreparation));
  return t_prep;
}

double MotorPlanner::addHoldAndRetraction(
    const GestureSpec& g, MotorControlProgram& mcp, model::Side side, const Timing& tm,
    const Eigen::Vector3d& p_end, const Eigen::Quaterniond& q_end, frames::HandShape hand_end,
    const Eigen::Vector3d& weights, const model::ArmJoints& q_seed, HeldJoints& held) const {
  const RestState& rest = rest_[model::index(side)];
  const auto& partner = tm.partner_q[static_cast<std::size_t>(model::index(side))];
  const model::ArmJoints q_hold =
      options_.joint_space_moves
          ? settledJoints(side, q_seed, p_end, q_end, weights, partner ? &*partner : nullptr)
          : q_seed;
  held = {true, p_end, q_hold};
  if (tm.hold_end_s > tm.stroke_end_s) {
    QuinticMove hold;
    hold.p0 = hold.p1 = p_end;
    mcp.add(
        tagged(LocalMotorProgram::move(Channel::kPosition, tm.stroke_end_s, tm.hold_end_s, hold), g,
               Phase::kHold));
    mcp.add(
        tagged(LocalMotorProgram::slerp(tm.stroke_end_s, tm.hold_end_s, q_end, q_end, {}, weights),
               g, Phase::kHold));
    mcp.add(
        tagged(LocalMotorProgram::hand(tm.stroke_end_s, tm.hold_end_s, hand_end), g, Phase::kHold));
  }
  if (!g.timing.retract) return kInf;
  held = {true, rest.p, rest_q_arm_[model::index(side)]};
  double t_end = g.timing.retraction_end_s;
  if (!std::isfinite(t_end)) {
    t_end =
        tm.hold_end_s + std::max(options_.min_phase_s, amplitudeDuration((rest.p - p_end).norm()));
  } else if (t_end < tm.hold_end_s) {
    fail(g, "retraction ends before the hold does");
  }
  if (options_.joint_space_moves && t_end > tm.hold_end_s + 1e-6) {
    const model::ArmJoints& q_rest = rest_q_arm_[model::index(side)];
    auto jm = std::make_shared<const JointMove>(
        makeJointMove(model_.arm(side), t_end - tm.hold_end_s, q_hold, q_rest,
                      model::ArmJoints::Zero(), p_end, q_end, rest.p, rest.R));
    mcp.add(tagged(LocalMotorProgram::joint(Channel::kPosition, tm.hold_end_s, jm), g,
                   Phase::kRetraction));
    mcp.add(tagged(LocalMotorProgram::joint(Channel::kOrientation, tm.hold_end_s, jm, weights), g,
                   Phase::kRetraction));
  } else {
    QuinticMove back;
    back.p0 = p_end;
    back.p1 = rest.p;
    mcp.add(tagged(LocalMotorProgram::move(Channel::kPosition, tm.hold_end_s, t_end, back), g,
                   Phase::kRetraction));
    mcp.add(tagged(LocalMotorProgram::slerp(tm.hold_end_s, t_end, q_end, rest.R, {}, weights), g,
                   Phase::kRetraction));
  }
  mcp.add(tagged(LocalMotorProgram::hand(tm.hold_end_s, t_end, rest.hand), g, Phase::kRetraction));
  return t_end;
}

std::array<double, 2> MotorPlanner::planArm(const GestureSpec& g, const ArmMovement& arm,
                                            std::vector<Segment> segs, const Timing& tm,
                                            MotorPlan& plan) const {
  MotorControlProgram& mcp = plan.arms_[model::index(arm.side)];
  const OrientationPriority prio = priorityOf(arm);
  const Eigen::Vector3d weights = orientationWeights(prio, options_.secondary_orientation_weight);
  Eigen::Quaterniond q_start;
  try {
    q_start = handRotation(arm.orientation, prio);
  } catch (const MotorError& e) {
    fail(g, std::string(sideName(arm.side)) + " arm: " + e.what());
  }

  // Segment durations filling the stroke.
  const double stroke = tm.stroke_end_s - tm.stroke_start_s;
  double fixed = 0.0, free = 0.0;
  for (const auto& s : segs) (s.fixed ? fixed : free) += s.duration_s;
  if (!segs.empty()) {
    if (fixed > stroke + 1e-9) {
      fail(g, "fixed segment durations (" + std::to_string(fixed) + " s) exceed the stroke (" +
                  std::to_string(stroke) + " s)");
    }
    const double scale_free = free > 0.0 ? (stroke - fixed) / free : 1.0;
    const double scale_fixed = free > 0.0 ? 1.0 : (fixed > 0.0 ? stroke / fixed : 1.0);
    for (auto& s : segs) s.duration_s *= s.fixed ? scale_fixed : scale_free;
    for (const auto& s : segs) {
      if (!(s.duration_s > 1e-6)) fail(g, "the stroke is too short for its movement segments");
    }
  }

  // Join speeds: tangent-continuous joins at the smaller mean speed, corners at rest; the first
  // segment entered at speed (the preparation flows into it).
  const std::size_t n = segs.size();
  std::vector<TimeLaw> laws(n);
  const auto [entry_a, v_entry] = strokeEntry(segs);  // the stroke's start velocity (m/s)
  if (n > 0) laws[0].a = entry_a;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Eigen::Vector3d p, d_out, d_in;
    segs[i].path.evaluate(1.0, p, d_out);
    segs[i + 1].path.evaluate(0.0, p, d_in);
    const double n_out = d_out.norm(), n_in = d_in.norm();
    if (n_out < 1e-9 || n_in < 1e-9) continue;
    const double angle = std::acos(std::clamp(d_out.dot(d_in) / (n_out * n_in), -1.0, 1.0));
    if (angle > options_.join_tangent_tolerance_rad) continue;
    const double Ti = segs[i].duration_s, Tn = segs[i + 1].duration_s;
    const double speed =
        std::min({segs[i].path.length() / Ti, segs[i + 1].path.length() / Tn,
                  TimeLaw::kMaxBoundarySpeed * n_out / Ti, TimeLaw::kMaxBoundarySpeed * n_in / Tn});
    laws[i].b = speed * Ti / n_out;
    laws[i + 1].a = speed * Tn / n_in;
  }

  // A static posture is held in the pose where the target's IK holds the arm for it (the commanded
  // orientation traded as the target trades it), not centimetres away from where the arm stops:
  // the target then meets the held pose exactly, and its IK has nothing left to trade on the way.
  model::ArmJoints q_arrive;
  Eigen::Vector3d p_arrive;
  Eigen::Quaterniond R_arrive;
  const double t_prep = addPreparation(
      g, arm.side, mcp, tm, arm.p_WH_start, q_start, arm.hand_shape, weights, v_entry, n == 0,
      plan.held_[static_cast<std::size_t>(model::index(arm.side))], q_arrive, p_arrive, R_arrive);

  double t = tm.stroke_start_s;
  Eigen::Quaterniond q = R_arrive;
  frames::HandShape hand = arm.hand_shape;
  if (n == 0 && (p_arrive - arm.p_WH_start).norm() > kPostureProjectionReport_m) {
    FeasibilityIssue issue;
    issue.side = arm.side;
    issue.gesture = gestureName(g);
    issue.t_begin_s = tm.stroke_start_s;
    issue.t_end_s = tm.hold_end_s;
    issue.worst_position_error_m = (p_arrive - arm.p_WH_start).norm();
    issue.worst_at_s = tm.stroke_start_s;
    issue.reason = "posture held where the target's IK holds the wrist with this hand orientation";
    plan.report_.infeasible.push_back(issue);
  }
  Eigen::Vector3d p_end = p_arrive;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = segs[i];
    const double t1 = (i + 1 == n) ? tm.stroke_end_s : t + s.duration_s;
    mcp.add(tagged(LocalMotorProgram::path(t, t1, s.path, laws[i]), g, Phase::kStroke));
    if (s.path.kind() == StrokePath::Kind::kArc) {
      mcp.add(tagged(LocalMotorProgram::arcTurn(t, t1, q, s.path, laws[i], weights), g,
                     Phase::kStroke));
      q = (s.path.rotationAt(1.0) * q).normalized();
    } else {
      Eigen::Quaterniond q1 = q;
      if (s.orientation_end) {
        try {
          q1 = handRotation(*s.orientation_end, prio);
        } catch (const MotorError& e) {
          fail(g, std::string(sideName(arm.side)) + " arm, segment " + std::to_string(i + 1) +
                      ": " + e.what());
        }
      }
      mcp.add(tagged(LocalMotorProgram::slerp(t, t1, q, q1, {}, weights), g, Phase::kStroke));
      q = q1;
    }
    if (s.hand_shape) hand = *s.hand_shape;
    mcp.add(tagged(LocalMotorProgram::hand(t, t1, hand), g, Phase::kStroke));
    p_end = s.path.end();
    t = t1;
  }
  if (n == 0 && tm.stroke_end_s > tm.stroke_start_s) {
    // A static posture: held through the stroke.
    QuinticMove hold;
    hold.p0 = hold.p1 = p_end;
    mcp.add(tagged(
        LocalMotorProgram::move(Channel::kPosition, tm.stroke_start_s, tm.stroke_end_s, hold), g,
        Phase::kStroke));
    mcp.add(tagged(LocalMotorProgram::slerp(tm.stroke_start_s, tm.stroke_end_s, q, q, {}, weights),
                   g, Phase::kStroke));
    mcp.add(tagged(LocalMotorProgram::hand(tm.stroke_start_s, tm.stroke_end_s, hand), g,
                   Phase::kStroke));
  }
  const double t_end =
      addHoldAndRetraction(g, mcp, arm.side, tm, p_end, q, hand, weights, q_arrive,
                           plan.held_[static_cast<std::size_t>(model::index(arm.side))]);
  mcp.addActivity(t_prep, t_end);
  return {t_prep, t_end};
}

std::vector<model::Side> MotorPlanner::keyframeSides(const GestureSpec& g) const {
  std::vector<model::Side> sides;
  if (!g.keyframes) return sides;
  for (int s = 0; s < 2; ++s) {
    const model::Side side = static_cast<model::Side>(s);
    bool used = false;
    for (const auto& f : g.keyframes->frames) {
      for (const auto& jp : f.posture)
        used = used || skeleton_.isArmJoint(side, skeleton_.jointIndex(jp.joint));
    }
    if (used) sides.push_back(side);
  }
  return sides;
}

bool MotorPlanner::keyframesMoveHead(const GestureSpec& g) const {
  if (!g.keyframes || !skeleton_.hasHead()) return false;
  for (const auto& f : g.keyframes->frames)
    for (const auto& jp : f.posture)
      if (skeleton_.isHeadJoint(skeleton_.jointIndex(jp.joint))) return true;
  return false;
}

std::vector<VirtualHuman::Posture> MotorPlanner::keyframePostures(
    const GestureSpec& g, std::vector<std::string>* warnings) const {
  std::vector<VirtualHuman::Posture> out;
  if (!g.keyframes) return out;
  VirtualHuman::Posture q = skeleton_.zeroPosture();
  std::set<std::string> warned;
  auto warn = [&](const std::string& key, const std::string& what) {
    if (warnings && warned.insert(key).second)
      warnings->push_back("gesture '" + gestureName(g) + "': " + what);
  };
  for (const Keyframe& f : g.keyframes->frames) {
    for (const JointPosture& jp : f.posture) {
      const int j = skeleton_.jointIndex(jp.joint);
      if (j < 0) {
        if (!skeleton_.isIgnored(jp.joint))
          warn(jp.joint, "keyframe joint '" + jp.joint + "' is not in the virtual human; ignored");
        continue;
      }
      const int dof = skeleton_.joints()[static_cast<std::size_t>(j)].dof;
      if (static_cast<int>(jp.angles_deg.size()) > dof) {
        warn(jp.joint + "#dof", "keyframe joint '" + jp.joint + "' has more values than its " +
                                    std::to_string(dof) + " DOF; extra values ignored");
      }
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      for (int k = 0; k < std::min<int>(dof, static_cast<int>(jp.angles_deg.size())); ++k) {
        if (!std::isfinite(jp.angles_deg[static_cast<std::size_t>(k)])) {
          fail(g, "keyframe joint '" + jp.joint + "' has a non-finite angle");
        }
        a[k] = jp.angles_deg[static_cast<std::size_t>(k)] * kDeg;
      }
      q[static_cast<std::size_t>(j)] = a;
    }
    out.push_back(q);
  }
  return out;
}

std::vector<MotorPlanner::KeyPose> MotorPlanner::keyframeWristPoses(
    const GestureSpec& g, model::Side side, std::vector<std::string>* warnings) const {
  std::vector<KeyPose> out;
  for (const VirtualHuman::Posture& q : keyframePostures(g, warnings)) {
    KeyPose k;
    HandOrientation o;
    skeleton_.robotWrist(model_, side, q, k.p_WH, o);
    k.R_WH = handRotation(o, OrientationPriority::kPalm);
    out.push_back(k);
  }
  const double alpha = g.keyframes->amplitude;
  if (!(alpha > 0.0 && alpha <= 1.0)) fail(g, "keyframe amplitude must be in (0, 1]");
  if (alpha < 1.0 && !out.empty()) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const KeyPose& k : out) c += k.p_WH;
    c /= static_cast<double>(out.size());
    for (KeyPose& k : out) k.p_WH = c + alpha * (k.p_WH - c);
  }
  return out;
}

model::HeadJoints MotorPlanner::headJointsAlong(const Eigen::Vector3d& d_W) const {
  // Gauss-Newton on the gaze axis's direction from the zero pose (the roll about the axis, which
  // does not change where the head looks, projected out): quadratic convergence on a pan/tilt
  // head, whose solution nearest zero is (yaw, pitch) of d_W.
  const model::HeadChain& head = model_.head();
  model::HeadJoints q = model::HeadJoints::Zero();
  model::HeadData hd;
  const Eigen::Vector3d d = d_W.normalized();
  for (int it = 0; it < 60; ++it) {
    model::forwardKinematicsAndJacobian(head, q, hd);
    const Eigen::Vector3d a = hd.X_WT.linear().col(0);
    const Eigen::Vector3d ax = a.cross(d);
    const double sn = ax.norm(), angle = std::atan2(sn, a.dot(d));
    if (angle < 1e-12) break;  // the rounding of a unit direction
    // Straight behind: turn about the first joint's axis to leave the singular direction.
    const Eigen::Vector3d omega =
        sn > 1e-12 ? Eigen::Vector3d(ax * (std::min(angle, 0.5) / sn))
                   : Eigen::Vector3d(hd.J_W.block<3, 1>(3, 0).normalized() * 0.5);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
    const Eigen::Matrix<double, 3, model::kHeadDof> J = P * hd.J_W.bottomRows<3>();
    Eigen::Matrix2d M = J.transpose() * J;
    M.diagonal().array() += 1e-12;
    q += M.ldlt().solve(J.transpose() * omega);
  }
  return q;
}

Eigen::Vector3d MotorPlanner::gazePointOf(const model::HeadJoints& q) const {
  model::HeadData hd;
  model::forwardKinematics(model_.head(), q, hd);
  return hd.X_WT.translation() + hd.X_WT.linear().col(0);
}

std::vector<HeadKey> MotorPlanner::keyframeHeadKeys(const GestureSpec& g,
                                                    std::vector<std::string>* warnings) const {
  std::vector<HeadKey> out;
  if (!keyframesMoveHead(g)) return out;
  const std::vector<VirtualHuman::Posture> postures = keyframePostures(g, nullptr);
  const model::HeadChain& head = model_.head();
  const double t0 = g.keyframes->frames.front().time_s;
  double worst_roll = 0.0;
  std::size_t worst_roll_key = 0;
  char buf[256];
  for (std::size_t i = 0; i < postures.size(); ++i) {
    const VirtualHuman::HeadAngles a = skeleton_.headAngles(postures[i]);
    HeadKey k;
    k.gesture = gestureName(g);
    k.index = static_cast<int>(i);
    k.t_s = g.keyframes->frames[i].time_s;
    k.roll_rad = a.roll_rad;
    k.q_asked = headJointsAlong(a.forward_V);
    for (int j = 0; j < model::kHeadDof; ++j)
      if (std::abs(k.q_asked[j]) < 1e-12) k.q_asked[j] = 0.0;  // straight ahead is 0, not -0
    for (int j = 0; j < model::kHeadDof; ++j) {
      k.q[j] = std::clamp(k.q_asked[j], head_lower_[j], head_upper_[j]);
      if (std::abs(k.q[j] - k.q_asked[j]) > 1e-9) {
        k.clamped = true;
        if (warnings) {
          std::snprintf(buf, sizeof buf,
                        "key %zu (+%.3f s) turns the head's %s to %.1f deg, beyond its limit "
                        "%.1f deg; clamped",
                        i + 1, k.t_s - t0, head.joint_names[static_cast<std::size_t>(j)].c_str(),
                        k.q_asked[j] / kDeg, k.q[j] / kDeg);
          warnings->push_back("gesture '" + gestureName(g) + "': " + buf);
        }
      }
    }
    k.p_WG = gazePointOf(k.q);
    if (std::abs(a.roll_rad) > std::abs(worst_roll)) {
      worst_roll = a.roll_rad;
      worst_roll_key = i;
    }
    out.push_back(k);
  }
  // Below half a degree it is rounding, or a posture's Euler order (a turned and nodded head).
  if (warnings && std::abs(worst_roll) > 0.5 * kDeg) {
    std::snprintf(buf, sizeof buf,
                  "the head's roll (up to %.1f deg, key %zu) is dropped: the robot's head only "
                  "pans and tilts",
                  worst_roll / kDeg, worst_roll_key + 1);
    warnings->push_back("gesture '" + gestureName(g) + "': " + buf);
  }
  return out;
}

std::array<double, 2> MotorPlanner::planKeyframes(const GestureSpec& g, model::Side side,
                                                  const Timing& tm, MotorPlan& plan) const {
  const KeyframeAnimation& kf = *g.keyframes;
  MotorControlProgram& mcp = plan.arms_[model::index(side)];
  const std::vector<KeyPose> keys = keyframeWristPoses(g, side);  // plan() warned
  std::vector<double> times;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Quaterniond> orients;
  const double t0 = kf.frames.front().time_s;
  const double span = kf.frames.back().time_s - t0;
  const double stroke = tm.stroke_end_s - tm.stroke_start_s;
  // Keys keep their relative spacing; a fixed stroke end stretches them to fill the stroke.
  const double scale = span > 0.0 ? stroke / span : 1.0;
  for (std::size_t i = 0; i < kf.frames.size(); ++i) {
    const double tk = tm.stroke_start_s + (kf.frames[i].time_s - t0) * scale;
    if (!times.empty() && !(tk > times.back() + 1e-6)) fail(g, "keyframe times must increase");
    times.push_back(tk);
    points.push_back(keys[i].p_WH);
    orients.push_back(keys[i].R_WH);
  }
  const Eigen::Vector3d weights =
      orientationWeights(OrientationPriority::kPalm, options_.secondary_orientation_weight);
  model::ArmJoints q_arrive;
  Eigen::Vector3d p_arrive;
  Eigen::Quaterniond R_arrive;
  const double t_prep = addPreparation(g, side, mcp, tm, points.front(), orients.front(),
                                       kf.hand_shape, weights, Eigen::Vector3d::Zero(), false,
                                       plan.held_[static_cast<std::size_t>(model::index(side))],
                                       q_arrive, p_arrive, R_arrive);
  const Eigen::Vector3d p_end = points.back();
  const Eigen::Quaterniond q_end = orients.back();
  if (times.size() > 1) {
    mcp.add(tagged(LocalMotorProgram::keySpline(times, points), g, Phase::kStroke));
    mcp.add(tagged(LocalMotorProgram::keyOrientations(times, orients, weights), g, Phase::kStroke));
    mcp.add(tagged(LocalMotorProgram::hand(times.front(), times.back(), kf.hand_shape), g,
                   Phase::kStroke));
  }
  const double t_end =
      addHoldAndRetraction(g, mcp, side, tm, p_end, q_end, kf.hand_shape, weights, q_arrive,
                           plan.held_[static_cast<std::size_t>(model::index(side))]);
  mcp.addActivity(t_prep, t_end);
  return {t_prep, t_end};
}

double MotorPlanner::gazeShiftDuration(const Eigen::Vector3d& from_W,
                                       const Eigen::Vector3d& to_W) const {
  // The gaze direction turns by the angle between the two points seen from the head; a quintic
  // move peaks at 15/8 of its mean speed, which must stay within the head's joint speed (each of
  // pan and tilt turns by at most that angle).
  const Eigen::Vector3d a = from_W - gaze_origin_W_, b = to_W - gaze_origin_W_;
  const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
  return 1.875 * angle / head_speed_rad_s_;
}

void MotorPlanner::planGaze(const GestureSpec& g, double t_prep, const Timing& tm, MotorPlan& plan,
                            std::vector<HeadKey>* keys) const {
  MotorControlProgram& mcp = plan.head_;
  // The gaze points of the stroke: the gesture's one, or the keys' at their plan times (spaced
  // as given; a fixed stroke end stretches them to fill the stroke, as an arm's keys).
  std::vector<double> times;
  std::vector<Eigen::Vector3d> points;
  if (keys) {
    if (keys->empty()) fail(g, "keyframed head without keys");
    const double t0 = keys->front().t_s;
    const double span = keys->back().t_s - t0;
    const double scale = span > 0.0 ? (tm.stroke_end_s - tm.stroke_start_s) / span : 1.0;
    for (HeadKey& k : *keys) {
      const double tk = tm.stroke_start_s + (k.t_s - t0) * scale;
      if (!times.empty() && !(tk > times.back() + 1e-6)) fail(g, "keyframe times must increase");
      k.t_s = tk;
      times.push_back(tk);
      points.push_back(k.p_WG);
    }
  } else {
    times.push_back(tm.stroke_start_s);
    points.push_back(g.gaze->p_WG);
  }
  const Eigen::Vector3d target = points.front(), last = points.back();
  if (!target.allFinite() || !last.allFinite()) fail(g, "gaze target is not finite");
  if (!std::isfinite(t_prep)) t_prep = tm.stroke_start_s - options_.gaze_shift_s;
  // An earlier gesture on the other arm may still hold the head (the scheduler hands the head
  // over rather than hold this gesture's arm back): its gaze stays as long as this one's shift
  // can still start in time.
  const std::vector<LocalMotorProgram>& held = mcp.programs(Channel::kGaze);
  if (!held.empty() && held.back().end() > t_prep)
    t_prep =
        std::max(t_prep, std::min(held.back().end(), tm.stroke_start_s - options_.gaze_shift_s));
  // The shift must be slow enough for the head: start earlier where the arm's preparation is too
  // short (two fixed-point steps: where the gaze is then depends on when it starts).
  for (int k = 0; k < 2; ++k) {
    const double need = gazeShiftDuration(mcp.point(t_prep, Channel::kGaze).p, target);
    t_prep = std::min(t_prep, tm.stroke_start_s - need);
  }
  const PointState from = mcp.point(t_prep, Channel::kGaze);
  mcp.handOver(t_prep);
  std::erase_if(plan.head_keys_, [t_prep](const HeadKey& k) { return k.t_s > t_prep; });
  mcp.add(tagged(
      LocalMotorProgram::move(Channel::kGaze, t_prep, tm.stroke_start_s, continuing(from, target)),
      g, Phase::kPreparation));
  std::optional<LocalMotorProgram> spline;
  if (times.size() > 1) {
    spline = tagged(LocalMotorProgram::keySpline(times, points, Channel::kGaze), g, Phase::kStroke);
    mcp.add(*spline);
    if (tm.hold_end_s > times.back()) {
      QuinticMove hold;
      hold.p0 = hold.p1 = last;
      mcp.add(tagged(LocalMotorProgram::move(Channel::kGaze, times.back(), tm.hold_end_s, hold), g,
                     Phase::kHold));
    }
  } else {
    QuinticMove hold;
    hold.p0 = hold.p1 = target;
    mcp.add(tagged(LocalMotorProgram::move(Channel::kGaze, tm.stroke_start_s, tm.hold_end_s, hold),
                   g, Phase::kStroke));
  }
  double t_end = kInf;
  const double hold_end = std::max(tm.hold_end_s, times.back());
  if (g.timing.retract) {
    t_end = hold_end + std::max(options_.gaze_shift_s, gazeShiftDuration(last, gaze_rest_.p));
    QuinticMove back;
    back.p0 = last;
    back.p1 = gaze_rest_.p;
    mcp.add(tagged(LocalMotorProgram::move(Channel::kGaze, hold_end, t_end, back), g,
                   Phase::kRetraction));
  }
  mcp.addActivity(t_prep, t_end);
  if (!keys) return;
  // Keys closer than the head can turn or accelerate: the target's head then lags them, and
  // its joint limiter, braking at the acceleration limit, overshoots the turns. Checked on the
  // head joints that look along the spline's gaze direction (seen from the head, as the
  // sampler's gaze error) on a 5 ms grid.
  if (spline) {
    constexpr double kStep_s = 0.005;
    const model::HeadChain& head = model_.head();
    std::array<model::HeadJoints, 3> q{model::HeadJoints::Zero(), model::HeadJoints::Zero(),
                                       model::HeadJoints::Zero()};
    double worst_v = 0.0, worst_a = 0.0, worst_v_at = 0.0, worst_a_at = 0.0;
    int worst_v_j = 0, worst_a_j = 0;
    int n = 0;
    for (double t = times.front(); t <= times.back() + 1e-9; t += kStep_s, ++n) {
      q[0] = q[1];
      q[1] = q[2];
      q[2] = headJointsAlong(spline->point(t, Derivatives::kNone).p - gaze_origin_W_);
      for (int j = 0; j < model::kHeadDof; ++j) {
        const auto& l = head.limits[static_cast<std::size_t>(j)];
        if (n >= 1) {
          const double v = std::abs(q[2][j] - q[1][j]) / kStep_s / l.velocity_rad_s;
          if (v > worst_v) {
            worst_v = v;
            worst_v_j = j;
            worst_v_at = t;
          }
        }
        if (n >= 2 && l.acceleration_rad_s2 > 0.0) {
          const double a = std::abs(q[2][j] - 2.0 * q[1][j] + q[0][j]) / (kStep_s * kStep_s) /
                           l.acceleration_rad_s2;
          if (a > worst_a) {
            worst_a = a;
            worst_a_j = j;
            worst_a_at = t - kStep_s;
          }
        }
      }
    }
    char buf[256];
    if (worst_v > options_.head_velocity_fraction) {
      const auto& l = head.limits[static_cast<std::size_t>(worst_v_j)];
      std::snprintf(buf, sizeof buf,
                    "the head's keys turn its %s at up to %.2f rad/s (+%.3f s), beyond the "
                    "%.2f rad/s it may use; the head will lag them",
                    head.joint_names[static_cast<std::size_t>(worst_v_j)].c_str(),
                    worst_v * l.velocity_rad_s, worst_v_at - times.front(),
                    options_.head_velocity_fraction * l.velocity_rad_s);
      plan.report_.warnings.push_back("gesture '" + gestureName(g) + "': " + buf);
    }
    if (worst_a > 1.0) {
      const auto& l = head.limits[static_cast<std::size_t>(worst_a_j)];
      std::snprintf(buf, sizeof buf,
                    "the head's keys accelerate its %s at up to %.1f rad/s^2 (+%.3f s), beyond "
                    "its limit %.1f rad/s^2; the head will lag them and overshoot their turns",
                    head.joint_names[static_cast<std::size_t>(worst_a_j)].c_str(),
                    worst_a * l.acceleration_rad_s2, worst_a_at - times.front(),
                    l.acceleration_rad_s2);
      plan.report_.warnings.push_back("gesture '" + gestureName(g) + "': " + buf);
    }
  }
  plan.head_keys_.insert(plan.head_keys_.end(), keys->begin(), keys->end());
}

MotorPlan MotorPlanner::plan(const MotorRequest& request, bool check_feasibility) const {
  MotorPlan plan;
  plan.arms_ = {MotorControlProgram(rest_[0]), MotorControlProgram(rest_[1])};
  RestState gr = gaze_rest_;
  plan.head_ = MotorControlProgram(gr);
  plan.checker_ = checker_;
  plan.gaze_origin_W_ = gaze_origin_W_;
  plan.report_.checker = checker_->name();

  std::vector<const GestureSpec*> order;
  for (const auto& g : request.gestures) order.push_back(&g);
  std::stable_sort(order.begin(), order.end(), [](const GestureSpec* a, const GestureSpec* b) {
    return a->timing.stroke_start_s < b->timing.stroke_start_s;
  });

  for (const GestureSpec* gp : order) {
    const GestureSpec& g = *gp;
    std::vector<ArmMovement> arms = g.arms;
    if (g.symmetry) {
      if (arms.size() != 1) fail(g, "a symmetrical gesture gives exactly one (the dominant) arm");
      try {
        arms.push_back(mirrorArm(arms.front(), *g.symmetry));
      } catch (const MotorError& e) {
        fail(g, e.what());
      }
    }
    std::vector<model::Side> kf_sides;
    std::vector<HeadKey> head_keys;
    if (g.keyframes) {
      if (g.keyframes->frames.empty()) fail(g, "keyframe animation without frames");
      (void)keyframePostures(g, &plan.report_.warnings);  // its warnings, once per gesture
      kf_sides = keyframeSides(g);
      head_keys = keyframeHeadKeys(g, &plan.report_.warnings);
      if (kf_sides.empty() && head_keys.empty()) {
        plan.report_.warnings.push_back(
            "gesture '" + gestureName(g) +
            "': keyframes move no arm or head joint of the virtual human; ignored");
      }
      if (!head_keys.empty() && g.gaze) {
        plan.report_.warnings.push_back("gesture '" + gestureName(g) +
                                        "': the head's keyframes replace its gaze target");
      }
    }
    std::array<bool, 2> used{false, false};
    for (const auto& a : arms) {
      if (used[model::index(a.side)])
        fail(g, std::string("two movements for the ") + sideName(a.side) + " arm");
      used[model::index(a.side)] = true;
    }
    for (model::Side s : kf_sides) {
      if (used[model::index(s)]) {
        fail(g, std::string("the ") + sideName(s) + " arm has both a movement and keyframes");
      }
    }
    if (arms.empty() && kf_sides.empty() && head_keys.empty() && !g.gaze) {
      plan.report_.warnings.push_back("gesture '" + gestureName(g) + "' moves nothing; ignored");
      continue;
    }
    std::vector<std::vector<Segment>> segs;
    for (const auto& a : arms) segs.push_back(buildSegments(g, a));
    Timing tm = timing(g, segs, !kf_sides.empty() || !head_keys.empty());
    if (options_.joint_space_moves && arms.size() == 2) {
      // Each arm against the other at rest first (a Jacobi step: symmetric gestures stay mirror
      // images), then each planned against the other's result. (A second step oscillates: the
      // hands then stop farther apart, not nearer, on the kitchen study's size gestures.)
      const TwoArmed two = settleEachAgainstRest(g, arms);
      for (std::size_t i = 0; i < 2; ++i)
        tm.partner_q[static_cast<std::size_t>(model::index(arms[i].side))] = two.first[1 - i];
      // Where the other arm keeps this one from its stroke start (the target's IK holds the
      // capsules apart), the whole movement moves to where the arm is held: the hands stop short
      // of each other alike, the stroke keeps its shape, and it is reported as projected.
      for (std::size_t i = 0; i < 2; ++i) {
        const ArmMovement& a = arms[i];
        if (a.segments.empty()) continue;  // a posture is held in the settled pose anyway
        const Eigen::Vector3d shift = heldApart(arms, two, i);
        if (!(shift.norm() > kPostureProjectionReport_m)) continue;
        arms[i] = translated(a, shift);
        segs[i] = buildSegments(g, arms[i]);
        FeasibilityIssue issue;
        issue.side = a.side;
        issue.gesture = gestureName(g);
        issue.t_begin_s = tm.stroke_start_s;
        issue.t_end_s = tm.hold_end_s;
        issue.worst_position_error_m = shift.norm();
        issue.worst_at_s = tm.stroke_start_s;
        issue.reason =
            "movement moved to where the target's IK holds the wrist beside the other arm";
        plan.report_.infeasible.push_back(issue);
      }
    }
    double t_prep = kInf;
    for (std::size_t i = 0; i < arms.size(); ++i) {
      t_prep = std::min(t_prep, planArm(g, arms[i], std::move(segs[i]), tm, plan)[0]);
    }
    for (model::Side s : kf_sides) t_prep = std::min(t_prep, planKeyframes(g, s, tm, plan)[0]);
    if (!head_keys.empty())
      planGaze(g, t_prep, tm, plan, &head_keys);
    else if (g.gaze)
      planGaze(g, t_prep, tm, plan);
  }

  // Plan span: every finite boundary of every limb.
  double t0 = kInf, t1 = -kInf;
  for (const MotorControlProgram* m : {&plan.arms_[0], &plan.arms_[1], &plan.head_}) {
    for (double b : m->boundaries()) {
      if (!std::isfinite(b)) continue;
      t0 = std::min(t0, b);
      t1 = std::max(t1, b);
    }
  }
  if (!std::isfinite(t0)) t0 = t1 = 0.0;
  plan.t_start_s_ = t0;
  plan.t_end_s_ = t1;
  if (check_feasibility) checkFeasibility(plan);
  return plan;
}

struct MotorPlanner::FeasibilityFindings {
  std::vector<FeasibilityIssue> orientation_limited, infeasible;
  std::array<std::vector<MotorPlan::Projection>, 2> projections;
};

void MotorPlanner::assessFeasibility(const MotorPlan& plan, FeasibilityFindings& out) const {
  const double dt = 1.0 / options_.feasibility_check_rate_hz;
  std::vector<double> times;
  std::vector<char> key;
  std::vector<PoseQuery> poses;
  std::vector<FeasibilityResult> results;
  for (int s = 0; s < 2; ++s) {
    const model::Side side = static_cast<model::Side>(s);
    const MotorControlProgram& mcp = plan.arms_[s];
    // Scan times: a grid over each activity interval plus every program boundary (key poses).
    std::vector<std::pair<double, bool>> scan;
    for (double b : mcp.boundaries()) scan.emplace_back(b, true);
    for (const auto& a : mcp.activity()) {
      const double end = std::min(a[1], plan.t_end_s_);
      const long n = static_cast<long>(std::ceil((end - a[0]) / dt - 1e-9));
      for (long k = 0; k < n; ++k) scan.emplace_back(a[0] + static_cast<double>(k) * dt, false);
    }
    std::sort(scan.begin(), scan.end());
    times.clear();
    key.clear();
    poses.clear();
    for (const auto& [t, is_key] : scan) {
      if (!std::isfinite(t) || !mcp.active(t)) continue;
      if (!times.empty() && t - times.back() < 1e-9) {
        key.back() = key.back() || is_key;
        poses.back().key = key.back() != 0;
        continue;
      }
      PoseQuery q;
      q.p_WH = mcp.point(t, Channel::kPosition, Derivatives::kNone).p;
      q.R_WH = mcp.orientation(t);
      q.w_orientation_H = mcp.orientationWeights(t);
      q.key = is_key;
      times.push_back(t);
      key.push_back(is_key);
      poses.push_back(q);
    }
    checker_->checkPath(side, poses, results);

    const std::size_t n = times.size();
    auto gestureAt = [&](double t) {
      const LocalMotorProgram* l = nullptr;
      for (const auto& p : mcp.programs(Channel::kPosition)) {
        if (p.start() <= t) l = &p;
      }
      return l != nullptr ? l->gesture + " (" + phaseName(l->phase) + ")" : std::string();
    };
    // Orientation shortfalls at reachable positions: reported per run of consecutive poses.
    for (std::size_t i = 0; i < n;) {
      if (results[i].feasible || !results[i].position_reachable) {
        ++i;
        continue;
      }
      FeasibilityIssue issue;
      issue.side = side;
      issue.gesture = gestureAt(times[i]);
      issue.t_begin_s = times[i];
      issue.reason = results[i].reason;
      std::size_t j = i;
      for (; j < n && !results[j].feasible && results[j].position_reachable; ++j) {
        issue.t_end_s = times[j];
        if (results[j].orientation_error_rad > issue.worst_position_error_m) {
          issue.worst_position_error_m = results[j].orientation_error_rad;
          issue.worst_at_s = times[j];
        }
      }
      out.orientation_limited.push_back(issue);
      i = j;
    }
    // Positions out of reach: reported, and their corrections stored for MotorPlan::evaluate.
    auto out_of_reach = [&](std::size_t k) {
      return !results[k].feasible && !results[k].position_reachable;
    };
    std::size_t i = 0;
    while (i < n) {
      if (!out_of_reach(i)) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < n && out_of_reach(j + 1)) ++j;
      FeasibilityIssue issue;
      issue.side = side;
      issue.gesture = gestureAt(times[i]);
      issue.t_begin_s = times[i];
      issue.t_end_s = times[j];
      issue.reason = results[i].reason;
      double worst = -1.0;
      MotorPlan::Projection pr;
      pr.open_begin = i == 0;
      pr.open_end = j + 1 == n;
      const std::size_t k0 = i == 0 ? 0 : i - 1, k1 = j + 1 == n ? j : j + 1;
      for (std::size_t k = k0; k <= k1; ++k) {
        const FeasibilityResult& r = results[k];
        pr.t_s.push_back(times[k]);
        if (!out_of_reach(k)) {
          pr.dp_W.push_back(Eigen::Vector3d::Zero());
          pr.dR_W.push_back(Eigen::Quaterniond::Identity());
          continue;
        }
        pr.dp_W.push_back(r.p_WH - poses[k].p_WH);
        pr.dR_W.push_back((r.R_WH * poses[k].R_WH.conjugate()).normalized());
        const double e = std::max(r.position_error_m, r.orientation_error_rad);
        if (e > worst) {
          worst = e;
          issue.worst_position_error_m = r.position_error_m;
          issue.worst_at_s = times[k];
          issue.reason = r.reason;
        }
      }
      out.infeasible.push_back(issue);
      out.projections[static_cast<std::size_t>(s)].push_back(std::move(pr));
      i = j + 1;
    }
  }
}

void MotorPlanner::checkFeasibility(MotorPlan& plan, const util::JobRunner* runner,
                                    const std::function<void()>& alongside) const {
  // The checks only read the plan; what they find is added once they (and `alongside`) ended.
  FeasibilityFindings found;
  const std::function<void()> assess = [&] { assessFeasibility(plan, found); };
  if (runner != nullptr && alongside) {
    const std::array<std::function<void()>, 2> jobs{assess, alongside};
    runner->run(jobs);
  } else {
    assess();
    if (alongside) alongside();
  }
  plan.report_.orientation_limited.insert(plan.report_.orientation_limited.end(),
                                          found.orientation_limited.begin(),
                                          found.orientation_limited.end());
  plan.report_.infeasible.insert(plan.report_.infeasible.end(), found.infeasible.begin(),
                                 found.infeasible.end());
  for (std::size_t s = 0; s < 2; ++s)
    for (auto& pr : found.projections[s]) plan.projections_[s].push_back(std::move(pr));
}

// ---- MotorPlan ----

void MotorPlan::evaluate(double t, PlanSample& out, bool velocity) const {
  for (int s = 0; s < 2; ++s) {
    const MotorControlProgram& m = arms_[s];
    ArmSample& a = out.arm[s];
    a.active = m.active(t);
    const PointState ps =
        m.point(t, Channel::kPosition, velocity ? Derivatives::kVelocity : Derivatives::kNone);
    a.p_WH = ps.p;
    a.v_WH = ps.v;
    a.R_WH = m.orientation(t);
    a.hand = m.handShape(t);
    a.w_orientation_H = m.orientationWeights(t);
    a.projected = false;
    if (!a.active) continue;
    for (const Projection& pr : projections_[s]) {
      const double t0 = pr.t_s.front(), t1 = pr.t_s.back();
      if (!((t >= t0 || pr.open_begin) && (t <= t1 || pr.open_end))) continue;
      Eigen::Vector3d dp;
      Eigen::Quaterniond dR;
      if (t <= t0) {
        dp = pr.dp_W.front();
        dR = pr.dR_W.front();
      } else if (t >= t1) {
        dp = pr.dp_W.back();
        dR = pr.dR_W.back();
      } else {
        const auto it = std::upper_bound(pr.t_s.begin(), pr.t_s.end(), t);
        const std::size_t k = static_cast<std::size_t>(it - pr.t_s.begin()) - 1;
        const double u = (t - pr.t_s[k]) / (pr.t_s[k + 1] - pr.t_s[k]);
        dp = (1.0 - u) * pr.dp_W[k] + u * pr.dp_W[k + 1];
        dR = pr.dR_W[k].slerp(u, pr.dR_W[k + 1]);
      }
      if (dp.squaredNorm() == 0.0 && dR.vec().squaredNorm() == 0.0) break;
      a.p_WH += dp;
      a.R_WH = (dR * a.R_WH).normalized();
      a.projected = true;
      break;
    }
  }
  out.gaze_active = head_.active(t);
  out.p_WG = head_.point(t, Channel::kGaze, Derivatives::kNone).p;
}

std::vector<double> MotorPlan::segmentBoundaries() const {
  std::vector<double> b;
  for (const MotorControlProgram* m : {&arms_[0], &arms_[1], &head_}) {
    for (double t : m->boundaries()) {
      if (std::isfinite(t) && t >= t_start_s_ && t <= t_end_s_) b.push_back(t);
    }
  }
  b.push_back(t_start_s_);
  b.push_back(t_end_s_);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

std::vector<double> MotorPlan::switchTimes() const {
  std::vector<double> b{t_start_s_, t_end_s_};
  for (const MotorControlProgram* m : {&arms_[0], &arms_[1], &head_}) {
    for (const auto& a : m->activity()) {
      for (double t : a) {
        if (std::isfinite(t) && t >= t_start_s_ && t <= t_end_s_) b.push_back(t);
      }
    }
  }
  for (const auto& m : arms_) {
    const auto& hands = m.programs(Channel::kHandShape);
    for (std::size_t i = 0; i < hands.size(); ++i) {
      const frames::HandShape before = i == 0 ? m.rest().hand : hands[i - 1].handShape();
      if (hands[i].handShape() != before) b.push_back(hands[i].start());
    }
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

}  // namespace coverbal::motor

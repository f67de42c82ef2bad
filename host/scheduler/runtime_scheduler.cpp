#include "host/scheduler/runtime_scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "host/motor/joint_move.hpp"
#include "host/scheduler/servo_model.hpp"

namespace coverbal::scheduler {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The feedback matches the measured wrist against the predicted path within this far of now
// (s): a preparation's lateness beyond it is no longer a timing error but a different path.
constexpr double kMatchWindow_s = 0.3;
// A lateness read off a position is only as good as the path's speed: below this (m/s) a
// millimetre of static error (servo sag) would read as more than the tolerance (1 mm / 10 ms).
constexpr double kMinMatchSpeed_m_s = 0.1;
// Farther from the predicted path than this many onset radii, the arm is not on it at all (the
// match says nothing about time).
constexpr double kMaxMatchDistanceRadii = 3.0;

const char* sideName(int s) {
  return s == 0 ? "left" : "right";
}

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f ms", 1000.0 * s);
  return b;
}

}  // namespace

RuntimeScheduler::RuntimeScheduler(const PlannedUtterance& plan, const ForwardModelConfig& forward,
                                   RuntimeConfig config, const motor::MotorPlanner* motor)
    : plan_(plan), config_(config), motor_(motor) {
  if (!(config_.frame_period_s > 0.0) || !(config_.frame_lead_s >= 2.0 * config_.frame_period_s) ||
      !(config_.lateness_tolerance_s >= 0.0) || !(config_.onset_radius_m > 0.0) ||
      !(config_.onset_window_s > 0.0) || !std::isfinite(config_.start_s) ||
      !(config_.end_s > config_.start_s))
    throw std::invalid_argument(
        "run-time scheduler: needs a frame period > 0, a frame lead of at least two periods, a "
        "tolerance >= 0, an onset radius and window > 0, a finite start and an end after it");
  servo_lag_s_ = std::max(0.0, forward.servo_lag_s);
  limit_fraction_ = forward.limit_fraction > 0.0 ? std::min(1.0, forward.limit_fraction) : 1.0;
  // The planned preparations ask limit_fraction of the joints' limits, and may ask up to
  // fast_limit_fraction: a move's duration scales as 1/sqrt(fraction) where acceleration bounds
  // it (the conservative case of the two, ForwardModelConfig).
  max_speed_up_ =
      forward.limit_fraction > 0.0
          ? std::max(1.0, std::sqrt(forward.fast_limit_fraction / forward.limit_fraction))
          : 1.0;
  const motor::MotorPlan& m = plan_.motion;
  if (!plan_.frames.empty()) {
    first_stamp_s_ = 1e-9 * static_cast<double>(plan_.frames.front().plan_time_ns);
    last_stamp_s_ = 1e-9 * static_cast<double>(plan_.frames.back().plan_time_ns);
    next_sequence_ = plan_.frames.front().sequence;
  } else {
    ended_ = true;
  }

  // The executed wrist the response model predicts for the plan's commands (plan time).
  servo_ = forward.servo;
  use_model_ = servo_.valid() && servoModelUsable(servo_);
  dt_s_ = use_model_ ? servo_.dt_s : 0.005;
  lag_samples_ = static_cast<long>(std::llround(servo_lag_s_ / dt_s_));
  t0_s_ = std::min(first_stamp_s_, m.startTime()) - 0.5;
  const double t1 = std::max(last_stamp_s_, m.endTime()) + 1.0;
  const auto n = static_cast<std::size_t>(std::ceil((t1 - t0_s_) / dt_s_)) + 1;
  motor::PlanSample ps;
  for (int s = 0; s < 2; ++s) {
    std::vector<Eigen::Vector3d>& x = command_W_[static_cast<std::size_t>(s)];
    std::vector<char>& active = active_[static_cast<std::size_t>(s)];
    x.assign(n, Eigen::Vector3d::Constant(kNaN));
    active.assign(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      const double t = t0_s_ + static_cast<double>(k) * dt_s_;
      if (t < m.startTime() || t > m.endTime()) continue;
      m.evaluate(t, ps, false);
      if (!ps.arm[static_cast<std::size_t>(s)].active) continue;
      x[k] = ps.arm[static_cast<std::size_t>(s)].p_WH;
      active[k] = 1;
    }
    // Idle stretches hold the pose around them (the response starts from rest there).
    std::size_t first = n;
    for (std::size_t k = 0; k < n && first == n; ++k)
      if (active[k]) first = k;
    if (first == n) {
      x.clear();  // never commanded: nothing to predict
      continue;
    }
    for (std::size_t k = 0; k < first; ++k) x[k] = x[first];
    for (std::size_t k = first + 1; k < n; ++k)
      if (!active[k]) x[k] = x[k - 1];
  }
  if (motor_ && config_.control_period_s > 0.0 && use_model_) {
    // What the target commands for the plan (its IK and joint limiter), where the plan is
    // active: the input the planner's arrivals were placed on.
    motor::MotorPlanner::TrackedWrists tracked;
    motor_->trackedWrists(m, m.endTime(), config_.control_period_s, tracked);
    for (int s = 0; s < 2; ++s) {
      std::vector<Eigen::Vector3d>& x = command_W_[static_cast<std::size_t>(s)];
      const std::vector<char>& active = active_[static_cast<std::size_t>(s)];
      for (std::size_t k = 0; k < x.size(); ++k)
        if (active[k]) x[k] = tracked.at(s, t0_s_ + static_cast<double>(k) * dt_s_);
    }
  }
  for (int s = 0; s < 2; ++s) {
    if (command_W_[static_cast<std::size_t>(s)].empty()) continue;
    predicted_W_[static_cast<std::size_t>(s)].assign(n, Eigen::Vector3d::Zero());
    predictFrom(s, 0);
  }

  // The plan's joint-space moves from a standstill (preparations from rest or a hold,
  // retractions) that run to their end: with measured joints, each is re-planned from where the
  // arm is when its first frame is produced (replanMoves). One cut short by a hand-over is left:
  // the program after it continues from the planned move's state at the cut.
  for (int s = 0; s < 2; ++s) {
    const motor::MotorControlProgram& mcp = m.arm(static_cast<model::Side>(s));
    for (const motor::LocalMotorProgram& l : mcp.programs(motor::Channel::kPosition)) {
      const motor::JointMove* jm = l.jointMove();
      if (!jm || std::abs(l.end() - (l.start() + jm->duration_s)) > 1e-9) continue;
      MoveReplan r;
      r.t0_s = l.start();
      r.t1_s = l.end();
      r.planned = jm;
      r.phase = l.phase;
      r.gesture_id = l.gesture;
      for (const motor::LocalMotorProgram& o : mcp.programs(motor::Channel::kOrientation))
        if (o.jointMove() == jm) r.w_orientation_H = o.orientationWeights();
      moves_[static_cast<std::size_t>(s)].push_back(std::move(r));
    }
  }

  // Each gesture's part on each arm, and where its stroke starts.
  onsets_.resize(plan_.gestures.size());
  for (std::size_t gi = 0; gi < plan_.gestures.size(); ++gi) {
    const PlannedGesture& g = plan_.gestures[gi];
    onsets_[gi].gesture = static_cast<int>(gi);
    const double lead = g.command_lead_s;
    const double stroke_c = g.phases.stroke_start_s - lead + g.arrival_s;
    if (!(stroke_c >= m.startTime() && stroke_c <= m.endTime())) continue;  // nothing to track
    m.evaluate(stroke_c, ps, false);
    for (int s = 0; s < 2; ++s) {
      const unsigned bit = s == 0 ? kLeftArm : kRightArm;
      if (!(g.form.effectors & bit) || !ps.arm[static_cast<std::size_t>(s)].active) continue;
      ArmWindow w;
      w.gesture = static_cast<int>(gi);
      w.stroke_start_s = stroke_c;
      w.p_star_W = ps.arm[static_cast<std::size_t>(s)].p_WH;
      windows_[static_cast<std::size_t>(s)].push_back(w);
    }
  }

  // Blackboards: chunk 0 is planned before the run; the others while their predecessor runs.
  for (std::size_t c = 0; c < plan_.chunks.size(); ++c)
    blackboards_.emplace_back(static_cast<int>(c), config_.start_s);
  if (!blackboards_.empty()) {
    blackboards_[0].planned(config_.start_s, "planned before the utterance starts");
    blackboards_[0].lurking(config_.start_s);
  }
}

void RuntimeScheduler::predictFrom(int side, std::size_t from) {
  const std::vector<Eigen::Vector3d>& x = command_W_[static_cast<std::size_t>(side)];
  std::vector<Eigen::Vector3d>& y = predicted_W_[static_cast<std::size_t>(side)];
  if (x.empty()) return;
  if (use_model_) {
    resimulateServo(servo_, x, y, from);
  } else {
    for (std::size_t k = from; k < x.size(); ++k)
      y[k] = x[static_cast<std::size_t>(std::max<long>(static_cast<long>(k) - lag_samples_, 0))];
  }
}

const Eigen::Vector3d* RuntimeScheduler::predictedAt(int side, long k) const {
  // Where the arm is idle (not commanded), the prediction says nothing.
  const std::vector<char>& active = active_[static_cast<std::size_t>(side)];
  const std::vector<Eigen::Vector3d>& y = predicted_W_[static_cast<std::size_t>(side)];
  const long lagged = k - lag_samples_;
  if (k < 0 || k >= static_cast<long>(y.size()) || lagged < 0 ||
      !active[static_cast<std::size_t>(lagged)] || !y[static_cast<std::size_t>(k)].allFinite())
    return nullptr;
  return &y[static_cast<std::size_t>(k)];
}

const RuntimeScheduler::MoveReplan* RuntimeScheduler::replannedAt(int side, double t_s) const {
  for (const MoveReplan& r : moves_[static_cast<std::size_t>(side)])
    if (r.replanned && t_s >= r.t0_s && t_s <= r.t1_s) return &r;
  return nullptr;
}

void RuntimeScheduler::replanMoves(double stamp_s) {
  for (int s = 0; s < 2; ++s) {
    const double t_c = stamp_s + armLead(s, stamp_s);  // the frame's command time on this arm
    for (MoveReplan& r : moves_[static_cast<std::size_t>(s)]) {
      // Decided when the frame about to be produced is the last before the move or its first:
      // the frames before it still hold the standstill the move starts from.
      if (r.decided || t_c + config_.frame_period_s < r.t0_s) continue;
      r.decided = true;
      const double prev_c = handed_s_ + armLead(s, handed_s_);
      const bool wanted = config_.replan_moves &&
                          (r.phase == motor::Phase::kRetraction || config_.replan_preparations);
      if (!wanted || !have_joints_ || prev_c > r.t0_s + 1e-9 || t_c > r.t1_s)
        continue;  // no measurement, or frames inside the move are out already
      replan(s, r);
    }
  }
}

void RuntimeScheduler::replan(int side, MoveReplan& r) {
  const motor::JointMove& a = *r.planned;
  const model::ArmJoints& q_now = measured_q_[static_cast<std::size_t>(side)];
  if (!q_now.allFinite()) return;  // a broken measurement: the plan stands
  // The measured configuration is where the move starts if the arm already executes the
  // standstill the move starts from (the command of about a servo lag ago holds the move's start
  // pose). An arm still on its way there (a stroke or preparation ending just before) starts
  // where the target's IK settles that pose from the measured joints (the same branch); without
  // that model it is left to the plan. (Numerical tolerance: a planned hold is constant.)
  Eigen::Vector3d p_start_W;
  a.position(0.0, p_start_W);
  const Eigen::Quaterniond R_start_W = a.orientation(0.0);
  bool standstill = false;
  {
    constexpr double kStandstill_m = 1e-4;
    const motor::MotorPlan& m = plan_.motion;
    const double t_exec = now_s_ - servo_lag_s_;
    const double t_c = std::clamp(t_exec + armLead(side, t_exec), m.startTime(), m.endTime());
    motor::PlanSample ps;
    m.evaluate(t_c, ps, false);
    standstill = t_c <= r.t0_s &&
                 (ps.arm[static_cast<std::size_t>(side)].p_WH - p_start_W).norm() <= kStandstill_m;
    if (!standstill && !motor_) return;
  }
  // Where the arm is now, within its limits (an encoder reading a hair past a limit is at it).
  model::ArmJoints q0;
  for (int i = 0; i < model::kArmDof; ++i)
    q0[i] = std::clamp(q_now[i], a.chain.limits[static_cast<std::size_t>(i)].lower_rad,
                       a.chain.limits[static_cast<std::size_t>(i)].upper_rad);
  if (!standstill) {
    const model::ArmJoints other = measured_q_[static_cast<std::size_t>(1 - side)];
    q0 = motor_->settledJoints(static_cast<model::Side>(side), q0, p_start_W, R_start_W,
                               r.w_orientation_H, other.allFinite() ? &other : nullptr);
  }
  // The same move (duration, end configuration and end velocity, wrist poses at both ends),
  // from the measured configuration: the target's IK, which holds the arm there, follows the
  // image of this joint path joint for joint, where the planned one starts from a configuration
  // the arm may not be in (the planner's own IK settle, another branch of a redundant arm).
  Eigen::Vector3d p_to_W;
  a.position(a.duration_s, p_to_W);
  const Eigen::Quaterniond R_to_W = a.orientation(a.duration_s);
  const model::ArmJoints q_to = a.q0 + a.delta;
  auto make = [&](double duration_s) {
    return std::make_shared<const motor::JointMove>(motor::makeJointMove(
        a.chain, duration_s, q0, q_to, a.c / a.duration_s, p_start_W, R_start_W, p_to_W, R_to_W));
  };
  // What a move asks of the joints: the largest ratio of its speed to the velocity limit and of
  // the square root of its acceleration to the acceleration limit's (the factor its duration
  // would have to grow by to stay within them), over 40 samples.
  auto asks = [](const motor::JointMove& m) {
    constexpr int kSamples = 40;
    const double h = m.duration_s / kSamples;
    double k = 0.0;
    model::ArmJoints q, dq, dq_prev = model::ArmJoints::Zero();
    for (int i = 0; i <= kSamples; ++i) {
      m.joints(h * i, q, &dq);
      for (int j = 0; j < model::kArmDof; ++j) {
        const model::JointLimits& lim = m.chain.limits[static_cast<std::size_t>(j)];
        if (lim.velocity_rad_s > 0.0) k = std::max(k, std::abs(dq[j]) / lim.velocity_rad_s);
        if (i > 0 && lim.acceleration_rad_s2 > 0.0)
          k = std::max(k, std::sqrt(std::abs(dq[j] - dq_prev[j]) / h / lim.acceleration_rad_s2));
      }
      dq_prev = dq;
    }
    return k;
  };
  std::shared_ptr<const motor::JointMove> b = make(a.duration_s);
  // A retraction that asks more of the joints from here than the planner's limit fraction
  // (what every planned move keeps to) is lengthened to keep to it, up to where the arm's next
  // program starts; a preparation keeps its duration (its stroke is timed to its word) and the
  // target's limiter holds it to the limits.
  double lengthened_s = 0.0;
  const double need = asks(*b) / limit_fraction_;
  if (r.phase == motor::Phase::kRetraction && need > 1.0) {
    double next_s = std::numeric_limits<double>::infinity();
    const motor::MotorControlProgram& mcp = plan_.motion.arm(static_cast<model::Side>(side));
    for (int c = 0; c < motor::kNumChannels; ++c)
      for (const motor::LocalMotorProgram& l : mcp.programs(static_cast<motor::Channel>(c)))
        if (l.start() > r.t0_s + 1e-9) next_s = std::min(next_s, l.start());
    const double d = std::min(
        {a.duration_s * need, next_s - r.t0_s, config_.end_s - config_.frame_period_s - r.t0_s});
    if (d > a.duration_s + 1e-6) {
      b = make(d);
      lengthened_s = d - a.duration_s;
      r.t1_s = r.t0_s + d;
    }
  }
  // How far it departs from the planned wrist path (at the same fraction of the move).
  double departs_m = 0.0;
  {
    constexpr int kSamples = 40;
    Eigen::Vector3d pa, pb;
    for (int i = 0; i <= kSamples; ++i) {
      a.position(a.duration_s * i / kSamples, pa);
      b->position(b->duration_s * i / kSamples, pb);
      departs_m = std::max(departs_m, (pa - pb).norm());
    }
  }
  // Recompute the predicted response from the move on.
  std::vector<Eigen::Vector3d>& x = command_W_[static_cast<std::size_t>(side)];
  if (!x.empty()) {
    const auto k0 = static_cast<long>(std::ceil((r.t0_s - t0_s_) / dt_s_));
    const auto k1 = static_cast<long>(std::floor((r.t1_s - t0_s_) / dt_s_));
    const long n = static_cast<long>(x.size());
    for (long k = std::max(k0, 0L); k <= std::min(k1, n - 1); ++k) {
      b->position(t0_s_ + static_cast<double>(k) * dt_s_ - r.t0_s, x[static_cast<std::size_t>(k)]);
      active_[static_cast<std::size_t>(side)][static_cast<std::size_t>(k)] = 1;
    }
    if (k0 < n) predictFrom(side, static_cast<std::size_t>(std::max(k0, 0L)));
  }
  const bool beyond = asks(*b) > 1.0;
  r.replanned = std::move(b);
  ++replanned_;
  replanned_end_s_ = std::max(replanned_end_s_, r.t1_s);
  // Reported where it changes where the arm goes by more than the onset criterion's radius,
  // takes longer by a frame period or more (less than the frames' resolution: the planner's and
  // the measured configuration differ by the IK settle's accuracy), or asks more than the
  // joints' limits.
  const double dq0 = (q0 - a.q0).cwiseAbs().maxCoeff();
  if (!(departs_m > config_.onset_radius_m) && !(lengthened_s >= config_.frame_period_s) && !beyond)
    return;
  int chunk = 0;
  for (const PlannedGesture& g : plan_.gestures)
    if (g.id == r.gesture_id) chunk = g.chunk;
  char path[160] = "";
  if (departs_m > config_.onset_radius_m)
    std::snprintf(path, sizeof path,
                  ", %.2f rad from the planned start configuration: its wrist path moved up to "
                  "%.0f mm",
                  dq0, 1000.0 * departs_m);
  char why[420];
  std::snprintf(why, sizeof why,
                "the %s arm's %s of %s (from %.3f s) re-planned from its measured joints%s%s%s",
                sideName(side), motor::phaseName(r.phase), r.gesture_id.c_str(), r.t0_s, path,
                lengthened_s > 0.0 ? "; lengthened to keep within the joints' limits" : "",
                beyond ? "; it asks more than a joint's limits, which the target's limiter "
                         "holds it to"
                       : "");
  adaptations_.push_back({chunk, AdaptationKind::kReplannedFromState, lengthened_s, why});
}

double RuntimeScheduler::armLead(int side, double t_s) const {
  double lead = 0.0;
  for (const Ramp& r : ramps_[static_cast<std::size_t>(side)])
    lead += r.amount_s * std::clamp((t_s - r.a_s) / (r.b_s - r.a_s), 0.0, 1.0);
  return lead;
}

double RuntimeScheduler::finalLead(int side) const {
  double lead = 0.0;
  for (const Ramp& r : ramps_[static_cast<std::size_t>(side)]) lead += r.amount_s;
  return lead;
}

std::optional<double> RuntimeScheduler::matchedTime(int side, double t_s,
                                                    const Eigen::Vector3d& p_W) const {
  const std::vector<Eigen::Vector3d>& y = predicted_W_[static_cast<std::size_t>(side)];
  const auto lo = static_cast<long>(std::ceil((t_s - kMatchWindow_s - t0_s_) / dt_s_));
  const auto hi = static_cast<long>(std::floor((t_s + kMatchWindow_s - t0_s_) / dt_s_));
  if (lo < 1 || hi + 1 >= static_cast<long>(y.size())) return std::nullopt;
  long best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (long k = lo; k <= hi; ++k) {
    const Eigen::Vector3d* q = predictedAt(side, k);
    if (!q) continue;
    const double d = (*q - p_W).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  if (best <= lo || best >= hi) return std::nullopt;  // on the window's edge: no minimum inside
  const Eigen::Vector3d* a = predictedAt(side, best - 1);
  const Eigen::Vector3d* b = predictedAt(side, best + 1);
  if (!a || !b) return std::nullopt;
  const Eigen::Vector3d v = (*b - *a) / (2.0 * dt_s_);  // path speed there (m/s)
  if (!(v.norm() >= kMinMatchSpeed_m_s)) return std::nullopt;
  if (!(std::sqrt(best_d) <= kMaxMatchDistanceRadii * config_.onset_radius_m)) return std::nullopt;
  // Within the sample: the projection of the offset onto the path's direction.
  const double tk = t0_s_ + static_cast<double>(best) * dt_s_;
  const double shift =
      std::clamp((p_W - y[static_cast<std::size_t>(best)]).dot(v) / v.squaredNorm(), -dt_s_, dt_s_);
  return tk + shift;
}

double RuntimeScheduler::firstOpenStamp(double now_s) const {
  // The frame handed out last is final once due within the lead (the consumer delivers it this
  // tick); before that it may still be revised, and only the one before it is final.
  return handed_s_ <= now_s + config_.frame_lead_s ? handed_s_ : delivered_s_;
}

void RuntimeScheduler::feedback(double t_s, const std::array<Eigen::Vector3d, 2>& p_W) {
  for (int s = 0; s < 2; ++s) {
    for (ArmWindow& w : windows_[static_cast<std::size_t>(s)]) {
      const PlannedGesture& g = plan_.gestures[static_cast<std::size_t>(w.gesture)];
      // In preparation (executed time), with at least a frame period of motion behind it.
      if (t_s < g.phases.preparation_start_s + config_.frame_period_s ||
          t_s >= g.phases.stroke_start_s)
        continue;
      // How far behind the response model's predicted path (the calibrated model's response to
      // the plan, else the plan lagged by the servo lag) the measured wrist runs, as time.
      const std::optional<double> matched = matchedTime(s, t_s, p_W[static_cast<std::size_t>(s)]);
      if (!matched) continue;
      // The commands now executing went out about a servo lag ago, that far ahead of the plan:
      // where the model puts the wrist now is its path at t + that lead. How far the arm is
      // behind that, as time, is its lateness; the lead it needs is that much more than what
      // its commands already get (finalLead: corrections not yet in effect included).
      const double late_s = t_s + armLead(s, t_s - servo_lag_s_) - *matched;
      lateness_.push_back({w.gesture, s, t_s, g.phases.stroke_start_s - t_s, late_s});
      const double wanted = late_s - finalLead(s);
      if (!config_.feedback) {
        w.confirmed = w.confirmed || wanted <= config_.lateness_tolerance_s;
        continue;
      }
      // Only lateness is corrected: where the arm is ahead of the model, it is mostly the
      // calibrated entry bias (a servo's integral action and feed-forward carry the wrist ahead
      // of the model into a stop) that the planner has already placed the onset with.
      if (wanted <= config_.lateness_tolerance_s) {
        w.confirmed = true;
        continue;
      }
      // The rest of the preparation, from the first frame not yet final to the stroke start.
      const double a = std::max(firstOpenStamp(now_s_), t_s - servo_lag_s_);
      const double plan_left = w.stroke_start_s - (a + armLead(s, a));
      // A preparation the planner already put at the fast limits has no headroom left.
      bool at_fast_limits = false;
      for (const Adaptation& a : plan_.timing.adaptations)
        at_fast_limits |= a.chunk == g.chunk && a.kind == AdaptationKind::kFasterPreparation;
      const double max_amount = at_fast_limits ? 0.0 : plan_left * (1.0 - 1.0 / max_speed_up_);
      const double amount = std::clamp(wanted, -max_amount, max_amount);
      const double b = w.stroke_start_s - finalLead(s) - amount;
      if (!(b - a >= 2.0 * config_.frame_period_s) || std::abs(amount) < 1e-4) {
        w.confirmed = true;  // too late to change anything: it runs as it is
        continue;
      }
      ramps_[static_cast<std::size_t>(s)].push_back({a, b, amount});
      w.confirmed = true;
      const int chunk = g.chunk;
      char why[300];
      std::snprintf(why, sizeof why,
                    "at %.3f s the %s wrist ran %.1f ms behind the response model's path; the "
                    "rest of its preparation (%.3f s) re-timed, its commands %.1f ms further "
                    "ahead, within the joints' limits%s",
                    t_s, sideName(s), 1000.0 * late_s, plan_left, 1000.0 * amount,
                    amount < wanted - 1e-9 ? " (all the headroom allows)" : "");
      adaptations_.push_back({chunk, AdaptationKind::kFeedbackRetime, amount, why});
      ++corrections_;
    }
  }
}

void RuntimeScheduler::measureOnsets(double t_s, const std::array<Eigen::Vector3d, 2>& p_W) {
  for (int s = 0; s < 2; ++s) {
    for (ArmWindow& w : windows_[static_cast<std::size_t>(s)]) {
      const PlannedGesture& g = plan_.gestures[static_cast<std::size_t>(w.gesture)];
      RuntimeOnset& o = onsets_[static_cast<std::size_t>(w.gesture)];
      if (w.onset_s || o.missed || t_s < g.phases.preparation_start_s) continue;
      const bool inside =
          (p_W[static_cast<std::size_t>(s)] - w.p_star_W).norm() <= config_.onset_radius_m;
      if (inside && !w.inside) {
        w.onset_s = t_s;
      } else if (t_s > g.phases.stroke_start_s + config_.onset_window_s) {
        o.missed = true;
        o.onset_s.reset();
      }
      w.inside = inside;
      if (!w.onset_s || o.missed) continue;
      // The gesture's onset: its latest arm's, once every arm has one.
      bool all = true;
      double latest = -1e300;
      for (const auto& arm : windows_)
        for (const ArmWindow& x : arm)
          if (x.gesture == w.gesture) {
            all = all && x.onset_s.has_value();
            if (x.onset_s) latest = std::max(latest, *x.onset_s);
          }
      if (all) o.onset_s = latest;
    }
  }
}

double RuntimeScheduler::chunkStart(std::size_t c) const {
  const ChunkTiming& ct = plan_.timing.chunks[c];
  const Chunk& ch = plan_.chunks[c];
  // Its first word (before the pause inserted there) or its gesture's first command, which runs
  // ahead of the plan by its arm's lead.
  double start = ct.speech_start_s - (ch.word_count > 0 ? ct.pause_before_s : 0.0);
  if (ch.gesture >= 0) {
    const PlannedGesture& g = plan_.gestures[static_cast<std::size_t>(ch.gesture)];
    double lead = 0.0;
    for (int s = 0; s < 2; ++s)
      if (g.form.effectors & (s == 0 ? kLeftArm : kRightArm)) lead = std::max(lead, finalLead(s));
    start = std::min(start, g.phases.preparation_start_s - g.command_lead_s - lead);
  }
  return start;
}

void RuntimeScheduler::stepBlackboards(double t_s) {
  for (std::size_t c = 0; c < blackboards_.size(); ++c) {
    Blackboard& b = blackboards_[c];
    const ChunkTiming& ct = plan_.timing.chunks[c];
    const Chunk& ch = plan_.chunks[c];
    const PlannedGesture* g =
        ch.gesture >= 0 ? &plan_.gestures[static_cast<std::size_t>(ch.gesture)] : nullptr;
    if (b.state() == ChunkState::kInPrep && c > 0) {
      // In order, while the chunk before runs — or, where its own first command comes sooner
      // (a preparation that starts early, in the chunk before's time), in time for it.
      const ChunkState prev = blackboards_[c - 1].state();
      const bool prev_planned = prev != ChunkState::kInPrep;
      const bool prev_runs =
          prev_planned && prev != ChunkState::kPending && prev != ChunkState::kLurking;
      const bool needed = t_s >= chunkStart(c) - config_.frame_lead_s - config_.frame_period_s;
      if (!prev_planned || !(prev_runs || needed)) break;
      char why[200];
      std::snprintf(why, sizeof why,
                    "produced from the measured state %s (arm leads: left %s, right %s)",
                    prev_runs ? ("while chunk " + std::to_string(c - 1) + " runs").c_str()
                              : "in time for its first command",
                    ms(finalLead(0)).c_str(), ms(finalLead(1)).c_str());
      b.planned(t_s, why);
      b.lurking(t_s);
    }
    if (b.state() == ChunkState::kLurking && t_s >= chunkStart(c))
      b.activated(t_s, g && chunkStart(c) < ct.speech_start_s - ct.pause_before_s
                           ? "first command sent"
                           : "speech starts");
    if (b.state() == ChunkState::kActivated) {
      const char* why = nullptr;
      if (g) {
        bool all = true, any = false;
        for (const auto& arm : windows_)
          for (const ArmWindow& w : arm)
            if (w.gesture == ch.gesture) {
              any = true;
              all = all && w.confirmed;
            }
        if (any && all)
          why = "preparation confirmed on track by the measured wrist";
        else if (t_s >= g->phases.stroke_start_s)
          why = any ? "stroke onset reached (no feedback check in its preparation)"
                    : "stroke onset reached";
      } else if (t_s >= ct.speech_start_s) {
        why = "speech runs";
      }
      if (why) b.executing(t_s, why);
    }
    if (b.state() == ChunkState::kExecuting) {
      const RuntimeOnset* o = g ? &onsets_[static_cast<std::size_t>(ch.gesture)] : nullptr;
      const bool measured = !o || o->onset_s || o->missed;
      if (t_s >= ct.speech_end_s && measured) {
        std::string why = "speech done";
        if (o && o->onset_s) {
          char text[120];
          std::snprintf(text, sizeof text,
                        "; stroke onset measured at %.3f s (%s from its affiliate)", *o->onset_s,
                        ms(*o->onset_s - g->phases.affiliate_onset_s).c_str());
          why += text;
        } else if (o) {
          why += "; stroke onset MISSED";
        }
        b.subsiding(t_s, why);
      }
    }
    if (b.state() == ChunkState::kSubsiding) {
      if (!g) {
        b.done(t_s, "speech done");
        continue;
      }
      // Its arm handed over to the next gesture on it, or its retraction (hold) over.
      bool handed = false;
      for (std::size_t k = c + 1; k < blackboards_.size() && !handed; ++k) {
        const Chunk& later = plan_.chunks[k];
        if (later.gesture < 0) continue;
        const unsigned shared =
            plan_.gestures[static_cast<std::size_t>(later.gesture)].form.effectors &
            g->form.effectors & (kLeftArm | kRightArm);
        const ChunkState st = blackboards_[k].state();
        handed = shared != 0 && (st == ChunkState::kActivated || st == ChunkState::kExecuting ||
                                 st == ChunkState::kSubsiding || st == ChunkState::kDone);
      }
      double slowest = 0.0;  // an arm behind the plan ends later
      for (int s = 0; s < 2; ++s)
        if (g->form.effectors & (s == 0 ? kLeftArm : kRightArm))
          slowest = std::min(slowest, finalLead(s));
      double end =
          (g->phases.retracts ? g->phases.retraction_end_s : g->phases.hold_end_s) - slowest;
      // A retraction lengthened at run time ends later (its move: command time).
      for (const auto& arm : moves_)
        for (const MoveReplan& r : arm)
          if (r.replanned && r.phase == motor::Phase::kRetraction && r.gesture_id == g->id)
            end = std::max(end, r.t1_s + g->command_lead_s - slowest);
      if (handed)
        b.done(t_s, "arm handed over to the next gesture");
      else if (t_s >= end)
        b.done(t_s, g->phases.retracts ? "retracted" : "held to its end");
    }
  }
}

void RuntimeScheduler::observe(double t_s, const std::array<Eigen::Vector3d, 2>& p_W,
                               const std::array<model::ArmJoints, 2>& q_arm) {
  observe(t_s, p_W);
  if (t_s < config_.start_s) return;
  measured_q_ = q_arm;
  have_joints_ = true;
}

void RuntimeScheduler::observe(double t_s, const std::array<Eigen::Vector3d, 2>& p_W) {
  if (!(t_s >= now_s_))
    throw std::logic_error("run-time scheduler: observations must come in time order");
  if (t_s < config_.start_s) return;  // from before the utterance began (a robot's stream)
  now_s_ = t_s;
  measureOnsets(t_s, p_W);
  if (t_s >= next_check_s_) {
    feedback(t_s, p_W);
    // The next check on the frame grid (the first after this one).
    next_check_s_ =
        first_stamp_s_ + (std::floor((t_s - first_stamp_s_) / config_.frame_period_s) + 1.0) *
                             config_.frame_period_s;
  }
  stepBlackboards(t_s);
}

frames::ArmGoal RuntimeScheduler::armGoal(int side, double t_s,
                                          const motor::PlanSample& at_stamp) const {
  const motor::MotorPlan& m = plan_.motion;
  auto sampleAt = [&](double t, motor::PlanSample& ps) {
    m.evaluate(std::clamp(t, m.startTime(), m.endTime()), ps, false);
  };
  // The arm at its own corrected time.
  const double t_c = t_s + armLead(side, t_s);
  motor::PlanSample shifted;
  const motor::PlanSample* ps = &at_stamp;
  if (t_c != t_s) {
    sampleAt(t_c, shifted);
    ps = &shifted;
  }
  const motor::ArmSample& a = ps->arm[static_cast<std::size_t>(side)];
  frames::ArmGoal goal;
  goal.active = a.active;
  goal.hand = a.hand;
  goal.p_WH = a.p_WH;
  goal.R_WH = a.R_WH;
  goal.w_position = 1.0;
  goal.w_orientation_H = a.w_orientation_H;
  if (const MoveReplan* r = replannedAt(side, t_c)) {
    // A lengthened retraction runs past the plan's: the arm stays commanded till it ends.
    if (!goal.active) {
      motor::PlanSample at_end;
      sampleAt(r->t0_s + r->planned->duration_s, at_end);
      goal.hand = at_end.arm[static_cast<std::size_t>(side)].hand;
      goal.w_orientation_H = r->w_orientation_H;
    }
    goal.active = true;
    r->replanned->position(t_c - r->t0_s, goal.p_WH);
    goal.R_WH = r->replanned->orientation(t_c - r->t0_s);
  }
  return goal;
}

frames::TaskFrame RuntimeScheduler::frameAt(double t_s) const {
  const motor::MotorPlan& m = plan_.motion;
  frames::TaskFrame f;
  f.plan_time_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
  if (!plan_.frames.empty()) f.utterance_id = plan_.frames.front().utterance_id;
  motor::PlanSample now;
  m.evaluate(std::clamp(t_s, m.startTime(), m.endTime()), now, false);
  f.gaze_active = now.gaze_active;  // the head as planned
  f.p_WG = now.p_WG;
  for (int s = 0; s < 2; ++s) f.arm[static_cast<std::size_t>(s)] = armGoal(s, t_s, now);
  return f;
}

std::optional<Eigen::Vector3d> RuntimeScheduler::commandedWrist(int side, double t_s) const {
  const motor::MotorPlan& m = plan_.motion;
  const double t_c = t_s + armLead(side, t_s);
  if (!replannedAt(side, t_c) && (t_c < m.startTime() || t_c > m.endTime())) return std::nullopt;
  motor::PlanSample at_stamp;
  m.evaluate(std::clamp(t_s, m.startTime(), m.endTime()), at_stamp, false);
  const frames::ArmGoal goal = armGoal(side, t_s, at_stamp);
  if (!goal.active) return std::nullopt;
  return goal.p_WH;
}

bool RuntimeScheduler::next(frames::TaskFrame& out) {
  if (ended_) return false;
  delivered_s_ = handed_s_;
  // The stream covers every arm's plan: an arm that runs behind needs stamps past the plan's end.
  // A lengthened retraction may run past it (its stamps: without the arm's lead, the larger).
  const double end_s = std::max(last_stamp_s_ - std::min({0.0, finalLead(0), finalLead(1)}),
                                replanned_end_s_ - std::min({0.0, finalLead(0), finalLead(1)}));
  double t = first_stamp_s_ + static_cast<double>(next_index_) * config_.frame_period_s;
  if (t >= end_s - 1e-9) {
    t = std::max(end_s, handed_s_ + 1e-6);
    ended_ = true;
  }
  replanMoves(t);
  out = frameAt(t);
  out.sequence = next_sequence_++;
  handed_sequence_ = out.sequence;
  handed_s_ = t;
  ++next_index_;
  ++produced_;
  return true;
}

void RuntimeScheduler::revise(frames::TaskFrame& held) const {
  if (held.sequence != handed_sequence_ || handed_s_ <= now_s_ + config_.frame_lead_s) return;
  const std::uint32_t seq = held.sequence;
  held = frameAt(handed_s_);
  held.sequence = seq;
}

bool RuntimeScheduler::finished() const {
  for (const Blackboard& b : blackboards_)
    if (!b.finished()) return false;
  return true;
}

}  // namespace coverbal::scheduler

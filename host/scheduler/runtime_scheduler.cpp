#include "host/scheduler/runtime_scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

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
                                   RuntimeConfig config)
    : plan_(plan), config_(config) {
  if (!(config_.frame_period_s > 0.0) || !(config_.frame_lead_s >= 2.0 * config_.frame_period_s) ||
      !(config_.lateness_tolerance_s >= 0.0) || !(config_.onset_radius_m > 0.0) ||
      !(config_.onset_window_s > 0.0) || !std::isfinite(config_.start_s))
    throw std::invalid_argument(
        "run-time scheduler: needs a frame period > 0, a frame lead of at least two periods, a "
        "tolerance >= 0, an onset radius and window > 0 and a finite start");
  servo_lag_s_ = std::max(0.0, forward.servo_lag_s);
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
  const ServoModel& servo = forward.servo;
  const bool model = servo.valid() && servoModelUsable(servo);
  dt_s_ = model ? servo.dt_s : 0.005;
  t0_s_ = std::min(first_stamp_s_, m.startTime()) - 0.5;
  const double t1 = std::max(last_stamp_s_, m.endTime()) + 1.0;
  const auto n = static_cast<std::size_t>(std::ceil((t1 - t0_s_) / dt_s_)) + 1;
  motor::PlanSample ps;
  for (int s = 0; s < 2; ++s) {
    std::vector<Eigen::Vector3d> x(n, Eigen::Vector3d::Constant(kNaN));
    std::vector<char> active(n, 0);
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
      predicted_W_[static_cast<std::size_t>(s)].assign(n, Eigen::Vector3d::Constant(kNaN));
      continue;
    }
    for (std::size_t k = 0; k < first; ++k) x[k] = x[first];
    for (std::size_t k = first + 1; k < n; ++k)
      if (!active[k]) x[k] = x[k - 1];
    std::vector<Eigen::Vector3d>& y = predicted_W_[static_cast<std::size_t>(s)];
    if (model) {
      simulateServo(servo, x, y);
    } else {
      const auto shift = static_cast<std::size_t>(std::llround(servo_lag_s_ / dt_s_));
      y.assign(n, x.front());
      for (std::size_t k = shift; k < n; ++k) y[k] = x[k - shift];
    }
    // Where the arm is idle (not commanded), the prediction says nothing.
    for (std::size_t k = 0; k < n; ++k) {
      const auto lagged = static_cast<std::ptrdiff_t>(k) -
                          static_cast<std::ptrdiff_t>(std::llround(servo_lag_s_ / dt_s_));
      if (lagged < 0 || !active[static_cast<std::size_t>(lagged)])
        y[k] = Eigen::Vector3d::Constant(kNaN);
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
    const Eigen::Vector3d& q = y[static_cast<std::size_t>(k)];
    if (!q.allFinite()) continue;
    const double d = (q - p_W).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  if (best <= lo || best >= hi) return std::nullopt;  // on the window's edge: no minimum inside
  const Eigen::Vector3d& a = y[static_cast<std::size_t>(best - 1)];
  const Eigen::Vector3d& b = y[static_cast<std::size_t>(best + 1)];
  if (!a.allFinite() || !b.allFinite()) return std::nullopt;
  const Eigen::Vector3d v = (b - a) / (2.0 * dt_s_);  // path speed there (m/s)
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
      const double end =
          (g->phases.retracts ? g->phases.retraction_end_s : g->phases.hold_end_s) - slowest;
      if (handed)
        b.done(t_s, "arm handed over to the next gesture");
      else if (t_s >= end)
        b.done(t_s, g->phases.retracts ? "retracted" : "held to its end");
    }
  }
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

frames::TaskFrame RuntimeScheduler::frameAt(double t_s) const {
  const motor::MotorPlan& m = plan_.motion;
  auto sampleAt = [&](double t, motor::PlanSample& ps) {
    m.evaluate(std::clamp(t, m.startTime(), m.endTime()), ps, false);
  };
  frames::TaskFrame f;
  f.plan_time_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
  if (!plan_.frames.empty()) f.utterance_id = plan_.frames.front().utterance_id;
  motor::PlanSample now, shifted;
  sampleAt(t_s, now);
  f.gaze_active = now.gaze_active;
  f.p_WG = now.p_WG;
  for (int s = 0; s < 2; ++s) {
    // Each arm at its own corrected time; the head as planned.
    const double lead = armLead(s, t_s);
    const motor::PlanSample* ps = &now;
    if (lead != 0.0) {
      sampleAt(t_s + lead, shifted);
      ps = &shifted;
    }
    const motor::ArmSample& a = ps->arm[static_cast<std::size_t>(s)];
    frames::ArmGoal& goal = f.arm[static_cast<std::size_t>(s)];
    goal.active = a.active;
    goal.hand = a.hand;
    goal.p_WH = a.p_WH;
    goal.R_WH = a.R_WH;
    goal.w_position = 1.0;
    goal.w_orientation_H = a.w_orientation_H;
  }
  return f;
}

bool RuntimeScheduler::next(frames::TaskFrame& out) {
  if (ended_) return false;
  delivered_s_ = handed_s_;
  // The stream covers every arm's plan: an arm that runs behind needs stamps past the plan's end.
  const double end_s = last_stamp_s_ - std::min({0.0, finalLead(0), finalLead(1)});
  double t = first_stamp_s_ + static_cast<double>(next_index_) * config_.frame_period_s;
  if (t >= end_s - 1e-9) {
    t = std::max(end_s, handed_s_ + 1e-6);
    ended_ = true;
  }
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

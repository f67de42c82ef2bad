#include "host/motor/motor_program.hpp"

#include <algorithm>
#include <cmath>

#include "host/motor/motor_error.hpp"
#include "shared/frames/frame_interpolation.hpp"

namespace coverbal::motor {

const char* phaseName(Phase p) {
  switch (p) {
    case Phase::kPreparation:
      return "preparation";
    case Phase::kStroke:
      return "stroke";
    case Phase::kHold:
      return "hold";
    case Phase::kRetraction:
      return "retraction";
  }
  return "?";
}

LocalMotorProgram LocalMotorProgram::move(Channel c, double t0, double t1, const QuinticMove& m) {
  LocalMotorProgram l;
  l.channel_ = c;
  l.t0_ = t0;
  l.t1_ = l.t1_planned_ = t1;
  QuinticMove mm = m;
  mm.duration_s = t1 - t0;
  l.motion_ = mm;
  return l;
}

LocalMotorProgram LocalMotorProgram::path(double t0, double t1, const StrokePath& p,
                                          const TimeLaw& law) {
  LocalMotorProgram l;
  l.channel_ = Channel::kPosition;
  l.t0_ = t0;
  l.t1_ = l.t1_planned_ = t1;
  l.motion_ = Path{p, law};
  return l;
}

LocalMotorProgram LocalMotorProgram::keySpline(std::vector<double> times,
                                               std::vector<Eigen::Vector3d> p_W, Channel c) {
  if (c != Channel::kPosition && c != Channel::kGaze)
    throw MotorError("keyframes: a key spline drives a point (wrist position or gaze)");
  if (times.size() != p_W.size() || times.empty()) {
    throw MotorError("keyframes: need as many times as points, at least one");
  }
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) throw MotorError("keyframes: key times must increase");
  }
  LocalMotorProgram l;
  l.channel_ = c;
  l.t0_ = times.front();
  l.t1_ = l.t1_planned_ = times.back();
  KeySpline k;
  const std::size_t n = times.size();
  k.v.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    k.v[i] = frames::hermiteTangent(true, p_W[i - 1], times[i - 1], p_W[i], times[i], true,
                                    p_W[i + 1], times[i + 1]);
  }
  k.t = std::move(times);
  k.p = std::move(p_W);
  l.motion_ = std::move(k);
  return l;
}

LocalMotorProgram LocalMotorProgram::slerp(double t0, double t1, const Eigen::Quaterniond& q0,
                                           const Eigen::Quaterniond& q1, const TimeLaw& law,
                                           const Eigen::Vector3d& w_orientation_H) {
  LocalMotorProgram l;
  l.channel_ = Channel::kOrientation;
  l.t0_ = t0;
  l.t1_ = l.t1_planned_ = t1;
  l.motion_ = Slerp{frames::SlerpArc(q0.normalized(), q1.normalized()), law};
  l.w_orientation_H_ = w_orientation_H;
  return l;
}

LocalMotorProgram LocalMotorProgram::arcTurn(double t0, double t1, const Eigen::Quaterniond& q0,
                                             const StrokePath& arc, const TimeLaw& law,
                                             const Eigen::Vector3d& w_orientation_H) {
  LocalMotorProgram l;
  l.channel_ = Channel::kOrientation;
  l.t0_ = t0;
  l.t1_ = l.t1_planned_ = t1;
  l.motion_ = ArcTurn{q0.normalized(), arc, law};
  l.w_orientation_H_ = w_orientation_H;
  return l;
}

LocalMotorProgram LocalMotorProgram::keyOrientations(std::vector<double> times,
                                                     std::vector<Eigen::Quaterniond> q,
                                                     const Eigen::Vector3d& w_orientation_H) {
  if (times.size() != q.size() || times.empty()) {
    throw MotorError("keyframes: need as many times as orientations, at least one");
  }
  LocalMotorProgram l;
  l.channel_ = Channel::kOrientation;
  l.t0_ = times.front();
  l.t1_ = l.t1_planned_ = times.back();
  l.motion_ = KeyOrient{std::move(times), std::move(q)};
  l.w_orientation_H_ = w_orientation_H;
  return l;
}

LocalMotorProgram LocalMotorProgram::hand(double t0, double t1, frames::HandShape shape) {
  LocalMotorProgram l;
  l.channel_ = Channel::kHandShape;
  l.t0_ = t0;
  l.t1_ = l.t1_planned_ = t1;
  l.hand_ = shape;
  l.motion_ = std::monostate{};
  return l;
}

LocalMotorProgram LocalMotorProgram::joint(Channel c, double t0, std::shared_ptr<const JointMove> m,
                                           const Eigen::Vector3d& w_orientation_H) {
  if (!m || !(m->duration_s > 0.0)) throw MotorError("joint move: needs a positive duration");
  if (c != Channel::kPosition && c != Channel::kOrientation)
    throw MotorError("joint move: drives the wrist's position or orientation only");
  LocalMotorProgram l;
  l.channel_ = c;
  l.t0_ = t0;
  l.t1_ = l.t1_planned_ = t0 + m->duration_s;
  l.motion_ = std::move(m);
  l.w_orientation_H_ = w_orientation_H;
  return l;
}

PointState LocalMotorProgram::point(double t, Derivatives d) const {
  PointState s;
  t = std::clamp(t, t0_, t1_);
  const bool velocity = d != Derivatives::kNone, acceleration = d == Derivatives::kAcceleration;
  if (const auto* m = std::get_if<QuinticMove>(&motion_)) {
    m->evaluate(t - t0_, s.p, velocity ? &s.v : nullptr, acceleration ? &s.a : nullptr);
  } else if (const auto* pm = std::get_if<Path>(&motion_)) {
    const double T = t1_planned_ - t0_;
    if (!(T > 0.0)) {
      Eigen::Vector3d dp;
      pm->path.evaluate(1.0, s.p, dp);
      return s;
    }
    const double tau = (t - t0_) / T;
    const double sg = pm->law.sigma(tau);
    Eigen::Vector3d dp;
    pm->path.evaluate(sg, s.p, dp);
    if (!velocity) return s;
    const double ds = pm->law.dsigma(tau) / T;
    s.v = dp * ds;
    if (!acceleration) return s;
    const double dds = pm->law.ddsigma(tau) / (T * T);
    // d²g/ds² by a central difference in s (paths are C¹ with smooth pieces; only handovers read
    // the acceleration).
    constexpr double h = 1e-5;
    Eigen::Vector3d pa, da, pb, db;
    pm->path.evaluate(std::max(0.0, sg - h), pa, da);
    pm->path.evaluate(std::min(1.0, sg + h), pb, db);
    const double span = std::min(1.0, sg + h) - std::max(0.0, sg - h);
    const Eigen::Vector3d ddp =
        span > 0.0 ? Eigen::Vector3d((db - da) / span) : Eigen::Vector3d::Zero();
    s.a = ddp * ds * ds + dp * dds;
  } else if (const auto* jm = std::get_if<std::shared_ptr<const JointMove>>(&motion_)) {
    const JointMove& m = **jm;
    m.position(t - t0_, s.p, velocity ? &s.v : nullptr);
    if (!acceleration) return s;
    // Central difference of the exact velocity (only handovers read the acceleration).
    constexpr double h = 1e-5;
    const double ta = std::max(t0_, t - h), tb = std::min(t1_planned_, t + h);
    if (tb > ta) {
      Eigen::Vector3d pa, va, pb, vb;
      m.position(ta - t0_, pa, &va);
      m.position(tb - t0_, pb, &vb);
      s.a = (vb - va) / (tb - ta);
    }
  } else if (const auto* k = std::get_if<KeySpline>(&motion_)) {
    const auto it = std::upper_bound(k->t.begin(), k->t.end(), t);
    std::size_t i = static_cast<std::size_t>(it - k->t.begin());
    if (k->t.size() == 1) {
      s.p = k->p[0];
      return s;
    }
    i = std::clamp<std::size_t>(i, 1, k->t.size() - 1) - 1;
    const double h = k->t[i + 1] - k->t[i];
    const double u = (t - k->t[i]) / h;
    const double u2 = u * u, u3 = u2 * u;
    const Eigen::Vector3d &a = k->p[i], &b = k->p[i + 1], &va = k->v[i], &vb = k->v[i + 1];
    s.p = (2 * u3 - 3 * u2 + 1) * a + ((u3 - 2 * u2 + u) * h) * va + (-2 * u3 + 3 * u2) * b +
          ((u3 - u2) * h) * vb;
    if (!velocity) return s;
    s.v = ((6 * u2 - 6 * u) / h) * a + (3 * u2 - 4 * u + 1) * va + ((-6 * u2 + 6 * u) / h) * b +
          (3 * u2 - 2 * u) * vb;
    if (!acceleration) return s;
    s.a = ((12 * u - 6) / (h * h)) * a + ((6 * u - 4) / h) * va + ((-12 * u + 6) / (h * h)) * b +
          ((6 * u - 2) / h) * vb;
  }
  return s;
}

Eigen::Quaterniond LocalMotorProgram::orientation(double t) const {
  t = std::clamp(t, t0_, t1_);
  const double T = t1_planned_ - t0_;
  const double tau = T > 0.0 ? (t - t0_) / T : 1.0;
  if (const auto* s = std::get_if<Slerp>(&motion_)) {
    return s->arc.at(s->law.sigma(tau));
  }
  if (const auto* a = std::get_if<ArcTurn>(&motion_)) {
    return (a->arc.rotationAt(a->law.sigma(tau)) * a->q0).normalized();
  }
  if (const auto* jm = std::get_if<std::shared_ptr<const JointMove>>(&motion_)) {
    return (*jm)->orientation(t - t0_);
  }
  if (const auto* k = std::get_if<KeyOrient>(&motion_)) {
    if (k->t.size() == 1) return k->q[0];
    const auto it = std::upper_bound(k->t.begin(), k->t.end(), t);
    std::size_t i = static_cast<std::size_t>(it - k->t.begin());
    i = std::clamp<std::size_t>(i, 1, k->t.size() - 1) - 1;
    return frames::slerpOrientation(k->q[i], k->q[i + 1], (t - k->t[i]) / (k->t[i + 1] - k->t[i]));
  }
  return Eigen::Quaterniond::Identity();
}

void MotorControlProgram::handOver(double t) {
  for (auto& list : programs_) {
    std::erase_if(list, [t](const LocalMotorProgram& l) { return l.start() >= t; });
    for (auto& l : list) {
      if (l.end() > t) l.truncate(t);
    }
  }
  std::erase_if(activity_, [t](const std::array<double, 2>& a) { return a[0] >= t; });
  for (auto& a : activity_) a[1] = std::min(a[1], t);
}

void MotorControlProgram::add(LocalMotorProgram lmp) {
  auto& list = programs_[static_cast<int>(lmp.channel())];
  if (!(lmp.end() >= lmp.start())) {
    throw MotorError("gesture '" + lmp.gesture + "': " + phaseName(lmp.phase) +
                     " ends before it starts");
  }
  if (!list.empty() && lmp.start() < list.back().end() - 1e-9) {
    throw MotorError("gesture '" + lmp.gesture + "': " + phaseName(lmp.phase) + " at " +
                     std::to_string(lmp.start()) +
                     " s overlaps the previous program of the limb (ends " +
                     std::to_string(list.back().end()) + " s)");
  }
  list.push_back(std::move(lmp));
}

void MotorControlProgram::addActivity(double t0, double t1) {
  std::array<double, 2> n{t0, t1};
  std::vector<std::array<double, 2>> out;
  for (const auto& a : activity_) {
    if (a[1] < n[0] || a[0] > n[1]) {
      out.push_back(a);
    } else {
      n = {std::min(a[0], n[0]), std::max(a[1], n[1])};
    }
  }
  out.push_back(n);
  std::sort(out.begin(), out.end());
  activity_ = std::move(out);
}

const LocalMotorProgram* MotorControlProgram::find(Channel c, double t) const {
  const auto& list = programs_[static_cast<int>(c)];
  const auto it =
      std::upper_bound(list.begin(), list.end(), t,
                       [](double x, const LocalMotorProgram& l) { return x < l.start(); });
  if (it == list.begin()) return nullptr;
  return &*(it - 1);
}

PointState MotorControlProgram::point(double t, Channel c, Derivatives d) const {
  const LocalMotorProgram* l = find(c, t);
  if (l == nullptr) {
    PointState s;
    s.p = rest_.p;
    return s;
  }
  PointState s = l->point(t, d);
  if (t > l->end()) s.v = s.a = Eigen::Vector3d::Zero();  // holding the end
  return s;
}

Eigen::Quaterniond MotorControlProgram::orientation(double t) const {
  const LocalMotorProgram* l = find(Channel::kOrientation, t);
  return l == nullptr ? rest_.R : l->orientation(t);
}

Eigen::Vector3d MotorControlProgram::orientationWeights(double t) const {
  const LocalMotorProgram* l = find(Channel::kOrientation, t);
  return l == nullptr ? Eigen::Vector3d::Zero() : l->orientationWeights();
}

frames::HandShape MotorControlProgram::handShape(double t) const {
  const LocalMotorProgram* l = find(Channel::kHandShape, t);
  return l == nullptr ? rest_.hand : l->handShape();
}

bool MotorControlProgram::active(double t) const {
  // Frames carry plan time in whole ns: a frame stamped at an activity's start is evaluated up to
  // 0.5 ns before it. Without the tolerance the first frame of every activity said "inactive", and
  // the target held the arm until the next frame (strategy 1: through the whole preparation).
  constexpr double kTimeQuantum_s = 1e-9;
  for (const auto& a : activity_) {
    if (t >= a[0] - kTimeQuantum_s && t <= a[1] + kTimeQuantum_s) return true;
  }
  return false;
}

bool MotorControlProgram::empty() const {
  for (const auto& l : programs_) {
    if (!l.empty()) return false;
  }
  return activity_.empty();
}

std::vector<double> MotorControlProgram::boundaries() const {
  std::vector<double> b;
  for (const auto& list : programs_) {
    for (const auto& l : list) {
      b.push_back(l.start());
      b.push_back(l.end());
    }
  }
  for (const auto& a : activity_) {
    b.push_back(a[0]);
    b.push_back(a[1]);
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

}  // namespace coverbal::motor

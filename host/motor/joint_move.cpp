#include "host/motor/joint_move.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>

namespace coverbal::motor {

namespace {

struct Basis {
  double h, dh, g, dg;  // h(τ), h'(τ), g(τ), g'(τ)
};

Basis basis(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
  return {10.0 * t3 - 15.0 * t4 + 6.0 * t5, 30.0 * t2 - 60.0 * t3 + 30.0 * t4,
          -4.0 * t3 + 7.0 * t4 - 3.0 * t5, -12.0 * t2 + 28.0 * t3 - 15.0 * t4};
}

// The last forward kinematics on this thread: MotorPlan::evaluate asks each arm's position and
// then its orientation at the same time.
struct Memo {
  std::uint64_t id = 0;
  double t_s = 0.0;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
};
thread_local Memo t_memo;
std::atomic<std::uint64_t> g_next_id{1};

void remember(const JointMove& m, double t_s, const Eigen::Isometry3d& X_WT) {
  t_memo.id = m.id;
  t_memo.t_s = t_s;
  t_memo.X_WT = X_WT;
}

const Eigen::Isometry3d* recalled(const JointMove& m, double t_s) {
  return m.id != 0 && t_memo.id == m.id && t_memo.t_s == t_s ? &t_memo.X_WT : nullptr;
}

}  // namespace

void JointMove::joints(double t_s, model::ArmJoints& q, model::ArmJoints* dq) const {
  const double tau = duration_s > 0.0 ? std::clamp(t_s / duration_s, 0.0, 1.0) : 1.0;
  const Basis b = basis(tau);
  q = q0 + b.h * delta + b.g * c;
  if (dq) {
    // Clamped into [0, T] like the position (the end velocity at and after T, as a quintic
    // move's; the MCP's later programs take over from there).
    *dq = duration_s > 0.0 ? model::ArmJoints((b.dh * delta + b.dg * c) / duration_s)
                           : model::ArmJoints::Zero();
  }
}

void JointMove::position(double t_s, Eigen::Vector3d& p, Eigen::Vector3d* v) const {
  const double tau = duration_s > 0.0 ? std::clamp(t_s / duration_s, 0.0, 1.0) : 1.0;
  const Basis b = basis(tau);
  const Eigen::Vector3d blend = p_off0_W + b.h * (p_off1_W - p_off0_W);
  if (!v) {
    if (const Eigen::Isometry3d* X = recalled(*this, t_s)) {
      p = X->translation() + blend;
      return;  // the joints are not needed
    }
  }
  model::ArmJoints q, dq;
  joints(t_s, q, v ? &dq : nullptr);
  model::ArmData d;
  if (v) {
    model::forwardKinematicsAndJacobian(chain, q, d);
    const double rate = duration_s > 0.0 ? b.dh / duration_s : 0.0;
    *v = d.J_W.topRows<3>() * dq + rate * (p_off1_W - p_off0_W);
  } else {
    model::forwardKinematics(chain, q, d);
  }
  remember(*this, t_s, d.X_WT);
  p = d.X_WT.translation() + blend;
}

Eigen::Quaterniond JointMove::orientation(double t_s) const {
  const double tau = duration_s > 0.0 ? std::clamp(t_s / duration_s, 0.0, 1.0) : 1.0;
  model::ArmData d;
  if (const Eigen::Isometry3d* X = recalled(*this, t_s)) {
    d.X_WT = *X;
  } else {
    model::ArmJoints q;
    joints(t_s, q);
    model::forwardKinematics(chain, q, d);
    remember(*this, t_s, d.X_WT);
  }
  // Each orientation offset acts only near its end of the move (see the header).
  const double w = kOrientationOffsetWindow;
  const double b0 = basis(std::clamp(tau / w, 0.0, 1.0)).h;
  const double b1 = basis(std::clamp((tau - (1.0 - w)) / w, 0.0, 1.0)).h;
  // Outside its window an offset is the identity or all of itself: no slerp (its acos and sines)
  // is needed there, and the result is the same (the slerp gives exactly those ends).
  Eigen::Quaterniond R = Eigen::Quaterniond(d.X_WT.linear());
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity();
  if (b0 < 1.0) R = R * (b0 <= 0.0 ? R_off0 : I.slerp(1.0 - b0, R_off0));
  if (b1 > 0.0) R = R * (b1 >= 1.0 ? R_off1 : I.slerp(b1, R_off1));
  return R.normalized();
}

JointMove makeJointMove(const model::ArmChain& chain, double duration_s,
                        const model::ArmJoints& q_from, const model::ArmJoints& q_to,
                        const model::ArmJoints& qdot_end, const Eigen::Vector3d& p_from_W,
                        const Eigen::Quaterniond& R_from_W, const Eigen::Vector3d& p_to_W,
                        const Eigen::Quaterniond& R_to_W) {
  JointMove m;
  m.id = g_next_id.fetch_add(1, std::memory_order_relaxed);
  m.chain = chain;
  m.duration_s = duration_s;
  m.q0 = q_from;
  m.delta = q_to - q_from;
  m.c = qdot_end * duration_s;
  model::ArmData a, b;
  model::forwardKinematics(chain, q_from, a);
  model::forwardKinematics(chain, q_to, b);
  m.p_off0_W = p_from_W - a.X_WT.translation();
  m.p_off1_W = p_to_W - b.X_WT.translation();
  m.R_off0 = (Eigen::Quaterniond(a.X_WT.linear()).conjugate() * R_from_W).normalized();
  m.R_off1 = (Eigen::Quaterniond(b.X_WT.linear()).conjugate() * R_to_W).normalized();
  // Slerp the short way from the identity.
  if (m.R_off0.w() < 0.0) m.R_off0.coeffs() = -m.R_off0.coeffs();
  if (m.R_off1.w() < 0.0) m.R_off1.coeffs() = -m.R_off1.coeffs();
  return m;
}

model::ArmJoints jointVelocityFor(const model::ArmChain& chain, const model::ArmJoints& q,
                                  const Eigen::Vector3d& v_W) {
  model::ArmData d;
  model::forwardKinematicsAndJacobian(chain, q, d);
  const Eigen::Matrix<double, 3, model::kArmDof> J = d.J_W.topRows<3>();
  const Eigen::Matrix3d JJt = J * J.transpose();
  Eigen::LDLT<Eigen::Matrix3d> ldlt(JJt);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-9)) return model::ArmJoints::Zero();
  return J.transpose() * ldlt.solve(v_W);
}

}  // namespace coverbal::motor

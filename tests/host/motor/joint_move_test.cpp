#include "host/motor/joint_move.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "tests/host/motor/motor_fixture.hpp"

namespace coverbal::motor {
namespace {

using test::robot;

struct Move {
  model::ArmJoints q0, q1, qdot1;
  Eigen::Vector3d p0, p1;
  Eigen::Quaterniond R0, R1;
  JointMove m;
};

// A move of the right arm between two configurations, joined to poses a little off their FK
// (the residuals the planner blends in), arriving with some joint velocity.
Move makeMove() {
  Move v;
  const model::ArmChain& chain = robot().model.arm(model::Side::kRight);
  v.q0 << 0.0, -0.12, 0.0, -0.35, 0.0;
  v.q1 << -0.6, -0.2, 0.3, -1.4, -0.8;
  v.qdot1 << -0.2, 0.0, 0.1, -0.3, 0.0;
  model::ArmData a, b;
  model::forwardKinematics(chain, v.q0, a);
  model::forwardKinematics(chain, v.q1, b);
  v.p0 = a.X_WT.translation() + Eigen::Vector3d(0.001, 0.0, 0.0);
  v.p1 = b.X_WT.translation() + Eigen::Vector3d(0.0, -0.002, 0.001);
  v.R0 = Eigen::Quaterniond(a.X_WT.linear());
  v.R1 = Eigen::Quaterniond(b.X_WT.linear()) * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY());
  v.m = makeJointMove(chain, 1.2, v.q0, v.q1, v.qdot1, v.p0, v.R0, v.p1, v.R1);
  return v;
}

TEST(JointMove, JoinsItsEndPosesWithTheAskedJointRates) {
  const Move v = makeMove();
  const JointMove& m = v.m;
  Eigen::Vector3d p, vel;
  m.position(0.0, p, &vel);
  EXPECT_LT((p - v.p0).norm(), 1e-12);
  EXPECT_LT(vel.norm(), 1e-12);
  m.position(m.duration_s, p, &vel);
  EXPECT_LT((p - v.p1).norm(), 1e-12);
  EXPECT_LT(m.orientation(0.0).angularDistance(v.R0), 1e-9);
  EXPECT_LT(m.orientation(m.duration_s).angularDistance(v.R1), 1e-9);
  // The arrival: the joints at q1 moving at qdot1, the wrist at J(q1) qdot1.
  model::ArmJoints q, dq;
  m.joints(m.duration_s, q, &dq);
  EXPECT_LT((q - v.q1).norm(), 1e-12);
  EXPECT_LT((dq - v.qdot1).norm(), 1e-12);
  model::ArmData d;
  model::forwardKinematicsAndJacobian(m.chain, v.q1, d);
  EXPECT_LT((vel - d.J_W.topRows<3>() * v.qdot1).norm(), 1e-12);
  // The velocity is the position's derivative everywhere.
  for (double t = 0.01; t < m.duration_s - 0.01; t += 0.013) {
    Eigen::Vector3d pa, pb;
    m.position(t - 1e-6, pa);
    m.position(t + 1e-6, pb);
    m.position(t, p, &vel);
    EXPECT_LT(((pb - pa) / 2e-6 - vel).norm(), 1e-6) << t;
  }
}

TEST(JointMove, BetweenItsWindowsThePoseIsTheJointsForwardKinematics) {
  const Move v = makeMove();
  const JointMove& m = v.m;
  for (double f = kOrientationOffsetWindow; f <= 1.0 - kOrientationOffsetWindow; f += 0.05) {
    const double t = f * m.duration_s;
    model::ArmJoints q;
    m.joints(t, q);
    model::ArmData d;
    model::forwardKinematics(m.chain, q, d);
    EXPECT_LT(m.orientation(t).angularDistance(Eigen::Quaterniond(d.X_WT.linear())), 1e-9) << f;
    Eigen::Vector3d p;
    m.position(t, p);
    EXPECT_LT((p - d.X_WT.translation()).norm(), 0.003) << f;  // the residual blend only
  }
  // Inside the last window the 0.6 rad offset comes in, monotonically.
  double previous = 0.0;
  for (double f = 1.0 - kOrientationOffsetWindow; f <= 1.0; f += 0.02) {
    const double t = f * m.duration_s;
    model::ArmJoints q;
    m.joints(t, q);
    model::ArmData d;
    model::forwardKinematics(m.chain, q, d);
    const double off = m.orientation(t).angularDistance(Eigen::Quaterniond(d.X_WT.linear()));
    EXPECT_GE(off, previous - 1e-12) << f;
    previous = off;
  }
  EXPECT_NEAR(previous, 0.6, 0.02);
}

// Position and orientation at one time share one forward kinematics (a per-thread memo keyed by
// the move and the time): the answers are the same bit for bit in any order, across moves.
TEST(JointMove, SharedEvaluationsGiveTheSameAnswersInAnyOrder) {
  const Move a = makeMove();
  Move b = makeMove();
  b.m = makeJointMove(b.m.chain, 0.8, b.q1, b.q0, model::ArmJoints::Zero(), b.p1, b.R1, b.p0, b.R0);
  ASSERT_NE(a.m.id, b.m.id);
  for (double t : {0.1, 0.37, 0.7}) {
    const Eigen::Quaterniond R_first = a.m.orientation(t);
    Eigen::Vector3d p_after, p_alone, v;
    a.m.position(t, p_after);
    b.m.orientation(t);            // another move in between
    a.m.position(t, p_alone, &v);  // the velocity path evaluates afresh
    b.m.position(t, v);
    const Eigen::Quaterniond R_again = a.m.orientation(t);
    EXPECT_EQ(R_first.coeffs(), R_again.coeffs()) << t;
    EXPECT_EQ(p_after, p_alone) << t;
  }
}

TEST(JointMove, PseudoInverseGivesTheLeastJointSpeedForAWristVelocity) {
  const model::ArmChain& chain = robot().model.arm(model::Side::kRight);
  model::ArmJoints q;
  q << -0.6, -0.2, 0.3, -1.4, -0.8;
  const Eigen::Vector3d v(0.1, -0.2, 0.05);
  const model::ArmJoints dq = jointVelocityFor(chain, q, v);
  model::ArmData d;
  model::forwardKinematicsAndJacobian(chain, q, d);
  EXPECT_LT((d.J_W.topRows<3>() * dq - v).norm(), 1e-12);
  // Least norm: orthogonal to the position Jacobian's null space.
  const Eigen::Matrix<double, 3, model::kArmDof> J = d.J_W.topRows<3>();
  Eigen::FullPivLU<Eigen::Matrix<double, 3, model::kArmDof>> lu(J);
  const auto N = lu.kernel();
  EXPECT_LT((N.transpose() * dq).norm(), 1e-10);
}

}  // namespace
}  // namespace coverbal::motor

#include "shared/ik/dls_ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "shared/config/hardware_config.hpp"
#include "shared/model/capsule_distance.hpp"

namespace coverbal::ik {
namespace {

constexpr double kDt = 1e-3;  // the 1 kHz loop

const model::RobotModel& robot() {
  static const model::RobotModel m = model::RobotModel::load(config::referenceUrdfPath());
  return m;
}

ArmJoints restArm(Side s) {
  ArmJoints q;
  const double roll = s == Side::kLeft ? 0.12 : -0.12;
  q << 0.0, roll, 0.0, -0.35, 0.0;
  return q;
}

IkData restData() {
  IkData d(robot());
  d.q_arm[0] = restArm(Side::kLeft);
  d.q_arm[1] = restArm(Side::kRight);
  return d;
}

ArmJoints randomArm(const model::ArmChain& ch, std::mt19937& rng, double inset) {
  ArmJoints q;
  for (int i = 0; i < kArmDof; ++i) {
    const auto& l = ch.limits[static_cast<std::size_t>(i)];
    const double r = l.upper_rad - l.lower_rad;
    std::uniform_real_distribution<double> u(l.lower_rad + inset * r, l.upper_rad - inset * r);
    q[i] = u(rng);
  }
  return q;
}

bool allFinite(const IkData& d) {
  return d.q_arm[0].allFinite() && d.q_arm[1].allFinite() && d.q_head.allFinite() &&
         d.dq_arm[0].allFinite() && d.dq_arm[1].allFinite();
}

void expectWithinLimits(const model::ArmChain& ch, const ArmJoints& q, const ArmJoints& dq) {
  for (int i = 0; i < kArmDof; ++i) {
    const auto& l = ch.limits[static_cast<std::size_t>(i)];
    EXPECT_GE(q[i], l.lower_rad - 1e-12);
    EXPECT_LE(q[i], l.upper_rad + 1e-12);
    EXPECT_LE(std::abs(dq[i]), l.velocity_rad_s * (1 + 1e-12));
  }
}

struct Weights {
  double w_p;
  Eigen::Vector3d w_o;
};

// Reachable targets (poses the arm can take, 1..3 cm and a few degrees from the seed) are met
// to <= 1 mm within 50 ticks of 1 ms (50 ms of loop time), for position-only, pointing
// (two hand axes) and full orientation tasks.
TEST(DlsIk, ReachesReachableTargetsWithin50msToOneMillimetre) {
  const IkSolver ik(robot());
  std::mt19937 rng(42);
  const std::array<Weights, 3> weights = {Weights{1.0, Eigen::Vector3d::Zero()},
                                          Weights{1.0, Eigen::Vector3d(0.1, 0.1, 0.0)},
                                          Weights{1.0, Eigen::Vector3d(0.1, 0.1, 0.1)}};
  int cases = 0;
  for (int trial = 0; cases < 300 && trial < 5000; ++trial) {
    const Side s = trial % 2 ? Side::kRight : Side::kLeft;
    const int a = model::index(s);
    const auto& ch = robot().arm(s);
    IkData d = restData();
    const ArmJoints q_goal = randomArm(ch, rng, 0.15);
    d.q_arm[a] = q_goal;
    ik.updateKinematics(d);
    if (ik.minClearance(s, d) < ik.config().collision_influence_m) continue;  // keep it free
    model::ArmData goal;
    model::forwardKinematics(ch, q_goal, goal);
    ArmJoints delta;
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < kArmDof; ++i) delta[i] = n(rng);
    d.q_arm[a] = q_goal + delta.normalized() * 0.04;  // 0.04 rad off in joint space
    ik.updateKinematics(d);
    const double start_err = (d.robot.arm[a].X_WT.translation() - goal.X_WT.translation()).norm();
    if (start_err < 0.01 || start_err > 0.03 ||
        ik.minClearance(s, d) < ik.config().collision_influence_m)
      continue;
    const Weights& w = weights[static_cast<std::size_t>(cases % 3)];
    ArmTarget t;
    t.p_WH = goal.X_WT.translation();
    t.R_WH = Eigen::Quaterniond(goal.X_WT.linear());
    t.w_position = w.w_p;
    t.w_orientation_H = w.w_o;
    for (int k = 0; k < 50; ++k) {
      ik.stepArm(s, t, kDt, d);
      expectWithinLimits(ch, d.q_arm[a], d.dq_arm[a]);
    }
    double pe, oe;
    ik.taskError(s, t, d, pe, oe);
    EXPECT_LE(pe, 1e-3) << "case " << cases << " start " << start_err;
    EXPECT_LE(oe, 0.02) << "case " << cases;
    ++cases;
  }
  EXPECT_GE(cases, 300);
}

// A moving target (feed-forward velocity from the interpolation) is tracked with small lag.
TEST(DlsIk, TracksMovingTargetWithFeedForward) {
  const IkSolver ik(robot());
  IkData d = restData();
  d.q_arm[0] << -0.8, 0.3, 0.2, -1.5, 0.0;
  ik.updateKinematics(d);
  const Eigen::Vector3d p0 = d.robot.arm[0].X_WT.translation();
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double tt = k * kDt;
    ArmTarget t;
    // A 5 cm circle at 0.2 m/s.
    const double w = 4.0;
    t.p_WH = p0 + Eigen::Vector3d(0.05 * std::sin(w * tt), 0.05 * (1 - std::cos(w * tt)), 0.0);
    t.v_WH = Eigen::Vector3d(0.05 * w * std::cos(w * tt), 0.05 * w * std::sin(w * tt), 0.0);
    ik.stepArm(Side::kLeft, t, kDt, d);
    t.p_WH = p0 + Eigen::Vector3d(0.05 * std::sin(w * (tt + kDt)),
                                  0.05 * (1 - std::cos(w * (tt + kDt))), 0.0);
    worst = std::max(worst, (d.robot.arm[0].X_WT.translation() - t.p_WH).norm());
  }
  EXPECT_LT(worst, 1e-3);
}

// Far out of reach, at the shoulder, and at full stretch: no NaN, joint speed within limits,
// positions within limits, and the wrist ends as close as the arm can get.
TEST(DlsIk, DegradesGracefullyForUnreachableAndSingularTargets) {
  const IkSolver ik(robot());
  const auto& ch = robot().arm(Side::kLeft);
  const std::array<Eigen::Vector3d, 5> targets = {
      Eigen::Vector3d(2.0, 0.3, 0.4),    // far out of reach in front
      Eigen::Vector3d(0.0, 0.22, -1.5),  // straight below: along the singular stretched arm
      Eigen::Vector3d(0.0, 0.22, 0.42),  // the shoulder centre itself
      Eigen::Vector3d(0.0, 0.22 + 1e-9, 0.42 + 0.53),  // exactly at full reach above
      Eigen::Vector3d(1e3, -1e3, 1e3)};
  for (const auto& p : targets) {
    for (bool stretched : {false, true}) {
      IkData d = restData();
      if (stretched) d.q_arm[0].setZero();  // q = 0: elbow straight, a singular configuration
      ik.updateKinematics(d);
      for (const bool with_orientation : {false, true}) {
        ArmTarget t;
        t.p_WH = p;
        if (with_orientation) t.w_orientation_H = Eigen::Vector3d(0.1, 0.1, 0.0);
        double max_speed = 0.0;
        for (int k = 0; k < 3000; ++k) {
          ik.stepArm(Side::kLeft, t, kDt, d);
          ASSERT_TRUE(allFinite(d)) << p.transpose();
          expectWithinLimits(ch, d.q_arm[0], d.dq_arm[0]);
          max_speed = std::max(max_speed, d.dq_arm[0].cwiseAbs().maxCoeff());
        }
        EXPECT_LE(max_speed, 3.0 + 1e-9);  // the fastest joint's limit (expectWithinLimits: each)
        // Position only: the arm ends stretched toward a far target (the hand-down orientation
        // of the other case competes with pointing the arm at it).
        if (p.norm() > 1.5 && !with_orientation) {
          const double reach = robot().armReach(Side::kLeft);
          const Eigen::Vector3d shoulder = robot().arm(Side::kLeft).X_PJ[0].translation();
          const double dist = (d.robot.arm[0].X_WT.translation() - p).norm();
          EXPECT_LT(dist, (p - shoulder).norm() - reach + 0.02) << p.transpose();
        }
      }
    }
  }
}

TEST(DlsIk, RejectsInvalidTargetsWithoutMoving) {
  const IkSolver ik(robot());
  IkData d = restData();
  ik.updateKinematics(d);
  const ArmJoints q0 = d.q_arm[0];
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<ArmTarget> bad(6);
  bad[0].p_WH.x() = nan;
  bad[1].p_WH.y() = inf;
  bad[2].R_WH.coeffs().setZero();
  bad[3].w_position = -1.0;
  bad[4].w_orientation_H.z() = nan;
  bad[5].v_WH.x() = inf;
  for (const auto& t : bad) {
    EXPECT_EQ(ik.stepArm(Side::kLeft, t, kDt, d), IkStatus::kInvalidTarget);
    EXPECT_EQ(d.q_arm[0], q0);
    EXPECT_TRUE(d.dq_arm[0].isZero());
  }
  EXPECT_EQ(ik.stepArm(Side::kLeft, ArmTarget{}, nan, d), IkStatus::kInvalidTarget);
  EXPECT_EQ(ik.stepHead(GazeTarget{true, Eigen::Vector3d(nan, 0, 0)}, kDt, d),
            IkStatus::kInvalidTarget);
}

// The step's predicted wrist motion (J dq dt) matches the finite-difference motion of forward
// kinematics, and the collision constraint rows match finite differences of the clearance.
TEST(DlsIk, JacobianStepsMatchFiniteDifferences) {
  const IkSolver ik(robot());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Side s = trial % 2 ? Side::kRight : Side::kLeft;
    const int a = model::index(s);
    const auto& ch = robot().arm(s);
    IkData d = restData();
    d.q_arm[a] = randomArm(ch, rng, 0.05);
    ik.updateKinematics(d);
    const model::ArmData before = d.robot.arm[a];
    ArmTarget t;
    t.p_WH = before.X_WT.translation() + Eigen::Vector3d(0.01, -0.005, 0.008);
    t.R_WH = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())) *
             Eigen::Quaterniond(before.X_WT.linear());
    t.w_orientation_H = Eigen::Vector3d(0.2, 0.2, 0.2);
    const double dt = 1e-5;
    const ArmJoints q0 = d.q_arm[a];
    ik.stepArm(s, t, dt, d);
    const ArmJoints dq = d.dq_arm[a];
    const Eigen::Matrix<double, 6, 1> predicted = before.J_W * dq * dt;
    const Eigen::Vector3d dp = d.robot.arm[a].X_WT.translation() - before.X_WT.translation();
    const Eigen::Vector3d dw = orientationError(Eigen::Quaterniond(d.robot.arm[a].X_WT.linear()),
                                                Eigen::Quaterniond(before.X_WT.linear()));
    const double step = (dq * dt).norm();
    EXPECT_LT((dp - predicted.head<3>()).norm(), 1e-3 * step + 1e-12);
    EXPECT_LT((dw - predicted.tail<3>()).norm(), 1e-3 * step + 1e-12);
    // The step reduces the weighted error (first order: by gain*dt of it).
    double pe0 = (t.p_WH - before.X_WT.translation()).norm(), pe1, oe1;
    ik.taskError(s, t, d, pe1, oe1);
    if (d.arm[a].status == IkStatus::kOk) {
      EXPECT_LT(pe1, pe0);
    }

    // Collision rows: a_i = d clearance / d q_i.
    d.q_arm[a] = q0;
    ik.updateKinematics(d);
    const auto& caps = robot().capsules();
    (void)caps;
    for (const auto& p : ik.collisionPairs(s)) {
      auto clearance = [&](const ArmJoints& q) {
        IkData e = d;
        e.q_arm[a] = q;
        ik.updateKinematics(e);
        const auto& c1 = e.robot.capsules_W[static_cast<std::size_t>(p.self)];
        const auto& c2 = e.robot.capsules_W[static_cast<std::size_t>(p.other)];
        return model::closestPointsSegments(c1.p_WA, c1.p_WB, c2.p_WA, c2.p_WB).distance_m -
               c1.radius_m - c2.radius_m;
      };
      const double c0 = clearance(q0);
      if (c0 < 0.005 || c0 > ik.config().collision_influence_m) continue;
      // Recover the row the solver builds for this pair.
      IkData e = d;
      ArmTarget hold;
      hold.p_WH = before.X_WT.translation();
      hold.w_position = 0.0;
      ik.stepArm(s, hold, 1e-6, e);
      const CollisionConstraint* row = nullptr;
      for (const auto& k : e.constraints[a])
        if (k.capsule_self == p.self && k.capsule_other == p.other) row = &k;
      ASSERT_NE(row, nullptr);
      for (int i = 0; i < kArmDof; ++i) {
        const double h = 1e-6;
        ArmJoints qp = q0, qm = q0;
        qp[i] += h;
        qm[i] -= h;
        const double fd = (clearance(qp) - clearance(qm)) / (2 * h);
        if (e.arm[a].fixed_joints == 0) {
          EXPECT_NEAR(row->a[i], fd, 1e-5) << "joint " << i;
        }
      }
    }
  }
}

// Targets inside the torso, the head and the other arm: the forearm and hand stop at the
// clearance and never get closer, while the arm moves as close as allowed.
TEST(DlsIk, SelfCollisionKeepsClearanceForTargetsInsideTheBody) {
  const IkSolver ik(robot());
  const double clear = ik.config().collision_clearance_m;
  const std::array<Eigen::Vector3d, 6> targets = {
      Eigen::Vector3d(0.0, 0.0, 0.25),    Eigen::Vector3d(0.05, 0.0, 0.10),
      Eigen::Vector3d(0.0, 0.05, 0.4),    Eigen::Vector3d(0.0, 0.0, 0.65),  // inside the head
      Eigen::Vector3d(0.0, -0.22, -0.05),  // where the right forearm hangs
      Eigen::Vector3d(0.10, -0.05, 0.2)};
  for (const auto& p : targets) {
    for (const Side s : {Side::kLeft, Side::kRight}) {
      IkData d = restData();
      ik.updateKinematics(d);
      ArmTarget t;
      t.p_WH = p;
      if (s == Side::kRight) t.p_WH.y() = -t.p_WH.y();
      double min_c = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 4000; ++k) {
        ik.stepArm(s, t, kDt, d);
        ASSERT_TRUE(allFinite(d));
        min_c = std::min(min_c, ik.minClearance(s, d));
      }
      EXPECT_GE(min_c, clear - 1e-4) << "target " << t.p_WH.transpose();
      EXPECT_LT(min_c, clear + 0.03) << "the arm should approach the body: " << t.p_WH.transpose();
    }
  }
}

TEST(DlsIk, HeadAimsAtGazeTarget) {
  const IkSolver ik(robot());
  IkData d = restData();
  ik.updateKinematics(d);
  const std::array<Eigen::Vector3d, 3> gaze = {Eigen::Vector3d(1.0, 0.5, 0.3),
                                               Eigen::Vector3d(1.0, -0.3, 1.2),
                                               Eigen::Vector3d(0.8, 0.0, 0.62)};
  for (const auto& g : gaze) {
    for (int k = 0; k < 1000; ++k) {
      ik.stepHead(GazeTarget{true, g}, kDt, d);
      ASSERT_TRUE(d.q_head.allFinite());
      for (int i = 0; i < kHeadDof; ++i)
        EXPECT_LE(std::abs(d.dq_head[i]),
                  robot().head().limits[static_cast<std::size_t>(i)].velocity_rad_s + 1e-9);
    }
    EXPECT_LT(d.gaze_error_rad, 5e-3) << g.transpose();
  }
  // Behind the robot and out of the pan range: bounded, within limits, no NaN.
  for (int k = 0; k < 2000; ++k)
    ik.stepHead(GazeTarget{true, Eigen::Vector3d(-1.0, 0.0, 0.6)}, kDt, d);
  ASSERT_TRUE(d.q_head.allFinite());
  for (int i = 0; i < kHeadDof; ++i) {
    EXPECT_GE(d.q_head[i], robot().head().limits[static_cast<std::size_t>(i)].lower_rad);
    EXPECT_LE(d.q_head[i], robot().head().limits[static_cast<std::size_t>(i)].upper_rad);
  }
}

// Every reachable pose is found again from a seed ~0.15 rad per joint away, with the default
// restarts and also by the seed attempt alone (the polish phase without the secondary task
// removes the damped posture pull's offset near the goal).
TEST(DlsIk, SolveToConvergenceFromSeed) {
  IkConfig no_restarts;
  no_restarts.solve_restarts = 0;
  for (const IkSolver& ik : {IkSolver(robot()), IkSolver(robot(), no_restarts)}) {
    std::mt19937 rng(3);
    int converged = 0, tried = 0;
    for (int trial = 0; trial < 800 && tried < 200; ++trial) {
      IkData d = restData();
      const ArmJoints q_goal = randomArm(robot().arm(Side::kRight), rng, 0.1);
      d.q_arm[1] = q_goal;
      ik.updateKinematics(d);
      if (ik.minClearance(Side::kRight, d) < ik.config().collision_influence_m) continue;
      ++tried;
      ArmTarget t;
      t.p_WH = d.robot.arm[1].X_WT.translation();
      t.R_WH = Eigen::Quaterniond(d.robot.arm[1].X_WT.linear());
      t.w_orientation_H = tried % 2 ? Eigen::Vector3d(0.1, 0.1, 0.0) : Eigen::Vector3d(1, 1, 0.1);
      std::normal_distribution<double> n(0.0, 0.15);
      for (int i = 0; i < kArmDof; ++i)
        d.q_arm[1][i] = q_goal[i] + n(rng);  // seed: 0.15 rad off per joint
      const SolveResult r = ik.solveArm(Side::kRight, t, d);
      EXPECT_GE(r.min_clearance_m, ik.config().collision_clearance_m - 1e-4);
      expectWithinLimits(robot().arm(Side::kRight), d.q_arm[1], ArmJoints::Zero());
      if (r.converged) {
        ++converged;
        EXPECT_LE(r.position_error_m, 1e-4);
        EXPECT_LE(r.orientation_error_rad, 1e-3);
        double pe, oe;  // the state left in data is the reported one
        ik.taskError(Side::kRight, t, d, pe, oe);
        EXPECT_NEAR(pe, r.position_error_m, 1e-12);
      } else {
        // Not converged is reported honestly: the error is above the tolerance.
        EXPECT_TRUE(r.position_error_m > 1e-4 || r.orientation_error_rad > 1e-3);
      }
    }
    EXPECT_EQ(tried, 200);
    EXPECT_EQ(converged, tried) << "restarts " << ik.config().solve_restarts;
  }
  // Unreachable: reported as not converged with the remaining error.
  const IkSolver ik(robot());
  IkData d = restData();
  ArmTarget far;
  far.p_WH = Eigen::Vector3d(1.5, 0.2, 0.4);
  const SolveResult r = ik.solveArm(Side::kLeft, far, d);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error_m, 0.5);
  EXPECT_LT(r.position_error_m, 1.5 - 0.53 + 0.05);
}

// The well-conditioned fast path (one Cholesky-type solve) gives the selectively damped
// solution: with max_damping = 0 the damping is min_damping in every direction, and a solver
// whose singular_threshold is huge always takes the eigendecomposition path. Both must give the
// same step for random poses, targets and task weights (position only, pointing, full).
TEST(DlsIk, FastSolveMatchesEigendecompositionPath) {
  IkConfig fast;
  fast.max_damping = 0.0;
  IkConfig eigen = fast;
  eigen.singular_threshold = 1e6;
  const IkSolver ik_fast(robot(), fast), ik_eigen(robot(), eigen);
  std::mt19937 rng(11);
  const std::array<Eigen::Vector3d, 3> weights = {
      Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 1.0, 0.1), Eigen::Vector3d(0.1, 0.1, 0.0)};
  int compared = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Side s = trial % 2 ? Side::kRight : Side::kLeft;
    const int a = model::index(s);
    IkData d1 = restData();
    d1.q_arm[a] = randomArm(robot().arm(s), rng, 0.2);
    const ArmJoints q_goal = randomArm(robot().arm(s), rng, 0.2);
    ik_fast.updateKinematics(d1);
    if (ik_fast.minClearance(s, d1) < fast.collision_influence_m) continue;
    model::ArmData goal;
    model::forwardKinematics(robot().arm(s), q_goal, goal);
    ArmTarget t;
    t.p_WH = goal.X_WT.translation();
    t.R_WH = Eigen::Quaterniond(goal.X_WT.linear());
    t.w_orientation_H = weights[static_cast<std::size_t>(trial % 3)];
    IkData d2 = d1;
    ik_fast.stepArm(s, t, kDt, d1);
    ik_eigen.stepArm(s, t, kDt, d2);
    if (d1.arm[a].active_collision_constraints > 0) continue;
    EXPECT_EQ(d1.arm[a].fixed_joints, d2.arm[a].fixed_joints) << trial;
    EXPECT_LE((d1.dq_arm[a] - d2.dq_arm[a]).norm(), 1e-9 * (1.0 + d2.dq_arm[a].norm())) << trial;
    ++compared;
  }
  EXPECT_GE(compared, 200);
}

TEST(DlsIk, RejectsBadConfiguration) {
  IkConfig c;
  c.collision_influence_m = c.collision_clearance_m;
  EXPECT_THROW(IkSolver(robot(), c), std::invalid_argument);
  IkConfig c2;
  c2.preferred_posture_left_rad = {0.0, 0.0};
  EXPECT_THROW(IkSolver(robot(), c2), std::invalid_argument);
  IkConfig c3;
  c3.solve_restarts = 5;
  EXPECT_THROW(IkSolver(robot(), c3), std::invalid_argument);
}

}  // namespace
}  // namespace coverbal::ik

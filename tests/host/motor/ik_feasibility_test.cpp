// The IK-based feasibility checker on the reference robot: poses of known configurations are
// reachable, poses beyond reach or with a finger direction the 5-DOF arm cannot take there are
// not, and the nearest reachable pose is one the arm really takes.
#include "host/motor/ik_feasibility.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "host/motor/hand_orientation.hpp"
#include "host/motor/motor_error.hpp"
#include "shared/model/kinematics.hpp"
#include "tests/host/motor/motor_fixture.hpp"

namespace coverbal::motor {
namespace {

using test::robot;
constexpr model::Side R = model::Side::kRight;
constexpr model::Side L = model::Side::kLeft;

const IkFeasibility& checker() {
  static const IkFeasibility c(robot().model);
  return c;
}

// The wrist pose of arm `side` at joint fractions u (0: lower limit, 1: upper limit).
Eigen::Isometry3d poseAt(model::Side side, const std::array<double, model::kArmDof>& u) {
  const model::ArmChain& chain = robot().model.arm(side);
  model::ArmJoints q;
  for (int j = 0; j < model::kArmDof; ++j) {
    const auto& l = chain.limits[static_cast<std::size_t>(j)];
    q[j] = l.lower_rad + u[static_cast<std::size_t>(j)] * (l.upper_rad - l.lower_rad);
  }
  model::ArmData d;
  model::forwardKinematics(chain, q, d);
  return d.X_WT;
}

TEST(IkFeasibility, PosesOfJointLimitedConfigurationsAreReachable) {
  // Configurations inside the limits, arms in front of the body (shoulder pitch forward).
  const std::array<std::array<double, model::kArmDof>, 3> fractions{
      {{0.55, 0.5, 0.5, 0.5, 0.5}, {0.6, 0.45, 0.4, 0.6, 0.3}, {0.5, 0.5, 0.6, 0.4, 0.7}}};
  for (const auto& u : fractions) {
    for (model::Side side : {L, R}) {
      const Eigen::Isometry3d X = poseAt(side, u);
      const Eigen::Quaterniond Rq(X.linear());
      for (const OrientationPriority prio :
           {OrientationPriority::kPalm, OrientationPriority::kFinger}) {
        const FeasibilityResult r =
            checker().check(side, X.translation(), Rq, orientationWeights(prio));
        EXPECT_TRUE(r.feasible) << r.reason << " " << r.position_error_m << " m "
                                << r.orientation_error_rad << " rad";
        EXPECT_EQ((r.p_WH - X.translation()).norm(), 0.0);  // kept as asked
      }
    }
  }
}

TEST(IkFeasibility, BeyondReachIsProjectedOntoAReachablePoint) {
  const Eigen::Vector3d p_WS = robot().model.arm(R).X_PJ[0].translation();
  const Eigen::Vector3d far = p_WS + Eigen::Vector3d(1.2, -0.3, 0.1);
  const FeasibilityResult r =
      checker().check(R, far, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(r.feasible);
  EXPECT_STREQ(r.reason, "beyond reach");
  EXPECT_GT(r.position_error_m, 0.5);
  EXPECT_LE((r.p_WH - p_WS).norm(), robot().model.armReach(R) + 1e-6);
  // The nearest reachable point is stretched out towards the asked one, and reachable.
  EXPECT_GT((r.p_WH - p_WS).normalized().dot((far - p_WS).normalized()), 0.95);
  EXPECT_TRUE(
      checker().check(R, r.p_WH, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()).feasible);
}

TEST(IkFeasibility, InsideTheTorsoIsNotReachable) {
  const FeasibilityResult r =
      checker().check(R, Eigen::Vector3d(0.0, -0.02, 0.25), Eigen::Quaterniond::Identity(),
                      Eigen::Vector3d::Zero());
  EXPECT_FALSE(r.feasible);
  EXPECT_GT(r.position_error_m, 0.02);
}

TEST(IkFeasibility, AFingerDirectionTheArmCannotTakeThereIsReportedWithThePositionKept) {
  // A reachable pose with the elbow bent, then the extended fingers along the shoulder→wrist
  // line: a 5-DOF arm moves its finger direction only with the elbow's swivel about that line
  // (the forearm stays on a cone around it), so pointing that way from this wrist point is out of
  // reach although the point is not.
  const Eigen::Isometry3d X = poseAt(R, {0.6, 0.5, 0.5, 0.5, 0.5});
  const Eigen::Quaterniond Rq(X.linear());
  const Eigen::Vector3d axis =
      (X.translation() - robot().model.arm(R).X_PJ[0].translation()).normalized();
  const Eigen::Quaterniond turned = handRotation(
      HandOrientation{axis, axis.cross(Eigen::Vector3d::UnitZ())}, OrientationPriority::kFinger);
  const Eigen::Vector3d w_finger = orientationWeights(OrientationPriority::kFinger);
  const FeasibilityResult r = checker().check(R, X.translation(), turned, w_finger);
  ASSERT_FALSE(r.feasible);
  EXPECT_STREQ(r.reason, "orientation not reachable at this position");
  EXPECT_GT(r.orientation_error_rad, checker().options().orientation_tolerance_rad);
  EXPECT_LE((r.p_WH - X.translation()).norm(), checker().options().position_tolerance_m);
  // Roll about the fingers is soft for pointing: turning it alone stays reachable.
  const Eigen::Quaterniond rolled =
      Rq * Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(checker().check(R, X.translation(), rolled, w_finger).feasible);
}

TEST(IkFeasibility, PathCheckAgreesWithSingleChecksOnAReachableMovement) {
  // A joint-space line between two configurations: every wrist pose on it is reachable.
  std::vector<PoseQuery> poses;
  for (int k = 0; k <= 60; ++k) {
    const double s = k / 60.0;
    const Eigen::Isometry3d X =
        poseAt(R, {0.5 + 0.1 * s, 0.5 - 0.05 * s, 0.4 + 0.2 * s, 0.6 - 0.2 * s, 0.3 + 0.4 * s});
    PoseQuery q;
    q.p_WH = X.translation();
    q.R_WH = Eigen::Quaterniond(X.linear());
    q.w_orientation_H = orientationWeights(OrientationPriority::kPalm);
    q.key = k % 20 == 0;
    poses.push_back(q);
  }
  std::vector<FeasibilityResult> out;
  checker().checkPath(R, poses, out);
  ASSERT_EQ(out.size(), poses.size());
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_TRUE(out[i].feasible) << i << out[i].reason;
  const auto stats = IkFeasibility::lastPathStats();
  // IK on the stride, the ends and the key poses only; warm starts converge in a few steps.
  EXPECT_LT(stats.solves, 20);
  EXPECT_LT(stats.iterations, 10 * stats.solves);
  // An unreachable stretch in the middle is found pose by pose at its ends.
  const Eigen::Vector3d p_WS = robot().model.arm(R).X_PJ[0].translation();
  for (std::size_t i = 25; i <= 35; ++i) {
    poses[i].p_WH = p_WS + Eigen::Vector3d(1.5, -0.3, 0.0);
    poses[i].w_orientation_H.setZero();
  }
  checker().checkPath(R, poses, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].feasible, i < 25 || i > 35) << i;
    if (!out[i].feasible) {
      EXPECT_GT(out[i].position_error_m, 0.5) << i;
    }
  }
}

TEST(IkFeasibility, AHoldIsCheckedInFullOnceAndReportedAtEveryPose) {
  // A hold: the same key pose at its start and end and every scan pose between, with a finger
  // direction the arm cannot take there (as above). Every pose is reported: the key poses with the
  // first one's full check, the poses between with the position its solution reaches.
  const Eigen::Isometry3d X = poseAt(R, {0.6, 0.5, 0.5, 0.5, 0.5});
  const Eigen::Vector3d axis =
      (X.translation() - robot().model.arm(R).X_PJ[0].translation()).normalized();
  PoseQuery hold;
  hold.p_WH = X.translation();
  hold.R_WH = handRotation(HandOrientation{axis, axis.cross(Eigen::Vector3d::UnitZ())},
                           OrientationPriority::kFinger);
  hold.w_orientation_H = orientationWeights(OrientationPriority::kFinger);
  hold.key = true;
  std::vector<FeasibilityResult> once;
  checker().checkPath(R, {hold}, once);
  ASSERT_EQ(once.size(), 1u);
  ASSERT_FALSE(once[0].feasible);
  ASSERT_TRUE(once[0].position_reachable);
  const int solves_once = IkFeasibility::lastPathStats().solves;

  std::vector<PoseQuery> poses(25, hold);
  for (std::size_t i = 1; i + 1 < poses.size(); ++i) poses[i].key = false;
  std::vector<FeasibilityResult> out;
  checker().checkPath(R, poses, out);
  ASSERT_EQ(out.size(), poses.size());
  for (std::size_t k : {std::size_t{0}, poses.size() - 1}) {
    EXPECT_FALSE(out[k].feasible) << k;
    EXPECT_TRUE(out[k].position_reachable) << k;
    EXPECT_STREQ(out[k].reason, once[0].reason) << k;
    EXPECT_EQ(out[k].orientation_error_rad, once[0].orientation_error_rad) << k;
  }
  // The poses between (no orientation check there) have the position reached.
  for (std::size_t i = 1; i + 1 < out.size(); ++i) {
    EXPECT_TRUE(out[i].feasible || out[i].position_reachable) << i;
    EXPECT_LE((out[i].p_WH - hold.p_WH).norm(), checker().options().position_tolerance_m) << i;
  }
  // The start in full, the stride poses and the end from it: no more solves than one check.
  EXPECT_EQ(IkFeasibility::lastPathStats().solves, solves_once);
}

TEST(IkFeasibility, ThePlannerChecksWithTheIkByDefault) {
  EXPECT_NE(robot().planner.checker().name().find("IK"), std::string::npos);
  EXPECT_THROW(
      [] {
        IkFeasibilityOptions o;
        o.path_stride = 0;
        IkFeasibility bad(robot().model, o);
      }(),
      MotorError);
}

}  // namespace
}  // namespace coverbal::motor

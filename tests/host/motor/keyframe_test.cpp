// Keyframe animations on the reference virtual human.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <numbers>

#include "host/motor/motor_error.hpp"
#include "tests/host/motor/motor_fixture.hpp"

namespace coverbal::motor {
namespace {

using test::robot;
constexpr double kDeg = std::numbers::pi / 180.0;

VirtualHuman::Posture posture(const VirtualHuman& vh, const std::vector<JointPosture>& js) {
  VirtualHuman::Posture q = vh.zeroPosture();
  for (const auto& j : js) {
    for (std::size_t k = 0; k < j.angles_deg.size(); ++k) {
      q[static_cast<std::size_t>(vh.jointIndex(j.joint))][static_cast<int>(k)] =
          j.angles_deg[k] * kDeg;
    }
  }
  return q;
}

TEST(VirtualHuman, ZeroPostureHangsTheArmsAndElbowFlexionBringsTheHandForward) {
  const VirtualHuman& vh = robot().planner.skeleton();
  const Eigen::Isometry3d X0 = vh.wristPose(model::Side::kRight, vh.zeroPosture());
  EXPECT_LT((X0.translation() - Eigen::Vector3d(0, -0.19, 1.42 - 0.56)).norm(), 1e-12);
  const auto q = posture(vh, {{"r_elbow", {0, 90, 0}}});
  const Eigen::Isometry3d X1 = vh.wristPose(model::Side::kRight, q);
  EXPECT_LT((X1.translation() - Eigen::Vector3d(0.26, -0.19, 1.42 - 0.30)).norm(), 1e-12);
  // Scaled into the robot: zero posture → the robot's wrist straight below its shoulder at full
  // reach.
  Eigen::Vector3d p;
  HandOrientation o;
  vh.robotWrist(robot().model, model::Side::kRight, vh.zeroPosture(), p, o);
  const Eigen::Vector3d p_WS = robot().model.arm(model::Side::kRight).X_PJ[0].translation();
  EXPECT_LT(
      (p - (p_WS - Eigen::Vector3d(0, 0, robot().model.armReach(model::Side::kRight)))).norm(),
      1e-12);
  EXPECT_LT((o.ext_finger_W - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((o.palm_normal_W - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);  // right palm faces left
}

TEST(VirtualHuman, BadFilesAreErrorsWithALocation) {
  EXPECT_THROW(VirtualHuman::fromJson("{", "vh.json"), MotorError);
  try {
    VirtualHuman::fromJson(R"({"euler": "zyx", "joints": [], "arms": {}})", "vh.json");
    FAIL();
  } catch (const MotorError& e) {
    EXPECT_NE(std::string(e.what()).find("vh.json:1:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(VirtualHuman::load("/nonexistent/vh.json"), MotorError);
}

// The single-wave postures of the MURML corpus (gestures_single-wave.xml).
KeyframeAnimation singleWave() {
  KeyframeAnimation k;
  k.frames = {
      {1.0,
       {{"r_elbow", {0, 53, 0}},
        {"r_shoulder", {-1, 40, -7}},
        {"r_wrist", {4, -3, -26}},
        {"rh_t_joint0", {0, 45, -33}}}},
      {1.3, {{"r_elbow", {0, 116, 0}}, {"r_shoulder", {-3, 35, 20}}, {"r_wrist", {5, 4, -78}}}},
      {1.5, {{"r_elbow", {0, 116, 0}}, {"r_shoulder", {-3, 35, 20}}, {"r_wrist", {5, 4, -78}}}},
      {1.7, {{"r_elbow", {0, 53, 0}}, {"r_shoulder", {-1, 40, 0}}, {"r_wrist", {4, -3, -26}}}},
      {2.0,
       {{"r_wrist", {4, -2, -5}},
        {"r_elbow", {0, 5, 0}},
        {"r_shoulder", {-1, 0, 0}},
        {"Humanoid", {}}}},
  };
  return k;
}

TEST(Keyframes, ReplayHitsTheSkeletonPosesScaledIntoTheRobot) {
  GestureSpec g;
  g.id = "singleWave";
  g.timing.stroke_start_s = 0.8;
  g.keyframes = singleWave();
  const MotorPlan plan = robot().planner.plan({{g}});
  const VirtualHuman& vh = robot().planner.skeleton();
  const MotorControlProgram& m = plan.arm(model::Side::kRight);
  EXPECT_TRUE(plan.arm(model::Side::kLeft).empty());
  // Joints persist from frame to frame, as in the MURML file.
  std::vector<JointPosture> acc;
  for (const Keyframe& f : g.keyframes->frames) {
    for (const auto& j : f.posture) {
      if (vh.jointIndex(j.joint) < 0) continue;
      std::erase_if(acc, [&](const JointPosture& a) { return a.joint == j.joint; });
      acc.push_back(j);
    }
    Eigen::Vector3d p;
    HandOrientation o;
    vh.robotWrist(robot().model, model::Side::kRight, posture(vh, acc), p, o);
    const double t = 0.8 + (f.time_s - 1.0);
    EXPECT_LT((m.point(t).p - p).norm(), 1e-9) << t;
    const HandOrientation got = handOrientation(m.orientation(t));
    EXPECT_LT((got.palm_normal_W - o.palm_normal_W).norm(), 1e-9) << t;
    EXPECT_NEAR(got.ext_finger_W.dot(o.palm_normal_W), 0.0, 1e-9);
  }
  // The wave raises the hand: at the second key the wrist is above the elbow height of the robot.
  EXPECT_GT(m.point(1.1).p.z(),
            robot().model.arm(model::Side::kRight).X_PJ[0].translation().z() - 0.28);
  // Unknown joints are warnings, finger joints silently ignored.
  ASSERT_EQ(plan.report().warnings.size(), 1u);
  EXPECT_NE(plan.report().warnings[0].find("Humanoid"), std::string::npos);
  // Velocity continuous through the keys.
  for (double t : {1.1, 1.3, 1.5}) {
    EXPECT_LT((m.point(t - 1e-9).v - m.point(t + 1e-9).v).norm(), 1e-5) << t;
  }
}

// A non-finite angle is bad input: a MotorError naming the gesture and the joint, before any
// pose is planned (and the scheduler's estimate, which replays the same keys, fails alike).
TEST(Keyframes, NonFiniteAnglesAreAnErrorNamingTheGestureAndJoint) {
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    GestureSpec g;
    g.id = "badWave";
    g.timing.stroke_start_s = 0.8;
    g.keyframes = singleWave();
    g.keyframes->frames[1].posture[0].angles_deg[1] = bad;  // r_elbow's flexion at the 2nd key
    try {
      (void)robot().planner.plan({{g}});
      FAIL() << "no error for angle " << bad;
    } catch (const MotorError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("badWave"), std::string::npos) << what;
      EXPECT_NE(what.find("r_elbow"), std::string::npos) << what;
      EXPECT_NE(what.find("non-finite"), std::string::npos) << what;
    }
    EXPECT_THROW((void)robot().planner.keyframeWristPoses(g, model::Side::kRight), MotorError);
  }
}

}  // namespace
}  // namespace coverbal::motor

// Keyframe animations on the reference virtual human.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>

#include "host/motor/motor_error.hpp"
#include "shared/model/kinematics.hpp"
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

// The neck (vc7 … vc1) and the skull (skullbase) in V's axes: the second Euler angle nods the
// face down, the third turns it left, the first rolls the crown to the right; the neck's and the
// skull's rotations compose.
TEST(VirtualHuman, NeckAndSkullRotationsComposeIntoTheHeadsYawPitchAndRoll) {
  const VirtualHuman& vh = robot().planner.skeleton();
  ASSERT_TRUE(vh.hasHead());
  for (const char* j : {"vc7", "vc6", "vc5", "vc4", "vc3", "vc2", "vc1", "skullbase"}) {
    EXPECT_TRUE(vh.isHeadJoint(vh.jointIndex(j))) << j;
    EXPECT_FALSE(vh.isIgnored(j)) << j;
  }
  EXPECT_FALSE(vh.isHeadJoint(vh.jointIndex("r_elbow")));
  EXPECT_FALSE(vh.isHeadJoint(-1));
  EXPECT_TRUE(vh.isArmJoint(model::Side::kRight, vh.jointIndex("r_elbow")));
  EXPECT_FALSE(vh.isArmJoint(model::Side::kLeft, vh.jointIndex("r_elbow")));
  for (const char* j : {"vt3", "vl1", "HumanoidRoot", "sacroiliac"}) EXPECT_TRUE(vh.isIgnored(j));
  auto angles = [&](const std::vector<JointPosture>& js) { return vh.headAngles(posture(vh, js)); };
  const VirtualHuman::HeadAngles zero = angles({});
  EXPECT_NEAR(zero.yaw_rad, 0.0, 1e-15);
  EXPECT_NEAR(zero.pitch_rad, 0.0, 1e-15);
  EXPECT_NEAR(zero.roll_rad, 0.0, 1e-15);
  EXPECT_LT((zero.forward_V - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  const VirtualHuman::HeadAngles nod = angles({{"vc4", {0, 4, 0}}, {"skullbase", {0, 8, 0}}});
  EXPECT_NEAR(nod.pitch_rad, 12 * kDeg, 1e-12);
  EXPECT_LT(nod.forward_V.z(), 0.0);  // down
  EXPECT_NEAR(nod.yaw_rad, 0.0, 1e-12);
  EXPECT_NEAR(nod.roll_rad, 0.0, 1e-12);
  const VirtualHuman::HeadAngles turn = angles({{"vc7", {0, 0, 30}}, {"skullbase", {0, 10, 0}}});
  EXPECT_NEAR(turn.yaw_rad, 30 * kDeg, 1e-12);
  EXPECT_GT(turn.forward_V.y(), 0.0);  // left
  EXPECT_NEAR(turn.pitch_rad, 10 * kDeg, 1e-12);
  EXPECT_NEAR(turn.roll_rad, 0.0, 1e-12);
  const VirtualHuman::HeadAngles roll = angles({{"vc1", {15, 0, 0}}});
  EXPECT_NEAR(roll.roll_rad, 15 * kDeg, 1e-12);
  EXPECT_NEAR(roll.yaw_rad, 0.0, 1e-12);
  EXPECT_NEAR(roll.pitch_rad, 0.0, 1e-12);
}

TEST(VirtualHuman, AHeadSectionMustDescribeANeckOnTheBody) {
  const std::string base = R"({"euler": "xyz", "joints": [
      {"name": "s", "parent": "", "offset_m": [0, 0, 1], "zero_rpy_deg": [0, 0, 0], "dof": 3},
      {"name": "e", "parent": "s", "offset_m": [0, 0, 0.3], "zero_rpy_deg": [0, 0, 0], "dof": 3},
      {"name": "w", "parent": "e", "offset_m": [0, 0, 0.3], "zero_rpy_deg": [0, 0, 0], "dof": 3},
      {"name": "n", "parent": "", "offset_m": [0, 0, 1.4], "zero_rpy_deg": [0, 0, 0], "dof": 3},
      {"name": "k", "parent": "n", "offset_m": [0, 0, 0.1], "zero_rpy_deg": [0, 0, ZYAW], "dof": 3}],
    "arms": {"left": {"shoulder": "s", "elbow": "e", "wrist": "w", "finger_J": [0, 0, 1],
                      "palm_normal_J": [0, 1, 0]},
             "right": {"shoulder": "s", "elbow": "e", "wrist": "w", "finger_J": [0, 0, 1],
                       "palm_normal_J": [0, 1, 0]}},
    "head": {"base": "BASE", "skull": "k", "forward_J": [1, 0, 0], "up_J": [0, 0, 1]}})";
  auto with = [&](const std::string& yaw, const std::string& b) {
    std::string t = base;
    t.replace(t.find("ZYAW"), 4, yaw);
    t.replace(t.find("BASE"), 4, b);
    return t;
  };
  const VirtualHuman ok = VirtualHuman::fromJson(with("0", "n"), "vh.json");
  ASSERT_TRUE(ok.hasHead());
  EXPECT_EQ(ok.head().neck.size(), 2u);
  for (const auto& [yaw, b, what] : {std::tuple{"0", "s", "descend"}, std::tuple{"0", "k", "hang"},
                                     std::tuple{"90", "n", "forward"}}) {
    try {
      (void)VirtualHuman::fromJson(with(yaw, b), "vh.json");
      ADD_FAILURE() << what;
    } catch (const MotorError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("vh.json:"), std::string::npos) << e.what();
    }
  }
}

// The head joints that look along a direction: on the reference pan/tilt head, its yaw and
// pitch, and the inverse of the gaze point a pose looks at.
TEST(Keyframes, HeadJointsAlongAGazeDirectionInvertTheHeadsGaze) {
  const MotorPlanner& mp = robot().planner;
  model::HeadData hd;
  model::forwardKinematics(robot().model.head(), model::HeadJoints::Zero(), hd);
  const Eigen::Vector3d tip = hd.X_WT.translation();
  for (double pan = -1.2; pan <= 1.2; pan += 0.3)
    for (double tilt = -0.5; tilt <= 0.75; tilt += 0.25) {
      const model::HeadJoints q(pan, tilt);
      const Eigen::Vector3d p = mp.gazePointOf(q);
      EXPECT_NEAR((p - tip).norm(), 1.0, 1e-12);
      const model::HeadJoints back = mp.headJointsAlong(p - tip);
      EXPECT_LT((back - q).norm(), 1e-9) << pan << " " << tilt;
      const Eigen::Vector3d d(std::cos(pan) * std::cos(tilt), std::sin(pan) * std::cos(tilt),
                              -std::sin(tilt));
      EXPECT_LT((mp.headJointsAlong(d) - q).norm(), 1e-9) << pan << " " << tilt;
    }
}

KeyframeAnimation nodKeys(double spacing_s, double down_deg) {
  KeyframeAnimation k;
  k.frames = {{2.0, {{"skullbase", {0, 0, 0}}}},
              {2.0 + spacing_s, {{"skullbase", {0, down_deg, 0}}}},
              {2.0 + 2 * spacing_s, {{"skullbase", {0, -4, 0}}}},
              {2.0 + 3 * spacing_s, {{"skullbase", {0, 0, 0}}}}};
  return k;
}

bool anyWarning(const MotorPlan& p, const std::string& part) {
  for (const auto& w : p.report().warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

// A head-only animation plays on the head's gaze channel (no arm), through gaze points whose
// head pose is each key's; keys closer than the head can follow are warnings, as is a gaze
// the keys replace.
TEST(Keyframes, AHeadOnlyAnimationPlaysOnTheGazeChannel) {
  const MotorPlanner& mp = robot().planner;
  GestureSpec g;
  g.id = "nod";
  g.timing.stroke_start_s = 2.0;
  g.keyframes = nodKeys(0.35, 12);
  const MotorPlan plan = mp.plan({{g}});
  EXPECT_TRUE(plan.arm(model::Side::kLeft).empty());
  EXPECT_TRUE(plan.arm(model::Side::kRight).empty());
  ASSERT_EQ(plan.headKeys().size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const HeadKey& key = plan.headKeys()[k];
    EXPECT_NEAR(key.t_s, g.keyframes->frames[k].time_s, 1e-12);
    const Eigen::Vector3d p = plan.head().point(key.t_s, Channel::kGaze).p;
    EXPECT_LT((p - key.p_WG).norm(), 1e-12) << k;
    EXPECT_LT((mp.headJointsAlong(p - plan.gazeOrigin_W()) - key.q).norm(), 1e-9) << k;
  }
  EXPECT_NEAR(plan.headKeys()[1].q[1], 12 * kDeg, 1e-9);
  EXPECT_TRUE(plan.report().warnings.empty()) << plan.report().warnings.front();
  EXPECT_TRUE(plan.head().active(1.9));
  EXPECT_FALSE(plan.head().active(plan.endTime() + 0.01));

  // Twice as fast: four times the acceleration the head's joints allow.
  g.keyframes = nodKeys(0.175, 12);
  EXPECT_TRUE(anyWarning(mp.plan({{g}}), "beyond its limit"));
  // A gaze beside the keys: the keys win the head.
  g.keyframes = nodKeys(0.35, 12);
  g.gaze = GazeTarget{};
  const MotorPlan both = mp.plan({{g}});
  EXPECT_TRUE(anyWarning(both, "replace its gaze"));
  EXPECT_NEAR(both.headKeys()[1].q[1], 12 * kDeg, 1e-9);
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

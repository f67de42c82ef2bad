// The reference body uniformly scaled by s (tests/fixtures/bodies, written by make_scaled.py):
// the model loads through the hardware file and every length came out s times the reference's
// (rest-pose wrists, joint frames, capsules, reach), efforts x s^4, damping x s^5, friction x s^4,
// every angle and angular limit and the whole hardware file unchanged but for the robot's name.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <random>
#include <string>

#include "shared/config/hardware_config.hpp"
#include "shared/ik/tracking_config.hpp"
#include "shared/model/kinematics.hpp"
#include "shared/model/robot_model.hpp"

#ifndef COVERBAL_FIXTURES_DIR
#error "COVERBAL_FIXTURES_DIR must be defined by the build"
#endif

namespace coverbal::model {
namespace {

struct ScaledBody {
  double s;
  const char* tag;  // folder scaled_<tag>, robot coverbal_upper_body_s<tag>
};

// For test names and messages (gtest would print the bytes, pointer included).
void PrintTo(const ScaledBody& b, std::ostream* os) {
  *os << "s = " << b.s;
}

std::string bodyPath(const ScaledBody& b, const char* ext) {
  return std::string(COVERBAL_FIXTURES_DIR) + "/bodies/scaled_" + b.tag + "/coverbal_upper_body_s" +
         b.tag + ext;
}

// |a - b| <= tol * |b| (for b = 0: |a| <= tol).
::testing::AssertionResult relNear(double a, double b, double tol) {
  if (std::abs(a - b) <= tol * std::max(std::abs(b), 1e-300) || (b == 0.0 && a == 0.0))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (relative " << tol << ")";
}

::testing::AssertionResult scaledNear(const Eigen::Vector3d& scaled, const Eigen::Vector3d& ref,
                                      double s, double tol) {
  const double err = (scaled - s * ref).norm();
  if (err <= tol * std::max(s * ref.norm(), 1e-12)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << scaled.transpose() << " vs s * " << ref.transpose() << " = " << (s * ref).transpose()
         << " (error " << err << " m)";
}

class ScaledBodyModel : public ::testing::TestWithParam<ScaledBody> {
 protected:
  ScaledBodyModel()
      : ref_hw_(config::loadHardwareConfig(config::referenceHardwarePath())),
        ref_(config::loadRobot(config::referenceUrdfPath(), ref_hw_)),
        hw_(config::loadHardwareConfig(bodyPath(GetParam(), ".hardware.json"))),
        model_(config::loadRobot(bodyPath(GetParam(), ".urdf"), hw_)) {}

  // The tip (wrist) frame of arm `side` in W for the joint vector q (joints() order).
  Eigen::Isometry3d wrist(const RobotModel& m, Side side, const std::vector<double>& q) const {
    const ArmChain& c = m.arm(side);
    ArmJoints qa;
    for (int i = 0; i < kArmDof; ++i) qa[i] = q[static_cast<std::size_t>(c.joint_index[i])];
    ArmData d;
    forwardKinematics(c, qa, d);
    return d.X_WT;
  }

  config::HardwareConfig ref_hw_;
  RobotModel ref_;
  config::HardwareConfig hw_;
  RobotModel model_;
};

TEST_P(ScaledBodyModel, LoadsUnderItsOwnName) {
  const std::string name = std::string("coverbal_upper_body_s") + GetParam().tag;
  EXPECT_EQ(model_.name(), name);
  EXPECT_EQ(hw_.robot, name);
  ASSERT_EQ(model_.numJoints(), ref_.numJoints());
  for (int j = 0; j < ref_.numJoints(); ++j)
    EXPECT_EQ(model_.joints()[static_cast<std::size_t>(j)].name,
              ref_.joints()[static_cast<std::size_t>(j)].name);
}

TEST_P(ScaledBodyModel, RestPoseWristsAreSTimesTheReferences) {
  const double s = GetParam().s;
  const std::vector<double> q_ref = config::restPose(ref_, ref_hw_);
  const std::vector<double> q = config::restPose(model_, hw_);
  ASSERT_EQ(q, q_ref);  // the rest pose is angles: unchanged
  for (Side side : {Side::kLeft, Side::kRight}) {
    const Eigen::Isometry3d X = wrist(model_, side, q), X_ref = wrist(ref_, side, q_ref);
    EXPECT_TRUE(scaledNear(X.translation(), X_ref.translation(), s, 1e-9))
        << (side == Side::kLeft ? "left" : "right") << " wrist";
    EXPECT_TRUE(X.linear().isApprox(X_ref.linear(), 1e-12));  // orientation is not a length
  }
}

// Not only at rest: every joint frame is scaled, so any pose's wrists are.
TEST_P(ScaledBodyModel, AnyPosesWristsAreSTimesTheReferences) {
  const double s = GetParam().s;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q(ref_.joints().size());
    for (std::size_t j = 0; j < q.size(); ++j) {
      const JointLimits& l = ref_.joints()[j].limits;
      q[j] = std::uniform_real_distribution<double>(l.lower_rad, l.upper_rad)(rng);
    }
    for (Side side : {Side::kLeft, Side::kRight})
      EXPECT_TRUE(scaledNear(wrist(model_, side, q).translation(),
                             wrist(ref_, side, q).translation(), s, 1e-9))
          << "trial " << trial;
  }
  for (Side side : {Side::kLeft, Side::kRight})
    EXPECT_TRUE(relNear(model_.armReach(side), s * ref_.armReach(side), 1e-9));
}

TEST_P(ScaledBodyModel, LimitsScaleAsTorquesAndAnglesDoNot) {
  const double s = GetParam().s;
  for (std::size_t j = 0; j < ref_.joints().size(); ++j) {
    const JointLimits& l = model_.joints()[j].limits;
    const JointLimits& r = ref_.joints()[j].limits;
    SCOPED_TRACE(ref_.joints()[j].name);
    EXPECT_EQ(l.lower_rad, r.lower_rad);
    EXPECT_EQ(l.upper_rad, r.upper_rad);
    EXPECT_EQ(l.velocity_rad_s, r.velocity_rad_s);
    EXPECT_EQ(l.acceleration_rad_s2, r.acceleration_rad_s2);
    EXPECT_TRUE(relNear(l.effort_Nm, std::pow(s, 4) * r.effort_Nm, 1e-12));
    EXPECT_TRUE(relNear(l.friction_Nm, std::pow(s, 4) * r.friction_Nm, 1e-12));
    EXPECT_TRUE(relNear(l.damping_Nms_rad, std::pow(s, 5) * r.damping_Nms_rad, 1e-12));
  }
}

TEST_P(ScaledBodyModel, CapsulesAreSTimesTheReferences) {
  const double s = GetParam().s;
  ASSERT_EQ(model_.capsules().size(), ref_.capsules().size());
  ASSERT_FALSE(ref_.capsules().empty());
  for (std::size_t i = 0; i < ref_.capsules().size(); ++i) {
    const Capsule& c = model_.capsules()[i];
    const Capsule& r = ref_.capsules()[i];
    SCOPED_TRACE(r.link);
    EXPECT_EQ(c.link, r.link);
    EXPECT_EQ(c.chain, r.chain);
    EXPECT_EQ(c.segment, r.segment);
    EXPECT_TRUE(relNear(c.radius_m, s * r.radius_m, 1e-12));
    EXPECT_TRUE((c.p_FA - s * r.p_FA).norm() <= 1e-12 * std::max(1.0, r.p_FA.norm()));
    EXPECT_TRUE((c.p_FB - s * r.p_FB).norm() <= 1e-12 * std::max(1.0, r.p_FB.norm()));
  }
}

// The IK keeps the links apart in proportion to the body: its self-collision clearance and
// influence distance are s times the reference body's (2 cm and 8 cm there, for its 4 cm hand
// capsules), so a small body's hands may come as close, relatively, as the reference's. As
// given when told not to scale.
TEST_P(ScaledBodyModel, IkCollisionDistancesScaleWithTheBody) {
  const double s = GetParam().s;
  const ik::IkSolver ref(ref_, ik::trackingIkConfig());
  const ik::IkSolver scaled(model_, ik::trackingIkConfig());
  EXPECT_DOUBLE_EQ(ref.config().collision_clearance_m,
                   ik::trackingIkConfig().collision_clearance_m);
  EXPECT_NEAR(scaled.config().collision_clearance_m, s * ref.config().collision_clearance_m, 1e-12);
  EXPECT_NEAR(scaled.config().collision_influence_m, s * ref.config().collision_influence_m, 1e-12);
  ik::IkConfig fixed = ik::trackingIkConfig();
  fixed.collision_reference_radius_m = 0.0;
  EXPECT_EQ(ik::IkSolver(model_, fixed).config().collision_clearance_m,
            fixed.collision_clearance_m);
}

TEST_P(ScaledBodyModel, HardwareFileIsTheReferencesButForTheName) {
  EXPECT_EQ(hw_.control_rate_hz, ref_hw_.control_rate_hz);
  EXPECT_EQ(hw_.rest_pose_rad, ref_hw_.rest_pose_rad);
  EXPECT_EQ(hw_.hand_presets.open_rad, ref_hw_.hand_presets.open_rad);
  EXPECT_EQ(hw_.hand_presets.pointing_rad, ref_hw_.hand_presets.pointing_rad);
  EXPECT_EQ(hw_.hand_presets.closed_rad, ref_hw_.hand_presets.closed_rad);
  EXPECT_EQ(hw_.default_acceleration_rad_s2, ref_hw_.default_acceleration_rad_s2);
  EXPECT_EQ(hw_.acceleration_rad_s2, ref_hw_.acceleration_rad_s2);
  EXPECT_EQ(hw_.chains.left_arm.tip, ref_hw_.chains.left_arm.tip);
  EXPECT_EQ(hw_.chains.right_arm.hand_joint, ref_hw_.chains.right_arm.hand_joint);
  EXPECT_EQ(hw_.chains.head.tip, ref_hw_.chains.head.tip);
  EXPECT_EQ(hw_.heartbeat_producer_ms, ref_hw_.heartbeat_producer_ms);
  EXPECT_EQ(hw_.heartbeat_consumer_timeout_ms, ref_hw_.heartbeat_consumer_timeout_ms);
  EXPECT_EQ(hw_.master_node_id, ref_hw_.master_node_id);
  ASSERT_EQ(hw_.buses.size(), ref_hw_.buses.size());
  for (std::size_t b = 0; b < hw_.buses.size(); ++b) {
    const config::BusConfig& x = hw_.buses[b];
    const config::BusConfig& r = ref_hw_.buses[b];
    EXPECT_EQ(x.name, r.name);
    EXPECT_EQ(x.bitrate_bit_s, r.bitrate_bit_s);
    EXPECT_EQ(x.sync_rate_hz, r.sync_rate_hz);
    EXPECT_EQ(x.sync_cob_id, r.sync_cob_id);
    ASSERT_EQ(x.nodes.size(), r.nodes.size());
    for (std::size_t n = 0; n < x.nodes.size(); ++n) {
      EXPECT_EQ(x.nodes[n].joint, r.nodes[n].joint);
      EXPECT_EQ(x.nodes[n].node_id, r.nodes[n].node_id);
      EXPECT_EQ(x.nodes[n].counts_per_rad, r.nodes[n].counts_per_rad);
      EXPECT_EQ(x.nodes[n].sign, r.nodes[n].sign);
      EXPECT_EQ(x.nodes[n].offset_counts, r.nodes[n].offset_counts);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bodies, ScaledBodyModel,
                         ::testing::Values(ScaledBody{0.3, "0_3"}, ScaledBody{1.5, "1_5"}),
                         [](const ::testing::TestParamInfo<ScaledBody>& p) {
                           return std::string("S") + p.param.tag;
                         });

}  // namespace
}  // namespace coverbal::model

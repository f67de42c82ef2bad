#include "sim/plant/plant.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "shared/config/hardware_config.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::sim {
namespace {

using model::Side;

class PlantTest : public ::testing::Test {
 protected:
  PlantTest()
      : hw_(config::loadHardwareConfig(config::referenceHardwarePath())),
        model_(config::loadRobot(config::referenceUrdfPath(), hw_)),
        plant_(model_, config::referenceUrdfPath(), SimConfig{}) {}

  std::vector<double> randomConfiguration(std::mt19937_64& rng) const {
    std::vector<double> q;
    for (const auto& j : model_.joints())
      q.push_back(
          std::uniform_real_distribution<double>(j.limits.lower_rad, j.limits.upper_rad)(rng));
    return q;
  }

  config::HardwareConfig hw_;
  model::RobotModel model_;
  Plant plant_;
};

template <int N>
void expectChainMatches(const Plant& plant, const model::KinematicChain<N>& chain,
                        const std::vector<double>& q) {
  model::JointVector<N> qc;
  for (int i = 0; i < N; ++i) qc[i] = q[static_cast<std::size_t>(chain.joint_index[i])];
  model::ChainData<N> data;
  model::forwardKinematics(chain, qc, data);
  for (int i = 0; i < N; ++i) {
    const Eigen::Isometry3d X = plant.linkPoseAt(q.data(), chain.child_links[i]);
    EXPECT_LE((X.translation() - data.X_WJ[i].translation()).norm(), 1e-9) << chain.child_links[i];
    EXPECT_LE((X.linear() - data.X_WJ[i].linear()).norm(), 1e-9) << chain.child_links[i];
  }
  const Eigen::Isometry3d X_WT = plant.linkPoseAt(q.data(), chain.tip_link);
  EXPECT_LE((X_WT.translation() - data.X_WT.translation()).norm(), 1e-9) << chain.tip_link;
  EXPECT_LE((X_WT.linear() - data.X_WT.linear()).norm(), 1e-9) << chain.tip_link;
}

TEST_F(PlantTest, ForwardKinematicsMatchesTheModelAtRandomConfigurations) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<double> q = randomConfiguration(rng);
    expectChainMatches(plant_, model_.arm(Side::kLeft), q);
    expectChainMatches(plant_, model_.arm(Side::kRight), q);
    expectChainMatches(plant_, model_.head(), q);
  }
}

TEST_F(PlantTest, MassMatrixFollowsTheUrdfMassProperties) {
  std::vector<double> q(static_cast<std::size_t>(model_.numJoints()), 0.0), M(q.size());
  plant_.massMatrixDiagonal(q.data(), M.data());
  // Wrist pronation (z along the forearm): the hand's and fingers' own izz, COMs on the axis.
  EXPECT_NEAR(M[static_cast<std::size_t>(model_.jointIndex("l_wrist"))], 0.0004 + 5e-05, 1e-12);
  // Shoulder pitch at q = 0 (arm hanging straight down): every link's iyy about its COM plus
  // m d^2 to the shoulder axis (parallel-axis theorem).
  const double expected = 0.0003 + 0.0003 +                   // shoulder links, COM on the axis
                          0.0107375 + 1.5 * 0.14 * 0.14 +     // upper arm
                          0.00571458 + 1.0 * 0.405 * 0.405 +  // forearm
                          0.000616667 + 0.5 * 0.59 * 0.59 +   // hand
                          0.0001 + 0.1 * 0.63 * 0.63;         // fingers
  EXPECT_NEAR(M[static_cast<std::size_t>(model_.jointIndex("l_shoulder_pitch"))], expected, 1e-12);
  // The drives are tuned for the worst case over the joint space, never less than at q = 0.
  for (int j = 0; j < model_.numJoints(); ++j)
    EXPECT_GE(plant_.effectiveInertia(j), M[static_cast<std::size_t>(j)]);
}

TEST_F(PlantTest, GravityPullsARaisedArmDown) {
  std::vector<double> q(static_cast<std::size_t>(model_.numJoints()), 0.0);
  const int pitch = model_.jointIndex("r_shoulder_pitch");
  q[static_cast<std::size_t>(pitch)] = -1.5;  // arm raised forward (about +y: -pitch lifts it)
  plant_.reset(q.data());
  const std::vector<double> tau(q.size(), 0.0);
  for (int k = 0; k < 20; ++k) plant_.step(tau.data());
  EXPECT_GT(plant_.velocity_rad_s(pitch), 0.1);  // falls back toward hanging (q -> 0)
  EXPECT_DOUBLE_EQ(plant_.time_s(), 20 * plant_.stepSize_s());
}

TEST_F(PlantTest, FullEffortPastTheLimitNeverPassesTheEndStop) {
  // Drive every joint past its upper limit at full effort: the rigid stop never lets it pass.
  std::vector<double> q(static_cast<std::size_t>(model_.numJoints()), 0.0);
  plant_.reset(q.data());
  std::vector<double> tau;
  for (const auto& j : model_.joints()) tau.push_back(j.limits.effort_Nm);
  for (int k = 0; k < 4000; ++k) {
    plant_.step(tau.data());
    for (int j = 0; j < model_.numJoints(); ++j) {
      const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
      ASSERT_LE(plant_.position_rad(j), lim.upper_rad)
          << model_.joints()[static_cast<std::size_t>(j)].name;
      ASSERT_GE(plant_.position_rad(j), lim.lower_rad)
          << model_.joints()[static_cast<std::size_t>(j)].name;
    }
  }
}

TEST_F(PlantTest, SameTorquesGiveBitIdenticalStates) {
  Plant other(model_, config::referenceUrdfPath(), SimConfig{});
  std::vector<double> q(static_cast<std::size_t>(model_.numJoints()), 0.1);
  plant_.reset(q.data());
  other.reset(q.data());
  std::vector<double> tau(q.size());
  for (int k = 0; k < 500; ++k) {
    for (std::size_t j = 0; j < tau.size(); ++j)
      tau[j] = 0.5 * std::sin(0.01 * k + static_cast<double>(j));
    plant_.step(tau.data());
    other.step(tau.data());
  }
  for (int j = 0; j < model_.numJoints(); ++j) {
    EXPECT_EQ(plant_.position_rad(j), other.position_rad(j));
    EXPECT_EQ(plant_.velocity_rad_s(j), other.velocity_rad_s(j));
  }
}

// The plant's fixed-step RK3 (the default integrator) is third order: halving the step cuts the
// error about eightfold, and at the default 2 kHz the state after a 0.3 s free swing of the
// whole body (gravity, joint damping; no friction or stops, so the dynamics are smooth) is within
// 1e-7 rad of a 16 times finer integration (measured: ~1e-9 rad).
TEST_F(PlantTest, FixedStepRk3ConvergesAtThirdOrder) {
  // Mid-range (far from every stop) but for the raised arms.
  std::vector<double> q0;
  for (const auto& j : model_.joints())
    q0.push_back(0.5 * (j.limits.lower_rad + j.limits.upper_rad));
  for (const char* name : {"r_shoulder_pitch", "l_shoulder_pitch"})
    q0[static_cast<std::size_t>(model_.jointIndex(name))] = -1.2;  // raised forward
  auto swing = [&](double rate_hz) {
    SimConfig c;
    c.servo_rate_hz = rate_hz;
    c.use_friction = false;
    Plant p(model_, config::referenceUrdfPath(), c);
    p.reset(q0.data());
    const std::vector<double> tau(q0.size(), 0.0);
    const auto steps = static_cast<int>(std::lround(0.3 * rate_hz));
    for (int k = 0; k < steps; ++k) EXPECT_EQ(p.step(tau.data()), 0);
    std::vector<double> q(q0.size());
    p.positions(q.data());
    return q;
  };
  const std::vector<double> ref = swing(32000.0), a = swing(2000.0), b = swing(4000.0);
  auto maxError = [&](const std::vector<double>& q) {
    double e = 0.0;
    for (std::size_t j = 0; j < q.size(); ++j) e = std::max(e, std::abs(q[j] - ref[j]));
    return e;
  };
  const double ea = maxError(a), eb = maxError(b);
  RecordProperty("error_2kHz_rad", std::to_string(ea));
  EXPECT_LT(ea, 1e-7);
  EXPECT_GT(ea, 0.0);
  EXPECT_GT(ea / eb, 5.0) << ea << " vs " << eb;
  EXPECT_LT(ea / eb, 12.0) << ea << " vs " << eb;
  // It did swing: the raised arm fell by tenths of a radian.
  EXPECT_GT(ref[static_cast<std::size_t>(model_.jointIndex("r_shoulder_pitch"))] + 1.2, 0.1);
}

TEST(PlantErrors, UnknownLinkIsReported) {
  const auto hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const auto model = config::loadRobot(config::referenceUrdfPath(), hw);
  Plant plant(model, config::referenceUrdfPath(), SimConfig{});
  EXPECT_THROW(plant.linkPose("no_such_link"), PlantError);
  EXPECT_THROW(Plant(model, "/nonexistent.urdf", SimConfig{}), PlantError);
}

}  // namespace
}  // namespace coverbal::sim

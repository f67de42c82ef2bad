#include "shared/limits/joint_limiter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "shared/config/hardware_config.hpp"

namespace coverbal::limits {
namespace {

const model::RobotModel& robot() {
  static const model::RobotModel m = [] {
    const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
    return config::loadRobot(config::referenceUrdfPath(), hw);
  }();
  return m;
}

// Checks one tick against the URDF limits (not only the margin-shrunk ones).
struct Checker {
  const model::RobotModel& m;
  double dt;
  int violations = 0;
  void check(const LimiterState& prev, const LimiterState& next) {
    for (int i = 0; i < m.numJoints(); ++i) {
      const auto& l = m.joints()[static_cast<std::size_t>(i)].limits;
      const std::size_t k = static_cast<std::size_t>(i);
      const double v = (next.q_rad[k] - prev.q_rad[k]) / dt;
      const double acc = (v - prev.v_rad_s[k]) / dt;
      if (!(next.q_rad[k] >= l.lower_rad && next.q_rad[k] <= l.upper_rad)) ++violations;
      if (!(std::abs(v) <= l.velocity_rad_s * (1 + 1e-9))) ++violations;
      if (!(std::abs(acc) <= l.acceleration_rad_s2 * (1 + 1e-6))) ++violations;
    }
  }
};

TEST(JointLimiter, HostileTargetsNeverViolateAnyLimit) {
  const JointLimiter lim(robot(), 0.02);
  const double dt = 1e-3;
  LimiterState s;
  std::vector<double> q0(static_cast<std::size_t>(robot().numJoints()), 0.0);
  lim.reset(q0.data(), s);
  Checker chk{robot(), dt};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::uniform_int_distribution<int> kind(0, 9);
  std::vector<double> t(q0.size());
  for (int tick = 0; tick < 100000; ++tick) {
    if (tick % 37 == 0)
      for (double& x : t) {
        switch (kind(rng)) {
          case 0:
            x = std::numeric_limits<double>::quiet_NaN();
            break;
          case 1:
            x = std::numeric_limits<double>::infinity();
            break;
          case 2:
            x = -1e300;
            break;
          default:
            x = u(rng);
            break;
        }
      }
    const LimiterState prev = s;
    lim.step(t.data(), dt, s, tick % 5000 < 500 ? 0.3 : 0.0,
             tick % 3 == 0 ? JointLimiter::kApproachAll : 0x0F0Fu);
    chk.check(prev, s);
  }
  EXPECT_EQ(chk.violations, 0);
}

TEST(JointLimiter, ApproachReachesStaticTargetWithoutOvershoot) {
  const JointLimiter lim(robot(), 0.02);
  const double dt = 1e-3;
  LimiterState s;
  std::vector<double> q0(static_cast<std::size_t>(robot().numJoints()), 0.0);
  lim.reset(q0.data(), s);
  std::vector<double> t(q0.size(), 0.3);
  t[0] = -0.5;
  double max_over = 0.0;
  for (int k = 0; k < 5000; ++k) {
    lim.step(t.data(), dt, s, 0.0, JointLimiter::kApproachAll);
    max_over = std::max(max_over, -0.5 - s.q_rad[0]);
  }
  EXPECT_LE(max_over, 1e-12);
  EXPECT_NEAR(s.q_rad[0], -0.5, 1e-9);
  EXPECT_TRUE(JointLimiter::stopped(s));
}

TEST(JointLimiter, BrakeStopsWithinAccelerationLimit) {
  const JointLimiter lim(robot(), 0.02);
  const double dt = 1e-3;
  LimiterState s;
  std::vector<double> q0(static_cast<std::size_t>(robot().numJoints()), 0.0);
  lim.reset(q0.data(), s);
  std::vector<double> t(q0.size(), -0.3);
  for (int k = 0; k < 300; ++k) lim.step(t.data(), dt, s);
  EXPECT_FALSE(JointLimiter::stopped(s));
  Checker chk{robot(), dt};
  int k = 0;
  for (; k < 2000 && !JointLimiter::stopped(s); ++k) {
    const LimiterState prev = s;
    lim.brake(dt, s);
    chk.check(prev, s);
  }
  EXPECT_TRUE(JointLimiter::stopped(s));
  EXPECT_EQ(chk.violations, 0);
  // From at most 2 rad/s at 8 rad/s^2: 0.25 s.
  EXPECT_LE(k, 260);
}

TEST(JointLimiter, StartOutsideLimitsOnlyMovesInward) {
  const JointLimiter lim(robot(), 0.02);
  LimiterState s;
  std::vector<double> q0(static_cast<std::size_t>(robot().numJoints()), 0.0);
  q0[3] = 0.06;  // l_elbow upper limit 0.05, margin-bound 0.03
  lim.reset(q0.data(), s);
  std::vector<double> t(q0.size(), std::numeric_limits<double>::quiet_NaN());
  t[3] = 1.0;
  for (int k = 0; k < 100; ++k) {
    const double before = s.q_rad[3];
    lim.step(t.data(), 1e-3, s);
    EXPECT_LE(s.q_rad[3], before + 1e-15);
  }
}

TEST(JointLimiter, RejectsBadConfiguration) {
  EXPECT_THROW(JointLimiter(robot(), 5.0), std::invalid_argument);
  EXPECT_THROW(JointLimiter(robot(), -1.0), std::invalid_argument);
  EXPECT_THROW(JointLimiter(robot(), 0.01, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace coverbal::limits

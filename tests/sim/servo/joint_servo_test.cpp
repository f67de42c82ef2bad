#include "sim/servo/joint_servo.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace coverbal::sim {
namespace {

ServoParams params() {
  ServoParams p;
  p.kp_Nm_rad = 100.0;
  p.kd_Nms_rad = 5.0;
  p.velocity_feedforward = 0.5;
  p.torque_limit_Nm = 10.0;
  p.counts_per_rad = 1000.0;
  p.lower_rad = -1.0;
  p.upper_rad = 1.0;
  p.velocity_filter_hz = 1e6;  // effectively unfiltered
  return p;
}

TEST(JointServo, EncoderQuantisesToWholeCounts) {
  JointServo s;
  s.configure(params(), 0.001, 0.002);
  s.reset(0.0);
  s.update(0.12345);
  EXPECT_EQ(s.encoderCounts(), 123);
  EXPECT_DOUBLE_EQ(s.measured_rad(), 0.123);
  s.update(-0.0004);
  EXPECT_EQ(s.encoderCounts(), 0);
}

TEST(JointServo, TargetIsInterpolatedOverTheSyncPeriodWithVelocityFeedForward) {
  JointServo s;
  s.configure(params(), 0.001, 0.002);
  s.reset(0.0);
  s.setTarget(0.001);
  const double tau1 = s.update(0.0);
  EXPECT_DOUBLE_EQ(s.setpoint_rad(), 0.0005);
  // Kp e + Kd (kff v_sp - v) = 100 * 0.0005 + 5 * (0.5 * 0.5 rad/s - 0).
  EXPECT_NEAR(tau1, 0.05 + 1.25, 1e-12);
  s.update(0.0);
  EXPECT_DOUBLE_EQ(s.setpoint_rad(), 0.001);
  s.update(0.0);
  EXPECT_DOUBLE_EQ(s.setpoint_rad(), 0.001);  // holds after the interpolation period
  EXPECT_NEAR(s.torque_Nm(), 100 * 0.001, 1e-12);
}

TEST(JointServo, TorqueSaturatesAtTheEffortLimit) {
  JointServo s;
  s.configure(params(), 0.001, 0.002);
  s.reset(0.0);
  s.setTarget(0.9);
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(s.update(0.0)), 10.0);
  EXPECT_DOUBLE_EQ(s.torque_Nm(), 10.0);
  s.setTarget(-0.9);
  for (int k = 0; k < 3; ++k) s.update(0.0);
  EXPECT_DOUBLE_EQ(s.torque_Nm(), -10.0);
}

// Integral action on a unit inertia under a constant load: the PD alone settles load / Kp off
// the target; with Ki the error goes to zero. Held saturated, the integral does not wind up.
TEST(JointServo, IntegralActionRemovesTheSteadyErrorOfAConstantLoadWithoutWindUp) {
  for (const double ki : {0.0, 300.0}) {
    ServoParams p = params();
    p.ki_Nm_rad_s = ki;
    p.kd_Nms_rad = 20.0;
    JointServo s;
    s.configure(p, 0.001, 0.001);
    s.reset(0.0);
    double q = 0.0, v = 0.0;
    const double load_Nm = -2.0, inertia = 1.0;
    for (int k = 0; k < 20000; ++k) {  // 20 s, semi-implicit Euler
      v += 0.001 * (s.update(q) + load_Nm) / inertia;
      q += 0.001 * v;
    }
    if (ki == 0.0)
      EXPECT_NEAR(q, load_Nm / p.kp_Nm_rad, 6e-3);  // -0.02 rad of sag (and encoder dither)
    else
      EXPECT_NEAR(q, 0.0, 2e-3);  // within a couple of encoder counts
  }
  // Saturated: a far target against a blocked joint for 5 s; the integral stays bounded, so
  // once the target returns to where the joint is the torque falls off at once.
  ServoParams p = params();
  p.ki_Nm_rad_s = 300.0;
  JointServo s;
  s.configure(p, 0.001, 0.001);
  s.reset(0.0);
  s.setTarget(0.9);
  for (int k = 0; k < 5000; ++k) s.update(0.0);
  EXPECT_DOUBLE_EQ(s.torque_Nm(), 10.0);
  s.setTarget(0.0);
  s.update(0.0);  // the interpolation step (its feed-forward saturates)
  // The integral is at most what it collected before saturating: far below the limit.
  EXPECT_LT(std::abs(s.update(0.0)), 2.0);
}

TEST(JointServo, TargetsBeyondTheSoftwareLimitsAreClamped) {
  JointServo s;
  s.configure(params(), 0.001, 0.002);
  s.reset(0.0);
  s.setTarget(5.0);
  EXPECT_DOUBLE_EQ(s.target_rad(), 1.0);
  s.setTarget(std::nan(""));
  EXPECT_DOUBLE_EQ(s.target_rad(), 1.0);  // non-finite targets are ignored
}

TEST(JointServo, QuickStopHoldsWhereTheJointIsAndIgnoresTargets) {
  JointServo s;
  s.configure(params(), 0.001, 0.002);
  s.reset(0.0);
  s.update(0.3);
  s.quickStop();
  EXPECT_EQ(s.mode(), ServoMode::kQuickStop);
  s.setTarget(-0.5);
  s.update(0.3);
  EXPECT_DOUBLE_EQ(s.setpoint_rad(), 0.3);
  s.enable();
  EXPECT_EQ(s.mode(), ServoMode::kTracking);
  s.fault();
  EXPECT_EQ(s.mode(), ServoMode::kFault);
  EXPECT_DOUBLE_EQ(s.setpoint_rad(), 0.3);
}

}  // namespace
}  // namespace coverbal::sim

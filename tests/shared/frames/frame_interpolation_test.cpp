#include "shared/frames/frame_interpolation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace coverbal::frames {
namespace {

TaskFrame frameAt(std::int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                  HandShape hand = HandShape::kOpen) {
  TaskFrame f;
  f.plan_time_ns = t_ns;
  for (auto& a : f.arm) {
    a.active = true;
    a.p_WH = p;
    a.R_WH = q;
    a.hand = hand;
  }
  f.gaze_active = true;
  f.p_WG = p;
  return f;
}

TEST(FrameInterpolation, PassesThroughFramesAndReproducesQuadratics) {
  // p(t) = c + b t + a t²: the three-point tangents are exact, so the Hermite interpolation is
  // exact.
  auto p = [](double t) {
    return Eigen::Vector3d(0.1 + 0.3 * t - 0.7 * t * t, -0.2 * t, 0.4 + t * t);
  };
  const std::int64_t ts[4] = {0, 50'000'000, 120'000'000, 170'000'000};
  TaskFrame f[4];
  for (int i = 0; i < 4; ++i)
    f[i] = frameAt(ts[i], p(ts[i] * 1e-9), Eigen::Quaterniond::Identity());
  TaskFrame out;
  for (std::int64_t t = ts[1]; t <= ts[2]; t += 5'000'000) {
    interpolateFrames(&f[0], f[1], f[2], &f[3], t, out);
    EXPECT_LT((out.arm[0].p_WH - p(t * 1e-9)).norm(), 1e-12) << t;
    EXPECT_LT((out.p_WG - p(t * 1e-9)).norm(), 1e-12) << t;
  }
  interpolateFrames(&f[0], f[1], f[2], &f[3], ts[1], out);
  EXPECT_EQ(out.arm[1].p_WH, f[1].arm[1].p_WH);
}

TEST(FrameInterpolation, MissingNeighbourGivesZeroTangentAndNoOvershoot) {
  const TaskFrame a = frameAt(0, Eigen::Vector3d(0, 0, 0), Eigen::Quaterniond::Identity());
  const TaskFrame b =
      frameAt(100'000'000, Eigen::Vector3d(1, 0, 0), Eigen::Quaterniond::Identity());
  TaskFrame out;
  for (std::int64_t t = 0; t <= 100'000'000; t += 1'000'000) {
    interpolateFrames(nullptr, a, b, nullptr, t, out);
    EXPECT_GE(out.arm[0].p_WH.x(), 0.0);
    EXPECT_LE(out.arm[0].p_WH.x(), 1.0);
  }
  interpolateFrames(nullptr, a, b, nullptr, 50'000'000, out);
  EXPECT_NEAR(out.arm[0].p_WH.x(), 0.5, 1e-12);
}

TEST(FrameInterpolation, SlerpsOrientationAndSwitchesDiscreteFieldsAtTheNextFrame) {
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  const TaskFrame a = frameAt(0, Eigen::Vector3d::Zero(), q0, HandShape::kOpen);
  const TaskFrame b = frameAt(200'000'000, Eigen::Vector3d::Zero(), q1, HandShape::kPointing);
  TaskFrame out;
  interpolateFrames(nullptr, a, b, nullptr, 50'000'000, out);
  EXPECT_NEAR(out.arm[0].R_WH.angularDistance(q0), 0.25, 1e-12);
  EXPECT_EQ(out.arm[0].hand, HandShape::kOpen);
  interpolateFrames(nullptr, a, b, nullptr, 199'999'999, out);
  EXPECT_EQ(out.arm[0].hand, HandShape::kOpen);
  interpolateFrames(nullptr, a, b, nullptr, 200'000'000, out);
  EXPECT_EQ(out.arm[0].hand, HandShape::kPointing);
  EXPECT_NEAR(out.arm[0].R_WH.angularDistance(q1), 0.0, 1e-12);
}

TEST(FrameInterpolation, InactiveArmIsNotInterpolated) {
  TaskFrame a = frameAt(0, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  TaskFrame b = frameAt(100'000'000, Eigen::Vector3d(1, 1, 1), Eigen::Quaterniond::Identity());
  a.arm[1].active = false;
  TaskFrame out;
  interpolateFrames(nullptr, a, b, nullptr, 50'000'000, out);
  EXPECT_FALSE(out.arm[1].active);
  EXPECT_EQ(out.arm[1].p_WH, a.arm[1].p_WH);
  EXPECT_TRUE(out.arm[0].active);
}

// The hoisted slerp (FrameSpan, the planner's orientation programs) is Eigen's slerp bit for bit,
// including the nearly-equal (linear) and opposite-hemisphere cases.
TEST(FrameInterpolation, SlerpArcIsSlerpOrientationBitForBit) {
  const Eigen::Quaterniond qa =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized()));
  const Eigen::Quaterniond others[] = {
      Eigen::Quaterniond(Eigen::AngleAxisd(-1.9, Eigen::Vector3d(0.3, -1, 2).normalized())),
      Eigen::Quaterniond(-qa.coeffs()),  // the same rotation, other hemisphere
      qa,
      (qa * Eigen::Quaterniond(Eigen::AngleAxisd(3e-9, Eigen::Vector3d::UnitZ()))).normalized()};
  for (const Eigen::Quaterniond& qb : others) {
    const SlerpArc arc(qa, qb);
    for (int k = -2; k <= 102; ++k) {
      const double u = k / 100.0;
      const Eigen::Quaterniond want = slerpOrientation(qa, qb, u), got = arc.at(u);
      for (int c = 0; c < 4; ++c) EXPECT_EQ(got.coeffs()[c], want.coeffs()[c]) << "u " << u;
    }
  }
}

}  // namespace
}  // namespace coverbal::frames

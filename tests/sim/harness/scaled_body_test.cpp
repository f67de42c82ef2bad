// The whole sim stack on the reference body scaled by 0.3 and 1.5 (tests/fixtures/bodies): the
// plant takes the scaled masses and inertias (mass-matrix diagonal x s^5), and the target's
// controller holds the rest pose through the CiA 402 drives with every joint inside its limits,
// close to rest and without a fault.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "sim/controllers/target_sim_controller.hpp"
#include "sim/harness/sim_harness.hpp"
#include "tests/sim/sim_trace_util.hpp"

#ifndef COVERBAL_FIXTURES_DIR
#error "COVERBAL_FIXTURES_DIR must be defined by the build"
#endif

namespace coverbal::sim {
namespace {

using namespace coverbal::sim::testing;

struct ScaledBody {
  double s;
  const char* tag;  // folder scaled_<tag>, robot coverbal_upper_body_s<tag>
};

void PrintTo(const ScaledBody& b, std::ostream* os) {
  *os << "s = " << b.s;
}

SimSetup scaledSetup(const ScaledBody& b) {
  SimSetup setup = referenceSetup(DriveBackend::kCia402);  // default sim config
  const std::string base = std::string(COVERBAL_FIXTURES_DIR) + "/bodies/scaled_" + b.tag +
                           "/coverbal_upper_body_s" + b.tag;
  setup.urdf_path = base + ".urdf";
  setup.hardware_path = base + ".hardware.json";
  return setup;
}

class ScaledBodySim : public ::testing::TestWithParam<ScaledBody> {};

TEST_P(ScaledBodySim, PlantInertiaIsSToTheFifthTimesTheReferences) {
  const double s = GetParam().s;
  SimHarness ref(referenceSetup()), scaled(scaledSetup(GetParam()));
  ASSERT_EQ(scaled.model().numJoints(), ref.model().numJoints());
  const auto n = static_cast<std::size_t>(ref.model().numJoints());
  std::vector<double> d_ref(n), d(n);
  ref.rig().plant().massMatrixDiagonal(ref.initialPose().data(), d_ref.data());
  scaled.rig().plant().massMatrixDiagonal(scaled.initialPose().data(), d.data());
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_NEAR(d[j], std::pow(s, 5) * d_ref[j], 1e-9 * std::pow(s, 5) * d_ref[j])
        << ref.model().joints()[j].name;
    const int k = static_cast<int>(j);
    EXPECT_NEAR(scaled.rig().plant().effectiveInertia(k),
                std::pow(s, 5) * ref.rig().plant().effectiveInertia(k),
                1e-9 * std::pow(s, 5) * ref.rig().plant().effectiveInertia(k))
        << ref.model().joints()[j].name;
  }
}

TEST_P(ScaledBodySim, TargetControllerHoldsTheRestPoseWithinLimits) {
  const double s = GetParam().s;
  SimHarness harness(scaledSetup(GetParam()));
  EXPECT_EQ(harness.model().name(), std::string("coverbal_upper_body_s") + GetParam().tag);
  SimRunOptions options;
  options.duration_s = 2.0;
  options.trace_path = tempPath(std::string("scaled_") + GetParam().tag);
  TargetSimController controller(harness.model(), harness.hardware(), harness.drives(),
                                 options.epoch_s);
  const ReferenceMotion motion = motionFor(harness, ReferenceMotion::Kind::kHold);
  auto frames = makeReferenceSource(motion, 50.0, options.duration_s);
  const SimRunResult r = harness.run(controller, *frames, options);

  EXPECT_EQ(r.ticks, 2000);
  EXPECT_EQ(r.last_drive_return, hal::DriveReturn::kOk);
  EXPECT_EQ(r.max_joint_limit_excess_rad, 0.0);  // checked at every tick
  EXPECT_EQ(r.stop_clamps, 0);                   // never at an end stop
  const auto cols = readColumns(options.trace_path);
  std::filesystem::remove(options.trace_path);
  // The supervisor started and then held or tracked, never faulted or stopped.
  for (const std::string& state : cols.at("supervisor"))
    EXPECT_TRUE(state == "starting" || state == "holding" || state == "tracking") << state;
  EXPECT_EQ(cols.at("supervisor").back(), "tracking");
  // Every arm and head joint stays near its rest angle. While the drives enable (before the
  // servos' integral action has built up) a joint sags by its gravity load / Kp, which scales as
  // s^4 / s^5 = 1 / s (0.010 rad at the reference's elbow, 0.031 rad at s = 0.3): bounded by
  // 0.02 rad / s; in the last 0.5 s the integral action holds it within 1 mrad. The hands go to
  // the frames' hand preset, inside their limits like every joint.
  const std::size_t settled_from = 1500;  // ticks (1 ms): 1.5 s
  for (std::size_t j = 0; j < harness.model().joints().size(); ++j) {
    const auto& joint = harness.model().joints()[j];
    const std::vector<double> q = numbers(cols.at("act_" + joint.name));
    ASSERT_EQ(q.size(), 2000u);
    double worst = 0.0, worst_settled = 0.0;
    for (std::size_t k = 0; k < q.size(); ++k) {
      EXPECT_GE(q[k], joint.limits.lower_rad) << joint.name;
      EXPECT_LE(q[k], joint.limits.upper_rad) << joint.name;
      const double dev = std::abs(q[k] - harness.initialPose()[j]);
      worst = std::max(worst, dev);
      if (k >= settled_from) worst_settled = std::max(worst_settled, dev);
    }
    if (joint.role == model::JointRole::kHand) continue;
    EXPECT_LT(worst, 0.02 / s) << joint.name;
    EXPECT_LT(worst_settled, 1e-3) << joint.name;
  }
  // So the wrists stay at their (scaled) rest positions: the sag's angle x s the lever is about
  // the same few mm at every scale, within 1 cm; settled within 1 mm x s.
  for (const char* side : {"l", "r"}) {
    const std::string w = std::string("act_") + side + "_wrist_p";
    const std::vector<double> x = numbers(cols.at(w + "x")), y = numbers(cols.at(w + "y")),
                              z = numbers(cols.at(w + "z"));
    const Eigen::Vector3d rest = side[0] == 'l' ? motion.p_W_rest_left : motion.p_W_rest_right;
    double worst = 0.0, worst_settled = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double dev = (Eigen::Vector3d(x[k], y[k], z[k]) - rest).norm();
      worst = std::max(worst, dev);
      if (k >= settled_from) worst_settled = std::max(worst_settled, dev);
    }
    EXPECT_LT(worst, 0.01) << side << " wrist (m)";
    EXPECT_LT(worst_settled, 1e-3 * s) << side << " wrist (m)";
    RecordProperty(std::string(side) + "_wrist_max_deviation_mm", std::to_string(1e3 * worst));
  }
}

INSTANTIATE_TEST_SUITE_P(Bodies, ScaledBodySim,
                         ::testing::Values(ScaledBody{0.3, "0_3"}, ScaledBody{1.5, "1_5"}),
                         [](const ::testing::TestParamInfo<ScaledBody>& p) {
                           return std::string("S") + p.param.tag;
                         });

}  // namespace
}  // namespace coverbal::sim

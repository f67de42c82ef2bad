// prepareUtterance with an earlier result to reuse (a host performing utterance after utterance,
// e.g. tests/bench/dds/first_frame_bench): the robot model and planner carry over, and the plan
// is the same, bit for bit, as one prepared from scratch.
#include <gtest/gtest.h>

#include <filesystem>

#include "host/perform/perform_engine.hpp"

namespace coverbal::perform {
namespace {

PerformOptions options(const std::string& example) {
  PerformOptions o;
  o.murml_path = "examples/" + example + ".murml";
  return o;
}

void expectSamePlan(const PreparedUtterance& a, const PreparedUtterance& b) {
  EXPECT_EQ(a.text, b.text);
  EXPECT_EQ(a.command_lead_s, b.command_lead_s);
  EXPECT_EQ(a.plan.speech.pcm, b.plan.speech.pcm);
  ASSERT_EQ(a.plan.frames.size(), b.plan.frames.size());
  for (std::size_t i = 0; i < a.plan.frames.size(); ++i) {
    const frames::TaskFrame &x = a.plan.frames[i], &y = b.plan.frames[i];
    EXPECT_EQ(x.utterance_id, y.utterance_id) << i;
    EXPECT_EQ(x.sequence, y.sequence) << i;
    EXPECT_EQ(x.plan_time_ns, y.plan_time_ns) << i;
    for (int arm = 0; arm < 2; ++arm) {
      EXPECT_EQ(x.arm[arm].active, y.arm[arm].active) << i;
      EXPECT_EQ(x.arm[arm].p_WH, y.arm[arm].p_WH) << i;
      EXPECT_EQ(x.arm[arm].R_WH.coeffs(), y.arm[arm].R_WH.coeffs()) << i;
    }
    EXPECT_EQ(x.p_WG, y.p_WG) << i;
  }
}

TEST(PrepareUtterance, ReusesRobotAndPlannerAndPlansTheSame) {
  PreparedUtterance first = prepareUtterance(options("beat"));
  ASSERT_TRUE(first.planner);
  const scheduler::UtterancePlanner* planner = first.planner.get();
  const model::RobotModel* robot = first.robot.get();

  PreparedUtterance reused = prepareUtterance(options("bathroom"), std::move(first));
  EXPECT_EQ(reused.planner.get(), planner) << "the planner carried over";
  EXPECT_EQ(reused.robot.get(), robot);
  ASSERT_FALSE(reused.plan.frames.empty());
  expectSamePlan(reused, prepareUtterance(options("bathroom")));

  // And again from that one: a long-running host.
  PreparedUtterance again = prepareUtterance(options("beat"), std::move(reused));
  EXPECT_EQ(again.planner.get(), planner);
  expectSamePlan(again, prepareUtterance(options("beat")));
}

TEST(PrepareUtterance, AnotherRobotIsNotReused) {
  PreparedUtterance first = prepareUtterance(options("beat"));
  const scheduler::UtterancePlanner* planner = first.planner.get();
  PerformOptions o = options("beat");
  // The same file by another name: reuse goes by the paths, not by what is in the files.
  const std::filesystem::path urdf = config::referenceUrdfPath();
  o.urdf_path = (urdf.parent_path() / "." / urdf.filename()).string();
  PreparedUtterance other = prepareUtterance(o, std::move(first));
  EXPECT_NE(other.planner.get(), planner) << "a different URDF path: configured anew";
  EXPECT_EQ(other.urdf_path, o.urdf_path);
  expectSamePlan(other, prepareUtterance(options("beat")));
}

}  // namespace
}  // namespace coverbal::perform

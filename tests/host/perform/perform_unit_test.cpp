// Unit tests of the perform engine's parts that need no simulation: the SVG writer, the
// executed-stroke-onset definition, the trace reader.
#include <gtest/gtest.h>

#include "host/perform/bml_feedback.hpp"
#include <libxml/parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "host/perform/stroke_fidelity.hpp"
#include "host/perform/stroke_onset.hpp"
#include "host/perform/svg_writer.hpp"
#include "host/perform/trace_series.hpp"

namespace coverbal::perform {
namespace {

TEST(SvgWriter, EscapesAndIsWellFormed) {
  SvgDocument svg(200, 100, "a <title> & \"quotes\"");
  svg.beginGroup("g1");
  svg.text(10, 20, "x < y & 'z'");
  svg.polyline("p", {{0, 0}, {1.005, 2.5}, {3, 4}}, {"#000", "none", 1.0});
  svg.rect(0, 0, 10, 10, {"none", "red"}, "tip <1>");
  svg.endGroup();
  const std::string s = svg.str();
  EXPECT_NE(s.find("x &lt; y &amp; &apos;z&apos;"), std::string::npos);
  EXPECT_NE(s.find("data-points=\"3\""), std::string::npos);
  xmlDocPtr doc = xmlReadMemory(s.data(), static_cast<int>(s.size()), "t.svg", nullptr,
                                XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  ASSERT_NE(doc, nullptr) << s;
  xmlFreeDoc(doc);
}

TEST(SvgWriter, NiceTicks) {
  const auto t = niceTicks(-0.23, 3.61, 10);
  ASSERT_GE(t.size(), 5u);
  EXPECT_NEAR(t[1] - t[0], 0.5, 1e-12);
  EXPECT_GE(t.front(), -0.23);
  EXPECT_LE(t.back(), 3.61);
  EXPECT_EQ(tickLabel(0.5, 0.5), "0.5");
  EXPECT_EQ(tickLabel(-1e-17, 0.5), "0.0");
  EXPECT_EQ(tickLabel(2.0, 1.0), "2");
  const LinearScale y{0.0, 1.0, 100.0, 0.0};  // reversed: y up
  EXPECT_DOUBLE_EQ(y(0.25), 75.0);
}

// A wrist moving along x at 1 m/s from x = 0, sampled every 1 ms.
struct Ramp {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  explicit Ramp(double t_end_s, double stop_at_m = 1e9) {
    for (int i = 0; i * 1e-3 <= t_end_s; ++i) {
      t.push_back(i * 1e-3);
      p.emplace_back(std::min(i * 1e-3, stop_at_m), 0.0, 0.0);
    }
  }
};

TEST(StrokeOnset, FirstEntryIntoTheBallInterpolated) {
  const Ramp r(1.0);
  // p* at x = 0.5005: the wrist is within 10 mm from x = 0.4905, i.e. t = 0.4905 s (between two
  // samples: interpolated, not quantised to the tick).
  const auto m = measureStrokeOnset(r.t, r.p, {0.5005, 0, 0}, 0.0, 0.5);
  ASSERT_TRUE(m.onset_s);
  EXPECT_NEAR(*m.onset_s, 0.4905, 1e-9);
  EXPECT_FALSE(m.inside_at_search_start);
}

TEST(StrokeOnset, MissedIsNotANumber) {
  const Ramp r(1.0, 0.3);  // stops 200 mm short
  const auto m = measureStrokeOnset(r.t, r.p, {0.5, 0, 0}, 0.0, 0.5);
  EXPECT_FALSE(m.onset_s);
  EXPECT_NEAR(m.closest_m, 0.2, 1e-9);
}

TEST(StrokeOnset, LateArrivalBeyondTheWindowIsMissed) {
  const Ramp r(2.0);
  StrokeOnsetCriterion c;
  c.window_after_s = 0.1;  // the wrist arrives at 0.99 s; planned 0.5 s + 0.1 s window
  EXPECT_FALSE(measureStrokeOnset(r.t, r.p, {1.0, 0, 0}, 0.0, 0.5, c).onset_s);
  c.window_after_s = 0.5;
  EXPECT_NEAR(*measureStrokeOnset(r.t, r.p, {1.0, 0, 0}, 0.0, 0.5, c).onset_s, 0.99, 1e-9);
}

TEST(StrokeOnset, InsideWhenTheSearchStarts) {
  const Ramp r(1.0);
  const auto m = measureStrokeOnset(r.t, r.p, {0.3, 0, 0}, 0.295, 0.5);
  ASSERT_TRUE(m.onset_s);
  EXPECT_TRUE(m.inside_at_search_start);
  EXPECT_NEAR(*m.onset_s, 0.295, 1e-9);
}

// A minimum-jerk reach (0.3 m along y in 0.8 s), and the same reach 37.4 ms later and 2 cm lower
// (a static sag): the velocity alignment recovers the lag and ignores the offset.
TEST(VelocityAlignmentLag, RecoversTheLagIgnoringAStaticOffset) {
  auto reach = [](double t) {
    const double s = std::clamp(t / 0.8, 0.0, 1.0);
    return 0.3 * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
  };
  std::vector<double> t;
  std::vector<Eigen::Vector3d> plan, act;
  for (int i = -200; i <= 1400; ++i) {
    t.push_back(i * 1e-3);
    plan.emplace_back(0.2, reach(i * 1e-3), 0.1);
    act.emplace_back(0.2, reach(i * 1e-3 - 0.0374), 0.08);
  }
  const auto lag = velocityAlignmentLag(t, act, plan, 0.0, 0.9);
  ASSERT_TRUE(lag);
  EXPECT_NEAR(*lag, 0.0374, 0.0005);
  // An actual path that does not follow (stays put): no alignment, not a number at the edge.
  std::vector<Eigen::Vector3d> still(t.size(), Eigen::Vector3d(0.2, 0.0, 0.1));
  EXPECT_FALSE(velocityAlignmentLag(t, still, plan, 0.0, 0.9));
  // A plan that does not move in the window: nothing to time.
  EXPECT_FALSE(velocityAlignmentLag(t, act, still, 0.0, 0.9));
}

// Stroke fidelity (stroke_fidelity.hpp) on synthetic strokes sampled at 1 ms. The stroke phase
// is [0.2, 1.0] s; before it the wrist holds the stroke start, after it the end.
struct SyntheticStroke {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> plan, act;
  Eigen::Vector3d end() const { return plan[1000]; }  // the plan at S1 = 1.0 s
};
template <class Path>
SyntheticStroke strokeOf(Path path, double lag_s, const Eigen::Vector3d& offset_W) {
  SyntheticStroke s;
  for (int i = 0; i <= 1600; ++i) {
    const double t = i * 1e-3;
    s.t.push_back(t);
    s.plan.push_back(path(std::clamp((t - 0.2) / 0.8, 0.0, 1.0)));
    s.act.push_back(path(std::clamp((t - 0.2 - lag_s) / 0.8, 0.0, 1.0)) + offset_W);
  }
  return s;
}
double minJerk(double s) {
  return 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
}
Eigen::Vector3d sweep(double s) {  // 0.3 m along y
  return {0.3, -0.15 + 0.3 * minJerk(s), 0.2};
}

// A stroke executed 42 ms late and 6 mm low (the sag the onset criterion tolerates): the end is
// reached, its timing is the lag whatever the offset, and the stroke-phase error is the offset
// plus the lag's share.
TEST(StrokeFidelity, ALateSaggingStrokeIsTimedByItsLagNotItsOffset) {
  const auto s = strokeOf(sweep, 0.042, Eigen::Vector3d(0, 0, -0.006));
  const auto f = measureStrokeFidelity(s.t, s.act, s.plan, s.end(), 0.2, 1.0, 0.2);
  EXPECT_EQ(f.planned_entries, 1);
  ASSERT_TRUE(f.end_reached_s);
  ASSERT_TRUE(f.endErrorS());
  EXPECT_NEAR(*f.endErrorS(), 0.042, 0.002);
  ASSERT_TRUE(f.path_lag_s);
  EXPECT_NEAR(*f.path_lag_s, 0.042, 0.002);
  EXPECT_GT(f.rms_m, 0.006);
  EXPECT_LT(f.rms_m, 0.030);
  EXPECT_EQ(f.samples, 801u);
  // The same stroke with no offset and no lag is perfect.
  const auto p = strokeOf(sweep, 0.0, Eigen::Vector3d::Zero());
  const auto g = measureStrokeFidelity(p.t, p.act, p.plan, p.end(), 0.2, 1.0, 0.2);
  ASSERT_TRUE(g.endErrorS());
  EXPECT_NEAR(*g.endErrorS(), 0.0, 0.001);
  EXPECT_NEAR(g.rms_m, 0.0, 1e-12);
}

// A wrist that stops 49 mm short of the stroke end (a joint at its bound) has missed it, and
// says how close it came.
TEST(StrokeFidelity, AStrokeCutShortMissesItsEnd) {
  const auto s =
      strokeOf([](double u) { return sweep(std::min(u, 0.7)); }, 0.0, Eigen::Vector3d::Zero());
  SyntheticStroke plan = strokeOf(sweep, 0.0, Eigen::Vector3d::Zero());
  const auto f = measureStrokeFidelity(s.t, s.act, plan.plan, plan.end(), 0.2, 1.0, 0.2);
  EXPECT_TRUE(f.endMissed());
  EXPECT_FALSE(f.endErrorS());
  EXPECT_GT(f.end_closest_m, 0.010);
  EXPECT_GT(f.max_m, 0.010);
}

// A wave out and back through its end (stroke start == stroke end): the plan enters the end's
// ball once, after leaving it; an actual that only goes half way out and back, never leaving the
// ball by more than the hysteresis, has not performed the stroke's return, and one that goes all
// the way is timed.
TEST(StrokeFidelity, AClosedStrokeCountsItsReturnThroughTheEnd) {
  auto wave = [](double u) {
    return Eigen::Vector3d(0.3, -0.1 + 0.2 * std::sin(M_PI * minJerk(u)), 0.2);
  };
  const auto s = strokeOf(wave, 0.030, Eigen::Vector3d::Zero());
  const auto f = measureStrokeFidelity(s.t, s.act, s.plan, s.end(), 0.2, 1.0, 0.2);
  EXPECT_EQ(f.planned_entries, 1);
  ASSERT_TRUE(f.end_reached_s);
  EXPECT_GT(*f.end_reached_s, 0.9);  // the return, not the start
  ASSERT_TRUE(f.endErrorS());
  EXPECT_NEAR(*f.endErrorS(), 0.030, 0.002);
  // The actual barely moves (5 mm out and back): its return never counts as an entry.
  auto tiny = [&](double u) {
    return Eigen::Vector3d(0.3, -0.1 + 0.005 * std::sin(M_PI * minJerk(u)), 0.2);
  };
  const auto t = strokeOf(tiny, 0.0, Eigen::Vector3d::Zero());
  const auto g = measureStrokeFidelity(t.t, t.act, s.plan, s.end(), 0.2, 1.0, 0.2);
  EXPECT_TRUE(g.endMissed());
  // A stroke that never leaves the radius of its end has no end to time, and is not missed.
  const auto h = measureStrokeFidelity(t.t, t.act, t.plan, t.end(), 0.2, 1.0, 0.2);
  EXPECT_EQ(h.planned_entries, 0);
  EXPECT_FALSE(h.endMissed());
  EXPECT_FALSE(h.endErrorS());
}

TEST(TraceSeries, ReadsTransitionsAndLimits) {
  const std::string path = ::testing::TempDir() + "perform_trace_test.csv";
  {
    std::ofstream f(path);
    f << "# coverbal-sim trace v1\n# control_period_ns: 1000000\n"
         "tick,t_s,ref_valid,ref_l_active,ref_l_px,ref_l_py,ref_l_pz,ref_r_active,ref_r_px,"
         "ref_r_py,ref_r_pz,ik_j1,cmd_j1,act_l_wrist_px,act_l_wrist_py,act_l_wrist_pz,"
         "act_r_wrist_px,act_r_wrist_py,act_r_wrist_pz,supervisor,drives\n"
         "0,0,0,0,0,0,0,0,0,0,0,nan,nan,0,0,0,1,2,3,STARTING,1\n"
         "1,0.001,1,0,0,0,0,1,1,2,3,0.5,0.4,0,0,0,1,2,3,TRACKING,0\n"
         "2,0.002,1,0,0,0,0,1,1,2,3,0.5,0.5,0,0,0,1.5,2,3,TRACKING,0\n";
  }
  const TraceSeries ts = readTraceSeries(path);
  ASSERT_EQ(ts.t_s.size(), 3u);
  EXPECT_EQ(ts.control_period_ns, 1000000);
  EXPECT_DOUBLE_EQ(ts.actualTime(1), 0.002);
  ASSERT_EQ(ts.supervisor_events.size(), 2u);
  EXPECT_EQ(ts.supervisor_events[1].to, "TRACKING");
  EXPECT_EQ(ts.limited_ticks, 1);
  ASSERT_EQ(ts.limit_episodes.size(), 1u);
  EXPECT_EQ(ts.limit_episodes[0].joint, "j1");
  EXPECT_NEAR(ts.p_act_W[1][2].x(), 1.5, 1e-12);
  // A joint the limiter slews by design (a hand's preset step) is not a limit.
  EXPECT_EQ(readTraceSeries(path, 1e-6, {"j1"}).limited_ticks, 0);
  EXPECT_TRUE(readTraceSeries(path, 1e-6, {"j1"}).limit_episodes.empty());
  std::remove(path.c_str());
}

TEST(TraceSeries, MalformedNamesFileAndLine) {
  const std::string path = ::testing::TempDir() + "perform_trace_bad.csv";
  {
    std::ofstream f(path);
    f << "# control_period_ns: 1000000\ntick,t_s,ref_valid,ref_l_active,ref_l_px,ref_r_active,"
         "ref_r_px,act_l_wrist_px,act_r_wrist_px,supervisor,drives\n1,2\n";
  }
  try {
    readTraceSeries(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// BML feedback as the run goes (perform --target): a strokeStart is reached when every one of
// its arms' wrists is within the radius of its stroke start after its preparation began; any
// other point when its planned time has passed; each point once.
TEST(BmlFeedback, SyncPointsAreReachedOnceAsTheRunGoes) {
  std::vector<BmlSyncPoint> pts(3);
  pts[0].id = "b:start";
  pts[1].id = "b:g:strokeStart";
  pts[1].planned_s = 1.0;
  pts[1].after_s = 0.5;
  pts[1].arms = scheduler::kLeftArm | scheduler::kRightArm;
  pts[1].p_start_W = {Eigen::Vector3d(0.3, 0.2, 1.0), Eigen::Vector3d(0.3, -0.2, 1.0)};
  pts[2].id = "b:end";
  pts[2].planned_s = 2.0;
  const double r = 0.01;
  // Both hands already there before the preparation starts: the previous gesture's, not this.
  auto now = observeBmlSyncPoints(0.1, pts[1].p_start_W, r, pts);
  ASSERT_EQ(now.size(), 1u);
  EXPECT_EQ(now[0]->id, "b:start");
  // One hand in, the other 2 cm off: not yet.
  EXPECT_TRUE(
      observeBmlSyncPoints(
          0.9, {pts[1].p_start_W[0], pts[1].p_start_W[1] + Eigen::Vector3d(0, 0.02, 0)}, r, pts)
          .empty());
  now = observeBmlSyncPoints(1.02, pts[1].p_start_W, r, pts);
  ASSERT_EQ(now.size(), 1u);
  EXPECT_EQ(now[0]->id, "b:g:strokeStart");
  EXPECT_TRUE(now[0]->measured);
  EXPECT_DOUBLE_EQ(*now[0]->reached_s, 1.02);
  EXPECT_TRUE(observeBmlSyncPoints(1.5, pts[1].p_start_W, r, pts).empty());  // once only
  now = observeBmlSyncPoints(2.0, pts[1].p_start_W, r, pts);
  ASSERT_EQ(now.size(), 1u);
  EXPECT_EQ(toJsonLine(*now[0]),
            "{\"bml\": \"blockProgress\", \"id\": \"b:end\", \"planned_s\": 2.0000, \"t_s\": "
            "2.0000, \"measured\": false}");
  EXPECT_EQ(toJsonLine(pts[1]),
            "{\"bml\": \"syncPointProgress\", \"id\": \"b:g:strokeStart\", \"planned_s\": 1.0000, "
            "\"t_s\": 1.0200, \"measured\": true}");
}

}  // namespace
}  // namespace coverbal::perform

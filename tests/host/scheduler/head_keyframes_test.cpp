// Keyframes of the virtual human's neck and skull on the robot's 2-DOF head (issue 21, item 4):
// MURML keyframing → the scheduler's plan → the head's motor program, its gaze turned into the
// head's pan and tilt by the reference head's own kinematics (independently of the planner's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "host/murml/parser.hpp"
#include "host/scheduler/calibration.hpp"
#include "host/scheduler/utterance_planner.hpp"
#include "host/speech/espeak_synthesizer.hpp"
#include "shared/frames/frame_interpolation.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::scheduler {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Fixture {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  PlannerConfig config() const {
    PlannerConfig c;
    applyCalibration(loadCalibration(simCalibrationPath(config::referenceHardwarePath())),
                     c.forward);
    return c;
  }
};

murml::Utterance parseUtterance(const std::string& xml) {
  murml::ParseResult r = murml::parse(xml, "test.murml");
  for (const auto& d : r.diagnostics) ADD_FAILURE() << d.str();
  EXPECT_TRUE(r.ok());
  return r.document->utterances.at(0);
}

PlannedUtterance planOf(const UtterancePlanner& planner, const std::string& xml) {
  const murml::Utterance u = parseUtterance(xml);
  return planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
}

// "Yes, that is right" with a nod on "that" (keys 0.35 s apart; postures as written, degrees).
std::string nod(const std::string& down, const std::string& up, const char* scope = "neck") {
  return std::string(R"XML(<definition><utterance>
  <specification>Yes, <time id="t1"/> that is right. <time id="t2"/></specification>
  <behaviorspec><gesture id="nod" scope="head">
    <affiliate onset="t1" end="t2"/>
    <constraints><dynamic>
      <keyframing scope=")XML") +
         scope + R"XML(" mode="spline">
        <phase><frame ftime="0.0"><posture>Humanoid (vc4 3 0 0 0) (skullbase 3 0 0 0)</posture></frame>
               <frame ftime="0.35"><posture>Humanoid )XML" +
         down + R"XML(</posture></frame></phase>
        <phase><frame ftime="0.7"><posture>Humanoid )XML" +
         up + R"XML(</posture></frame></phase>
        <phase><frame ftime="1.05"><posture>Humanoid (vc4 3 0 0 0) (skullbase 3 0 0 0)</posture></frame></phase>
      </keyframing>
    </dynamic></constraints>
  </gesture></behaviorspec></utterance></definition>)XML";
}

// The reference head's pan and tilt looking at the gaze point p_WG: pan about z, then tilt about
// the turned y (+ down), from the head's tip (which neither joint moves).
struct PanTilt {
  double pan = 0.0, tilt = 0.0;
};
PanTilt panTilt(const model::RobotModel& robot, const Eigen::Vector3d& p_WG) {
  model::HeadData hd;
  model::forwardKinematics(robot.head(), model::HeadJoints::Zero(), hd);
  const Eigen::Vector3d d = p_WG - hd.X_WT.translation();
  return {std::atan2(d.y(), d.x()), std::atan2(-d.z(), std::hypot(d.x(), d.y()))};
}

PanTilt headAt(const model::RobotModel& robot, const PlannedUtterance& p, double t_command) {
  motor::PlanSample s;
  p.motion.evaluate(t_command, s);
  EXPECT_TRUE(s.gaze_active) << t_command;
  return panTilt(robot, s.p_WG);
}

bool hasWarning(const std::vector<std::string>& warnings, const std::vector<std::string>& parts) {
  return std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) {
    return std::all_of(parts.begin(), parts.end(),
                       [&](const std::string& p) { return w.find(p) != std::string::npos; });
  });
}

std::string all(const std::vector<std::string>& warnings) {
  std::string s;
  for (const auto& w : warnings) s += w + "\n";
  return s;
}

// Where the C¹ key spline through angle keys (theta at times t: cubic Hermite, three-point
// tangents, zero at the ends) turns near interior key k: its tangent there is not zero (the
// neighbours differ), so it turns a little before or after the key and a little beyond its
// value. Found on a 10 µs grid between the neighbouring keys.
struct Turn {
  double t_s = 0.0, theta = 0.0;
};
Turn splineTurn(const std::vector<double>& t, const std::vector<double>& theta, std::size_t k) {
  auto tangent = [&](std::size_t i) {
    if (i == 0 || i + 1 == t.size()) return 0.0;
    return frames::hermiteTangent(true, Eigen::Vector3d(theta[i - 1], 0, 0), t[i - 1],
                                  Eigen::Vector3d(theta[i], 0, 0), t[i], true,
                                  Eigen::Vector3d(theta[i + 1], 0, 0), t[i + 1])
        .x();
  };
  auto at = [&](double x) {
    const std::size_t i = x < t[k] ? k - 1 : k;
    return frames::hermitePosition(Eigen::Vector3d(theta[i], 0, 0),
                                   Eigen::Vector3d(tangent(i), 0, 0), t[i],
                                   Eigen::Vector3d(theta[i + 1], 0, 0),
                                   Eigen::Vector3d(tangent(i + 1), 0, 0), t[i + 1], x)
        .x();
  };
  const double sign = theta[k] > theta[k - 1] ? 1.0 : -1.0;  // a maximum or a minimum
  Turn best{t[k], theta[k]};
  for (double x = t[k - 1]; x <= t[k + 1]; x += 1e-5)
    if (sign * at(x) > sign * best.theta) best = {x, at(x)};
  return best;
}

// The nod of examples/head_nod.murml: neck 4 + skull 8 degrees down, 1 + 3 up, back. The head's
// program goes down then up through the keys at their times (the first key on the affiliate),
// the pan never moves.
TEST(HeadKeyframes, ANodTiltsTheHeadDownThenUpAtTheKeyTimes) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.config());
  const PlannedUtterance p = planOf(
      planner, nod("(vc4 3 0 4 0) (skullbase 3 0 8 0)", "(vc4 3 0 -1 0) (skullbase 3 0 -3 0)"));
  ASSERT_EQ(p.gestures.size(), 1u);
  const PlannedGesture& g = p.gestures[0];
  EXPECT_EQ(g.form.effectors, static_cast<unsigned>(kHead)) << "a nod moves no arm";
  EXPECT_TRUE(p.motion.arm(model::Side::kLeft).empty());
  EXPECT_TRUE(p.motion.arm(model::Side::kRight).empty());
  EXPECT_FALSE(hasWarning(p.warnings, {"nod"})) << all(p.warnings);
  EXPECT_NEAR(g.phases.stroke_start_s, g.phases.affiliate_onset_s, 1e-3);

  // Key k at the stroke onset + its frame time (command time: the frames' lead earlier).
  const std::vector<double> ftime = {0.0, 0.35, 0.7, 1.05};
  const std::vector<double> tilt = {0.0, 12 * kDeg, -4 * kDeg, 0.0};  // the pitches add up
  const double onset_c = g.phases.stroke_start_s - g.command_lead_s + g.arrival_s;
  const std::vector<motor::HeadKey>& keys = p.motion.headKeys();
  ASSERT_EQ(keys.size(), 4u);
  std::vector<double> t_key;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    t_key.push_back(onset_c + ftime[k]);
    EXPECT_NEAR(keys[k].t_s, t_key[k], 1e-9) << k;
    EXPECT_EQ(keys[k].gesture, "nod");
    EXPECT_FALSE(keys[k].clamped);
    EXPECT_NEAR(keys[k].q[1], tilt[k], 1e-9) << k;
    EXPECT_NEAR(keys[k].q[0], 0.0, 1e-12) << k;
    // The program passes through each key's head pose at its time (the key spline's points).
    const PanTilt h = headAt(f.robot, p, t_key[k]);
    EXPECT_NEAR(h.tilt, tilt[k], 1e-9) << "key " << k;
    EXPECT_NEAR(h.pan, 0.0, 1e-12) << "key " << k;
  }
  // Down, then up, then back: the tilt turns near keys 2 and 3 only, where the C¹ spline
  // through the keys' angles turns (its three-point tangent moves the turn off the key: here
  // 9 ms before key 2 and 0.025 degrees below it, 50 ms after key 3 and 0.41 degrees above it;
  // the plan's turns measured 0.0 ms and under 0.012 degrees from those); to the 1 ms
  // grid, and the gaze spline running through points (a chord of the sphere of gaze directions,
  // not the angle itself: under 0.05 degrees over a 16 degree swing).
  std::vector<double> turns;
  std::vector<double> turn_tilts;
  PanTilt prev = headAt(f.robot, p, t_key.front());
  double prev_rate = 0.0;
  for (double t = t_key.front() + 1e-3; t <= t_key.back() + 1e-9; t += 1e-3) {
    const PanTilt h = headAt(f.robot, p, t);
    EXPECT_NEAR(h.pan, 0.0, 1e-12) << t;
    const double rate = h.tilt - prev.tilt;
    if (prev_rate != 0.0 && rate != 0.0 && (rate > 0) != (prev_rate > 0)) {
      turns.push_back(t - 1e-3);
      turn_tilts.push_back(prev.tilt);
    }
    if (rate != 0.0) prev_rate = rate;
    prev = h;
  }
  ASSERT_EQ(turns.size(), 2u) << "one turn at the bottom of the nod, one at its top";
  for (std::size_t i = 0; i < 2; ++i) {
    const std::size_t k = i + 1;
    const Turn expected = splineTurn(t_key, tilt, k);
    EXPECT_LE(std::abs(turns[i] - expected.t_s), 2e-3)
        << "key " << k << " at " << t_key[k] << " s, spline turn " << expected.t_s << " s";
    EXPECT_LE(std::abs(turn_tilts[i] - expected.theta), 0.05 * kDeg) << "key " << k;
    EXPECT_LE(std::abs(expected.t_s - t_key[k]), 0.06) << "key " << k;
    EXPECT_LE(std::abs(expected.theta - tilt[k]), 0.5 * kDeg) << "key " << k;
  }
  EXPECT_GT(turn_tilts[0], 11.9 * kDeg);  // down: the face towards the chest
  EXPECT_LT(turn_tilts[1], -3.9 * kDeg);  // then up
  // The head is commanded from its preparation to the retraction's end, and then rests again.
  motor::PlanSample s;
  p.motion.evaluate(p.motion.endTime() + 0.1, s);
  EXPECT_FALSE(s.gaze_active);
  // The timeline carries the keys in executed time.
  const std::string tl = UtterancePlanner::timelineJson(p);
  EXPECT_NE(tl.find("\"head_keys\""), std::string::npos);
}

// Body-scope keyframes naming arm and neck joints: the right arm plays its keys and the head
// its own, on the same key times; the neck's yaw pans the head, the skull's pitch tilts it.
TEST(HeadKeyframes, ABodyKeyframeWithArmAndNeckJointsDrivesBoth) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.config());
  const std::string xml = R"XML(<definition><utterance>
  <specification>Hello, <time id="t1"/> nice to meet you! <time id="t2"/></specification>
  <behaviorspec><gesture id="greet" scope="right_arm">
    <affiliate onset="t1" end="t2"/>
    <constraints><dynamic>
      <keyframing scope="body" mode="spline">
        <phase>
          <frame ftime="0.0"><posture>Humanoid (r_shoulder 3 -1 40 -7) (r_elbow 3 0 53 0) (r_wrist 3 4 -3 -26) (vc4 3 0 0 0) (skullbase 3 0 0 0)</posture></frame>
          <frame ftime="0.4"><posture>Humanoid (r_shoulder 3 -3 35 20) (r_elbow 3 0 116 0) (r_wrist 3 5 4 -78) (vc4 3 0 0 20) (skullbase 3 0 10 0)</posture></frame>
          <frame ftime="0.8"><posture>Humanoid (r_shoulder 3 -1 40 0) (r_elbow 3 0 53 0) (r_wrist 3 4 -3 -26) (vc4 3 0 0 0) (skullbase 3 0 0 0)</posture></frame>
        </phase>
      </keyframing>
    </dynamic></constraints>
  </gesture></behaviorspec></utterance></definition>)XML";
  const PlannedUtterance p = planOf(planner, xml);
  ASSERT_EQ(p.gestures.size(), 1u);
  const PlannedGesture& g = p.gestures[0];
  EXPECT_EQ(g.form.effectors, static_cast<unsigned>(kRightArm | kHead));
  EXPECT_FALSE(hasWarning(p.warnings, {"roll"})) << all(p.warnings);
  const std::vector<motor::HeadKey>& keys = p.motion.headKeys();
  ASSERT_EQ(keys.size(), 3u);
  // The vc4 yaw turns the head 20 degrees to the left, the skull then nods 10 down (the neck's
  // rotation first: exactly pan 20, tilt 10).
  EXPECT_NEAR(keys[1].q[0], 20 * kDeg, 1e-9);
  EXPECT_NEAR(keys[1].q[1], 10 * kDeg, 1e-9);
  const PanTilt mid = headAt(f.robot, p, keys[1].t_s);
  EXPECT_NEAR(mid.pan, 20 * kDeg, 1e-9);
  EXPECT_NEAR(mid.tilt, 10 * kDeg, 1e-9);
  // The arm's key spline spans the same key times as the head's.
  const motor::MotorControlProgram& arm = p.motion.arm(model::Side::kRight);
  const motor::LocalMotorProgram* stroke = nullptr;
  for (const auto& l : arm.programs(motor::Channel::kPosition))
    if (l.phase == motor::Phase::kStroke) stroke = &l;
  ASSERT_NE(stroke, nullptr);
  EXPECT_NEAR(stroke->start(), keys.front().t_s, 1e-9);
  EXPECT_NEAR(stroke->end(), keys.back().t_s, 1e-9);
  // And it moves: the wave's second key raises the hand well away from the first.
  EXPECT_GT((arm.point(keys[1].t_s).p - arm.point(keys[0].t_s).p).norm(), 0.05);
  EXPECT_TRUE(p.motion.arm(model::Side::kLeft).empty());
}

// A nod past the head's tilt limit (60 degrees down; the reference head tilts 0.8 rad) is
// clamped to the bound the target's IK and limiter hold the head in, with a warning naming the
// key and the joint; the plan never asks the head past its limit.
TEST(HeadKeyframes, ANodBeyondTheTiltLimitIsClampedWithAWarning) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.config());
  const PlannedUtterance p = planOf(
      planner, nod("(vc4 3 0 20 0) (skullbase 3 0 40 0)", "(vc4 3 0 0 0) (skullbase 3 0 -3 0)"));
  const model::JointLimits& tilt_limit = f.robot.head().limits[1];
  const double bound = planner.motorPlanner().headUpper()[1];
  EXPECT_LT(bound, tilt_limit.upper_rad);
  EXPECT_GT(bound, tilt_limit.upper_rad - 0.05);
  EXPECT_TRUE(hasWarning(
      p.warnings, {"gesture 'nod'", "key 2", f.robot.head().joint_names[1], "60.0 deg", "clamped"}))
      << all(p.warnings);
  const std::vector<motor::HeadKey>& keys = p.motion.headKeys();
  ASSERT_EQ(keys.size(), 4u);
  EXPECT_TRUE(keys[1].clamped);
  EXPECT_NEAR(keys[1].q_asked[1], 60 * kDeg, 1e-9);
  EXPECT_NEAR(keys[1].q[1], bound, 1e-12);
  EXPECT_FALSE(keys[2].clamped);
  EXPECT_NEAR(headAt(f.robot, p, keys[1].t_s).tilt, bound, 1e-9);
  double worst = -1.0;
  for (double t = p.motion.startTime(); t <= p.motion.endTime(); t += 1e-3)
    worst = std::max(worst, headAt(f.robot, p, t).tilt);
  EXPECT_LE(worst, tilt_limit.upper_rad) << "the spline past the clamped key";
}

// What a 2-DOF head cannot do or is not asked to: a neck-scope keyframing ignores arm joints
// (a warning), and the head's roll is dropped with one warning for the whole animation.
TEST(HeadKeyframes, NeckScopeIgnoresArmJointsAndTheRollIsDroppedOnce) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.config());
  const PlannedUtterance p =
      planOf(planner, nod("(vc4 3 10 10 0) (r_elbow 3 0 90 0)", "(vc4 3 -10 -3 0)"));
  ASSERT_EQ(p.gestures.size(), 1u);
  EXPECT_EQ(p.gestures[0].form.effectors, static_cast<unsigned>(kHead));
  EXPECT_TRUE(p.motion.arm(model::Side::kRight).empty());
  EXPECT_TRUE(hasWarning(p.warnings, {"'neck'", "r_elbow", "ignored"})) << all(p.warnings);
  const auto rolls = std::count_if(p.warnings.begin(), p.warnings.end(), [](const std::string& w) {
    return w.find("roll") != std::string::npos;
  });
  EXPECT_EQ(rolls, 1) << all(p.warnings);
  EXPECT_TRUE(hasWarning(p.warnings, {"roll", "key 2", "dropped"})) << all(p.warnings);
  // The face's direction survives the roll: rolled by phi, then nodded by theta about the rolled
  // left axis (intrinsic x-y), it looks along Rx(phi) Ry(theta) x = (cos theta,
  // sin phi sin theta, -cos phi sin theta): a little to the left and a little less down.
  const std::vector<motor::HeadKey>& keys = p.motion.headKeys();
  ASSERT_EQ(keys.size(), 4u);
  const double phi = 10 * kDeg, theta = 10 * kDeg;
  EXPECT_NEAR(keys[1].q[0], std::atan2(std::sin(phi) * std::sin(theta), std::cos(theta)), 1e-9);
  EXPECT_NEAR(keys[1].q[1], std::asin(std::cos(phi) * std::sin(theta)), 1e-9);
  EXPECT_GT(keys[1].roll_rad, 9.5 * kDeg);  // about the face's direction, not x: 10.15 degrees
  EXPECT_LT(keys[1].roll_rad, 10.5 * kDeg);
  const PanTilt h = headAt(f.robot, p, keys[1].t_s);
  EXPECT_NEAR(h.pan, keys[1].q[0], 1e-9);
  EXPECT_NEAR(h.tilt, keys[1].q[1], 1e-9);
}

}  // namespace
}  // namespace coverbal::scheduler

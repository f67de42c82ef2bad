// BML feedback (BML 1.0's blockProgress and syncPointProgress): for a performed BML block, the
// block's start, every speech sync point, every behaviour's start, strokeStart, strokeEnd and end,
// and the block's end, each with its planned time and the time it was reached — measured where
// the robot's motion says it (a stroke starts when the wrist is within the onset radius of its
// stroke start, ends when the stroke fidelity's executed end says so), the plan's time otherwise
// (speech plays as planned; a preparation's start is its command's). Plan time, s.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/murml/document.hpp"
#include "host/scheduler/utterance_planner.hpp"

namespace coverbal::perform {

struct GestureOutcome;

struct BmlSyncPoint {
  std::string id;  // "bml1:start", "bml1:s1:t1", "bml1:point1:strokeStart", "bml1:end"
  // A behaviour's point: the behaviour (gesture id) and the point ("strokeStart", …); empty for
  // the block's and the speech's points.
  std::string behaviour, point;
  double planned_s = 0.0;
  std::optional<double> reached_s;
  bool measured = false;  // reached_s from the robot's motion (else the plan's time)
  // strokeStart only: the arm(s) and the wrist position that mark it (W, m), for the live check.
  unsigned arms = 0;  // scheduler::kLeftArm | kRightArm
  std::array<Eigen::Vector3d, 2> p_start_W{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double after_s = 0.0;  // the preparation's start: an entry before it is the previous gesture's
};

// The sync points of `block` as planned, in planned order. `lead_s`: the commands' lead over
// the executed motion (PerformResult::command_lead_s).
std::vector<BmlSyncPoint> plannedBmlSyncPoints(const std::string& block, const murml::Utterance& u,
                                               const scheduler::PlannedUtterance& p, double lead_s);

// After the run: strokeStart and strokeEnd from the gestures' measured outcomes, the rest at their
// planned times.
void reachBmlSyncPoints(const std::vector<GestureOutcome>& gestures,
                        std::vector<BmlSyncPoint>& points);

// As the run goes (perform --target): each point not yet reached is reached at `t_s` — a
// strokeStart when every one of its arms' wrists (p_W, index = side) is within `radius_m` of
// its stroke start, any other when its planned time has passed. Returns the points reached now.
std::vector<const BmlSyncPoint*> observeBmlSyncPoints(double t_s,
                                                      const std::array<Eigen::Vector3d, 2>& p_W,
                                                      double radius_m,
                                                      std::vector<BmlSyncPoint>& points);

// One JSON object per line: {"bml": "syncPointProgress", "id": …, "planned_s": …, "t_s": …,
// "measured": …} (blockProgress for the block's start and end).
std::string toJsonLine(const BmlSyncPoint& p);

}  // namespace coverbal::perform

// Shared set-up of the motor tests: the reference robot, its rest pose and the reference virtual
// human, built once per test program.
#pragma once

#include <memory>

#include "host/motor/motor_planner.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::motor::test {

struct ReferenceRobot {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel model = config::loadRobot(config::referenceUrdfPath(), hw);
  // The planner with its default checker (IkFeasibility); the workspace checker on its own.
  MotorPlanner planner{model, config::restPose(model, hw), hw.hand_presets,
                       VirtualHuman::load(VirtualHuman::referencePath())};
  const FeasibilityChecker* checker = &planner.checker();
  // Straight task-space preparations and retractions (PlannerOptions::joint_space_moves off):
  // for tests about sampling straight lines.
  MotorPlanner task_space_planner{model,
                                  config::restPose(model, hw),
                                  hw.hand_presets,
                                  VirtualHuman::load(VirtualHuman::referencePath()),
                                  nullptr,
                                  [] {
                                    PlannerOptions o;
                                    o.joint_space_moves = false;
                                    return o;
                                  }()};
  WorkspaceFeasibility workspace{model};
};

inline const ReferenceRobot& robot() {
  static const ReferenceRobot r;
  return r;
}

// A right-arm gesture starting at p0 with the given segments; stroke onset at 1 s.
inline GestureSpec rightGesture(const Eigen::Vector3d& p0, std::vector<MovementSegment> segs,
                                double onset_s = 1.0) {
  GestureSpec g;
  g.id = "g";
  g.timing.stroke_start_s = onset_s;
  g.timing.hold_s = 0.2;
  ArmMovement a;
  a.side = model::Side::kRight;
  a.p_WH_start = p0;
  a.orientation.ext_finger_W = Eigen::Vector3d(1, 0, 0);
  a.orientation.palm_normal_W = Eigen::Vector3d(0, 0, -1);
  a.segments = std::move(segs);
  g.arms.push_back(a);
  return g;
}

inline MovementSegment linearTo(const Eigen::Vector3d& p) {
  MovementSegment s;
  s.kind = MovementSegment::Kind::kLinear;
  s.p_W_end = p;
  return s;
}

inline MovementSegment curveTo(const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                               CurveShape shape, double extent) {
  MovementSegment s;
  s.kind = MovementSegment::Kind::kCurve;
  s.p_W_end = p;
  s.normal_W = normal;
  s.shape = shape;
  s.extent = extent;
  return s;
}

// The LMP of a channel active at t (the last one starting at or before t).
inline const LocalMotorProgram* programAt(const MotorControlProgram& m, Channel c, double t) {
  const LocalMotorProgram* found = nullptr;
  for (const auto& l : m.programs(c)) {
    if (l.start() <= t) found = &l;
  }
  return found;
}

}  // namespace coverbal::motor::test

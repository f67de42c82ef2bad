// The forward model of the physical robot: how long a movement really takes, from the joints'
// velocity and acceleration limits and the servo lag measured on the plant. The scheduler uses
// it to place preparations so the stroke meets its affiliate on the robot, not only in the plan.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "host/scheduler/servo_model.hpp"
#include "shared/ik/dls_ik.hpp"
#include "shared/ik/tracking_config.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::scheduler {

struct ForwardModelConfig {
  // What the URDF and hardware file cannot say, measured on the robot by `coverbal calibrate`
  // (host/scheduler/calibration.hpp; applyCalibration fills these from the robot's calibration
  // file). The defaults are the uncalibrated robot: no lag, no allowance.
  //
  // Delay between a commanded and the executed wrist where a preparation flows into a moving
  // stroke (s): the commands lead the executed motion by this much.
  double servo_lag_s = 0.0;
  // How much earlier (s) than the lagged command the robot's wrist comes within the onset radius
  // of a stroke start where the preparation comes to rest (a static posture, a keyframe
  // animation's first key): over the last centimetre the command creeps in (minimum jerk) while
  // the servo's integral action and velocity feed-forward carry the arm ahead of it, or (a slow
  // servo) behind it: then it is negative.
  double rest_arrival_early_s = 0.0;
  // The robot's identified response to its wrist commands (servo_model.hpp). Where it is valid the
  // scheduler places each stroke onset where this model predicts the executed wrist enters the
  // onset radius, on that gesture's own planned motion; servo_lag_s then only lays out the
  // phases and rest_arrival_early_s is not used.
  ServoModel servo;
  // What the executed onset does beyond the model's prediction (s, + later), per kind of
  // arrival: measured by coverbal calibrate as the median residual with the model in place.
  double entry_bias_moving_s = 0.0, entry_bias_rest_s = 0.0;
  // Planned preparations use bell-shaped (minimum-jerk) profiles; a joint moving d rad in T s
  // peaks at 1.875 d/T rad/s and 5.774 d/T² rad/s². `limit_fraction` of each limit is used so the
  // target's clamping never has to cut into a planned movement.
  double limit_fraction = 0.8;
  // Where speech would otherwise wait after its first word, a preparation may ask this much of
  // the limits (the target's limiter cuts at 1.0; the rest is the margin for the IK's joint path
  // deviating from the planned one). A joint move's duration scales as 1/sqrt(fraction) where
  // acceleration bounds it and 1/fraction where speed does: the fast preparation is taken as
  // nominal * sqrt(limit_fraction / fast_limit_fraction), which never asks more than this.
  double fast_limit_fraction = 0.95;
  double min_preparation_s = 0.2;  // even tiny preparations get this long (a natural minimum)
  // The target's tracking IK (position before orientation), whose joint path along the planned
  // wrist path trackedArmDuration() times.
  ik::IkConfig tracking_ik = ik::trackingIkConfig();
  int path_samples = 60;           // IK solves along a preparation (trackedArmDuration)
  double max_preparation_s = 4.0;  // longest preparation it asks for
};

// One arm's preparation as the planner makes it: a straight minimum-jerk move of the wrist from
// p_from to p_to (W, m) with the hand's orientation slerped alongside on the same law (task
// weights in the hand frame), starting at joint configuration q_from (the arm's joints, rad).
struct ArmMove {
  model::Side side = model::Side::kRight;
  model::ArmJoints q_from = model::ArmJoints::Zero();
  Eigen::Vector3d p_from_W = Eigen::Vector3d::Zero(), p_to_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_from_W = Eigen::Quaterniond::Identity(),
                     R_to_W = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_orientation_H = Eigen::Vector3d::Zero();
};

// Minimum duration (s) of a minimum-jerk move of distance_rad within the given limits.
double minimumJerkDuration(double distance_rad, double velocity_limit_rad_s,
                           double acceleration_limit_rad_s2);

class ForwardModel {
 public:
  ForwardModel(const model::RobotModel& model, ForwardModelConfig config = {});

  const ForwardModelConfig& config() const { return config_; }
  void setServoLag(double lag_s);

  // Time (s) the robot needs to move every joint from q_from to q_to (RobotModel::joints() order,
  // rad) with synchronised minimum-jerk profiles: the slowest joint sets it. Lag not included.
  double movementDuration(std::span<const double> q_from_rad,
                          std::span<const double> q_to_rad) const;

  // Time (s) a joint-space move of one arm (motor::JointMove: quintic from rest at q_from to
  // q_to, arriving with joint velocity qdot_end, rad and rad/s in chain order) needs so that every
  // joint's speed and acceleration stay within limit_fraction of its limits. The arrival speed
  // does not shrink with the duration; where it alone exceeds a limit the result is
  // max_preparation_s. At least max(at_least_s, min_preparation_s).
  double jointMoveDuration(model::Side side, const model::ArmJoints& q_from,
                           const model::ArmJoints& q_to, const model::ArmJoints& qdot_end,
                           double at_least_s = 0.0) const;

  // Time (s) the move needs on the joint path the target's IK takes, not the joint-space
  // interpolation movementDuration() assumes (near a stretched arm, around the body, or where
  // the orientation is traded, the task-space path asks far more of some joints: from the rest
  // pose the reference arm's shoulder yaw turns ~8 rad per unit of normalised time early in a
  // preparation that also turns the hand). The tracking IK is solved at path_samples points of
  // the move's minimum-jerk law, each from the previous solution (continuation, as the target
  // tracks); the joint path's speed and acceleration per unit of normalised time must stay within
  // limit_fraction of each joint's limits. The other arm is held at other_q (rad). At least
  // at_least_s, at most max_preparation_s.
  double trackedArmDuration(const ArmMove& move, const model::ArmJoints& other_q,
                            double at_least_s) const;

  // How much faster than planned (a factor >= 0) an arm may go along a planned wrist path: the
  // path's poses p_W, R_W (W; uniform samples over duration_s, >= 3 of them, the time law
  // included) tracked by the target's IK from q_start (continuation, the other arm at other_q),
  // and the joint path's speed and acceleration compared with `fraction` of each joint's limits
  // (time-scaling by k multiplies speeds by k, accelerations by k²; differences over a stencil of
  // at least 1/30 of the path, so the IK's per-sample residual does not read as acceleration).
  // Below 1: the path is already too fast for the joints. Infinite: no joint moves.
  double pathSpeedMargin(model::Side side, std::span<const Eigen::Vector3d> p_W,
                         std::span<const Eigen::Quaterniond> R_W,
                         const Eigen::Vector3d& w_orientation_H, const model::ArmJoints& q_start,
                         const model::ArmJoints& other_q, double duration_s, double fraction) const;

 private:
  // limit_fraction of arm joint j's velocity (rad/s) and acceleration (rad/s²) limits.
  std::pair<double, double> usableLimits(model::Side side, int j) const;
  // How many times too fast arm joint path q (samples h s apart) is for `fraction` of the joints'
  // velocity and acceleration limits: the largest of |q'| / v_max and √(|q''| / a_max), central
  // differences over `stride` samples (0: nothing moves).
  double timeScale(model::Side side, const std::vector<model::ArmJoints>& q, double h,
                   std::size_t stride, double fraction) const;
  const model::RobotModel* model_;
  ForwardModelConfig config_;
  std::shared_ptr<const ik::IkSolver> tracking_;
};

// Estimates the servo lag (s) from a trace: the shift that best aligns the actual wrist path with
// the reference (least squares over shifts in [0, max_lag_s] at the trace's sample spacing).
// t_s strictly increasing, equal spacing; ref and actual sampled at t_s (any number of axes,
// stored row-wise: sample i's axes at [i*axes, (i+1)*axes)).
double estimateServoLag(std::span<const double> t_s, std::span<const double> reference,
                        std::span<const double> actual, int axes, double max_lag_s = 0.5);

}  // namespace coverbal::scheduler

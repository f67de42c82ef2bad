// Feasibility of planned wrist poses against the robot model. The planner checks every planned pose
// through this interface, reports the infeasible stretches and replaces each infeasible pose by the
// checker's nearest reachable one, so nothing unreachable is silently sent.
//
// WorkspaceFeasibility is the reach/workspace-based checker: it knows the region the wrist can
// reach (sampled once from forward kinematics within the joint limits) and the torso it must stay
// out of, but not the orientation a 5-DOF arm can hold there. It is fast (no iteration), so the
// IK-based checker (ik_feasibility.hpp, the planner's default) uses it as a pre-filter between
// its IK solves.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "shared/model/robot_model.hpp"

namespace coverbal::motor {

struct FeasibilityResult {
  bool feasible = true;
  Eigen::Vector3d p_WH = Eigen::Vector3d::Zero();  // nearest reachable (the asked one if feasible)
  Eigen::Quaterniond R_WH = Eigen::Quaterniond::Identity();
  double position_error_m = 0.0;  // |asked − reachable|
  double orientation_error_rad = 0.0;
  // Infeasible only in orientation: the position is reachable and kept (p_WH, R_WH as asked).
  bool position_reachable = false;
  const char* reason = "";  // static text: "beyond reach", "inside the torso", ...
};

// One pose of a movement, for FeasibilityChecker::checkPath.
struct PoseQuery {
  Eigen::Vector3d p_WH = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WH = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_orientation_H = Eigen::Vector3d::Zero();  // frames::ArmGoal's weights
  bool key = false;  // a program boundary: always checked in full
};

class FeasibilityChecker {
 public:
  virtual ~FeasibilityChecker() = default;
  // One pose, no history: deterministic in its arguments.
  virtual FeasibilityResult check(model::Side side, const Eigen::Vector3d& p_WH,
                                  const Eigen::Quaterniond& R_WH,
                                  const Eigen::Vector3d& w_orientation_H) const = 0;
  // The poses of one continuous movement of arm `side`, in time order (out gets one result per
  // pose). The default checks each with check(); a checker may instead follow the movement (warm
  // starts) and check some poses with a cheaper test, as long as every pose it reports feasible
  // passed that test and every stretch it reports infeasible was checked in full.
  virtual void checkPath(model::Side side, const std::vector<PoseQuery>& poses,
                         std::vector<FeasibilityResult>& out) const {
    out.resize(poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i)
      out[i] = check(side, poses[i].p_WH, poses[i].R_WH, poses[i].w_orientation_H);
  }
  virtual std::string name() const = 0;
};

struct WorkspaceOptions {
  int samples = 40000;     // random configurations within the joint limits
  int latitude_bins = 24;  // workspace directions from the shoulder
  int longitude_bins = 48;
  double reach_margin_m = 0.0;      // kept from the sampled outer and inner reach
  double torso_clearance_m = 0.02;  // wrist surface to torso/head capsules
  unsigned seed = 1;                // deterministic sampling
};

class WorkspaceFeasibility final : public FeasibilityChecker {
 public:
  explicit WorkspaceFeasibility(const model::RobotModel& model,
                                const WorkspaceOptions& options = {});
  FeasibilityResult check(model::Side side, const Eigen::Vector3d& p_WH,
                          const Eigen::Quaterniond& R_WH,
                          const Eigen::Vector3d& w_orientation_H) const override;
  std::string name() const override { return "workspace (reach shell per direction, torso)"; }

 private:
  struct Bin {
    double r_min = 0.0, r_max = -1.0;  // r_max < 0: no sample in this direction
  };
  struct Obstacle {
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    double radius_m = 0.0;  // already inflated by wrist radius and clearance
  };
  int binOf(const Eigen::Vector3d& dir) const;
  Eigen::Vector3d binDirection(int bin) const;
  WorkspaceOptions options_;
  std::array<Eigen::Vector3d, 2> p_WS_;  // shoulder centres
  std::array<std::vector<Bin>, 2> bins_;
  std::array<std::vector<Obstacle>, 2> obstacles_;
};

}  // namespace coverbal::motor

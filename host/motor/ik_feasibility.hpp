// Feasibility of planned wrist poses by the real inverse kinematics: the damped-least-squares
// solver the target runs (shared/ik, IkSolver::solveArm) on the host's copy of the robot model.
//
// Position: reachable when the solver, within the joint limits (shrunk by the IK's margin) and
// out of self-collision, brings the wrist within position_tolerance_m (orientation free). If not,
// the nearest reachable position is where the solver ends (a local minimiser of the distance
// within the limits), so what is sent instead is a point the arm really reaches.
//
// Orientation, where the gesture constrains it: the *held* hand-frame components — task weight
// (frames::ArmGoal::w_orientation_H) at least held_weight_fraction of the largest; a 5-DOF arm
// cannot hold all three, so the planner marks one soft (0.1) — must be reachable within
// orientation_tolerance_rad with the wrist kept at the position (position weighted ×25). A
// shortfall is reported with position_reachable = true and the pose kept as asked: the target's
// weighted IK trades the components, and replacing the orientation would jump between branches.
// check() tests orientation always; checkPath() at its key poses (where the gesture specifies
// orientations; between them they are the planner's interpolation).
//
// Seeds. check() is stateless and deterministic: it seeds from a table of joint-limited,
// collision-free configurations sampled once at construction plus the rest pose (the ones whose
// wrist is nearest the asked pose first). checkPath() follows a movement: each solve starts from
// the previous pose's solution (what the target's tracking IK does), falling back to the table
// when a warm start does not reach the position; the IK runs on every path_stride-th pose, the
// ends and key poses, the workspace pre-filter (feasibility.hpp) on every pose (a pose it rejects
// is solved), and an unreachable stretch is solved pose by pose at its ends.
//
// The other arm is held at its rest configuration (the check is per arm; arm-arm collisions of
// two-handed gestures are the target's collision avoidance's job).
#pragma once

#include <array>
#include <numbers>
#include <vector>

#include "host/motor/feasibility.hpp"
#include "shared/ik/dls_ik.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::motor {

struct IkFeasibilityOptions {
  double position_tolerance_m = 2e-3;
  double orientation_tolerance_rad = 5.0 * std::numbers::pi / 180.0;
  double held_weight_fraction = 0.5;
  // Solver configuration for the host-side solves. The error clips are larger than the target's
  // (a static goal, no velocity limits): each iteration is close to a full Gauss-Newton step.
  ik::IkConfig ik = defaultIkConfig();
  // Seed table: random configurations within the limits, collision-free, binned by wrist
  // position in cubes of seed_cell_m.
  int seed_samples = 4000;
  double seed_cell_m = 0.08;
  int seeds_per_cell = 6;
  int attempts = 2;  // check(): table seeds tried, best first
  unsigned random_seed = 1;
  // checkPath(): poses solved by IK — every path_stride-th, the first, the last and the key ones;
  // the workspace pre-filter checks all of them.
  int path_stride = 10;
  WorkspaceOptions workspace;
  // Rest configuration of both arms (left, right), rad; empty: mid-range of the limits.
  std::vector<double> rest_left_rad, rest_right_rad;

  static ik::IkConfig defaultIkConfig() {
    ik::IkConfig c;
    c.max_position_error_m = 0.06;
    c.max_orientation_error_rad = 0.4;
    c.solve_position_tolerance_m = 2e-4;
    c.solve_orientation_tolerance_rad = 2e-3;
    c.solve_max_iterations = 120;
    // Touching is the limit here: the rest pose may sit closer to the torso than the target's
    // running clearance, and must count as reachable.
    c.collision_clearance_m = 0.0;
    return c;
  }
};

class IkFeasibility final : public FeasibilityChecker {
 public:
  // Throws MotorError for bad options, std::invalid_argument for a bad IK configuration.
  explicit IkFeasibility(const model::RobotModel& model, const IkFeasibilityOptions& options = {});
  IkFeasibility(const IkFeasibility&) = delete;  // the solver points at model_
  IkFeasibility& operator=(const IkFeasibility&) = delete;

  FeasibilityResult check(model::Side side, const Eigen::Vector3d& p_WH,
                          const Eigen::Quaterniond& R_WH,
                          const Eigen::Vector3d& w_orientation_H) const override;
  void checkPath(model::Side side, const std::vector<PoseQuery>& poses,
                 std::vector<FeasibilityResult>& out) const override;
  std::string name() const override {
    return "IK (damped least squares, joint limits, self-collision; workspace pre-filter)";
  }

  const IkFeasibilityOptions& options() const { return options_; }
  // Statistics of the last checkPath() on this thread: IK solves and their iterations.
  struct PathStats {
    int solves = 0;
    int iterations = 0;
  };
  static PathStats lastPathStats();

 private:
  struct Seed {
    model::ArmJoints q;
    Eigen::Vector3d p_WH;
    Eigen::Quaterniond R_WH;
  };
  struct Query {
    ik::ArmTarget target;                              // the plan's weights
    Eigen::Vector3d held_H = Eigen::Vector3d::Zero();  // 1: a held component
    bool orientation_held = false;
  };
  Query makeQuery(const Eigen::Vector3d& p_WH, const Eigen::Quaterniond& R_WH,
                  const Eigen::Vector3d& w_orientation_H) const;
  // Table seeds for a query, best first (at most `count`).
  int bestSeeds(model::Side side, const Query& q, int count, std::array<int, 4>& out) const;
  // One solve from data.q_arm[side]; fills r (feasible, nearest pose, errors, reason).
  // others_current: as ik::IkSolver::solveArm's (data was solved on before, for this arm only).
  void solve(model::Side side, const Query& q, bool warm, bool with_orientation, ik::IkData& data,
             FeasibilityResult& r, int& iterations, bool others_current = false) const;
  int cellOf(const Eigen::Vector3d& p) const;

  model::RobotModel model_;
  IkFeasibilityOptions options_;
  ik::IkSolver solver_;       // from table seeds
  ik::IkSolver solver_warm_;  // from a neighbouring pose's solution: fewer iterations
  ik::IkSolver solver_held_;  // held orientation from a warm start: no restarts
  WorkspaceFeasibility workspace_;
  std::array<model::ArmJoints, 2> rest_q_{};
  std::array<std::vector<Seed>, 2> seeds_;
  std::array<std::vector<std::vector<int>>, 2> cells_;  // seed indices per cube
  Eigen::Vector3d grid_min_ = Eigen::Vector3d::Zero();
  std::array<int, 3> grid_n_{};
};

}  // namespace coverbal::motor

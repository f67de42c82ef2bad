// One closed-loop, velocity-level DLS IK step for one 5-DOF arm at 1 kHz: ours
// (IkSolver::stepArm) beside Orocos KDL's ChainIkSolverVel_wdls on the same chain, in the same run
// (docs/PERFORMANCE.md, "DLS IK step").
//
// What each step does, so the two are comparable:
//   ours  stepArm: task error from the FK of the previous step, weighted task rows, selectively
//         damped solve with null-space joint-limit avoidance and posture pull, joint position
//         and velocity bounds, self-collision checks of the arm's capsule pairs (constraints only
//         when closer than the influence distance), and the FK + Jacobian + capsules of the new
//         pose.
//   KDL   ChainFkSolverPos_recursive (task error), the same twist (feed-forward + gain * clipped
//         error, our gains and clips), setWeightTS for this step's hand axes,
//         ChainIkSolverVel_wdls::CartToJnt (its own Jacobian + SVD + damped solve) and
//         q += qdot dt. No limits, no collision checks.
// The KDL chain is built from the same RobotModel chain (a fixed joint-placement segment and a
// rotating segment per joint, then the tip offset X_NT), plus a 6th dummy joint at the tip
// because KDL's wdls needs >= 6 joints; its joint-space weight is 0, so it never moves. Task:
// wrist position (weight 1) and orientation with the weights the motor planner sends for a
// pointing hand (1, 1, 0.1 on the desired hand axes x, y, z). We weight rows by
// diag(sqrt w) R_des^T; KDL needs a symmetric Mx, so it gets R_des diag(sqrt w) R_des^T, whose
// Gram matrix is the same: the same weighted least-squares problem with the same singular values.
// Damping: KDL scales one lambda by its smallest singular value, which the zero-weight dummy
// column pins at 0, so it runs at constant lambda = our floor (min_damping 0.005); ours adds
// damping only to near-singular directions. Both track the same target (the wrist pose of a
// smooth joint-space motion, so always reachable); `err_mm` (mean wrist position error before
// each step) shows they do the same job.
#include <benchmark/benchmark.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolvervel_wdls.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <cmath>
#include <vector>

#include "shared/config/hardware_config.hpp"
#include "shared/ik/dls_ik.hpp"

namespace {

using namespace coverbal;

constexpr double kDt = 1e-3;  // the 1 kHz loop

const model::RobotModel& robot() {
  static const model::RobotModel m = [] {
    const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
    return config::loadRobot(config::referenceUrdfPath(), hw);
  }();
  return m;
}

KDL::Frame toKdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  const Eigen::Vector3d p = X.translation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

// Our chain: X_WJ_i = X_WJ_{i-1} X_PJ_i Rot(axis_i, q_i), tip X_WT = X_WJ_4 X_NT.
KDL::Chain kdlArm(const model::ArmChain& ch) {
  KDL::Chain c;
  for (int i = 0; i < model::kArmDof; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), toKdl(ch.X_PJ[k])));
    const Eigen::Vector3d& ax = ch.axis_J[k];
    c.addSegment(KDL::Segment(
        KDL::Joint(KDL::Vector::Zero(), KDL::Vector(ax.x(), ax.y(), ax.z()), KDL::Joint::RotAxis),
        KDL::Frame::Identity()));
  }
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), toKdl(ch.X_NT)));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX), KDL::Frame::Identity()));  // dummy
  return c;
}

model::ArmJoints workPose() {
  model::ArmJoints q;
  q << -0.8, 0.3, 0.2, -1.5, 0.0;
  return q;
}

// The target: the wrist pose of a smooth joint-space motion around a working pose (every
// joint +-0.15 rad at 0.5..0.9 Hz), so it is always exactly reachable, with its feed-forward
// velocities J qdot; tabulated for one 10 s stretch at 1 kHz outside the timed loop.
struct Trajectory {
  static constexpr int kSteps = 10000;
  std::vector<Eigen::Vector3d> p, v, w;
  std::vector<Eigen::Quaterniond> R;
  Trajectory() {
    model::ArmData d;
    for (int k = 0; k < kSteps; ++k) {
      const double t = k * kDt;
      model::ArmJoints q = workPose(), qd;
      for (int i = 0; i < model::kArmDof; ++i) {
        const double f = 2 * 3.14159265358979 * (0.5 + 0.1 * i);
        q[i] += 0.15 * std::sin(f * t + i);
        qd[i] = 0.15 * f * std::cos(f * t + i);
      }
      model::forwardKinematicsAndJacobian(robot().arm(model::Side::kLeft), q, d);
      p.push_back(d.X_WT.translation());
      R.emplace_back(d.X_WT.linear());
      v.push_back(d.J_W.topRows<3>() * qd);
      w.push_back(d.J_W.bottomRows<3>() * qd);
    }
  }
};

// What the motor planner sends for a pointing hand (orientationWeights(kFinger), secondary 0.1).
const Eigen::Vector3d kPointingWeights(1.0, 1.0, 0.1);

const Trajectory& trajectory() {
  static const Trajectory t;
  return t;
}

void BM_DlsArmStep(benchmark::State& state) {
  const ik::IkSolver ik(robot());
  ik::IkData d(robot());
  d.q_arm[0] = workPose();
  d.q_arm[1] << 0, -0.12, 0, -0.35, 0;
  ik.updateKinematics(d);
  const Trajectory& tr = trajectory();
  ik::ArmTarget t;
  t.w_orientation_H = kPointingWeights;
  long k = 0;
  double err_sum = 0.0;
  for (auto _ : state) {
    const std::size_t j = static_cast<std::size_t>(k % Trajectory::kSteps);
    t.p_WH = tr.p[j];
    t.R_WH = tr.R[j];
    t.v_WH = tr.v[j];
    t.w_WH = tr.w[j];
    benchmark::DoNotOptimize(ik.stepArm(model::Side::kLeft, t, kDt, d));
    benchmark::DoNotOptimize(d.q_arm[0]);
    err_sum += d.arm[0].position_error_m;
    ++k;
  }
  state.counters["err_mm"] = k > 0 ? 1e3 * err_sum / static_cast<double>(k) : 0.0;
  state.counters["sigma_min"] = d.arm[0].sigma_min;
  state.counters["min_clearance_mm"] = d.arm[0].min_clearance_m * 1e3;
}
BENCHMARK(BM_DlsArmStep);

// Forearm close to the torso, target inside it: collision constraints active every step (the
// expensive case: projection onto up to 6 constraints).
void BM_DlsArmStepWithCollision(benchmark::State& state) {
  const ik::IkSolver ik(robot());
  ik::IkData d(robot());
  d.q_arm[0] << -0.3, -0.1, 0.6, -1.6, 0.0;
  d.q_arm[1] << 0, -0.12, 0, -0.35, 0;
  ik.updateKinematics(d);
  ik::ArmTarget t;
  t.p_WH = Eigen::Vector3d(0.0, 0.0, 0.25);  // inside the torso
  const model::ArmJoints q0 = d.q_arm[0];
  int k = 0;
  long constrained = 0, steps = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ik.stepArm(model::Side::kLeft, t, kDt, d));
    benchmark::DoNotOptimize(d.q_arm[0]);
    constrained += d.arm[0].active_collision_constraints > 0 ? 1 : 0;
    ++steps;
    if (++k == 100) {  // back to the start so every step does comparable work
      state.PauseTiming();
      k = 0;
      d.q_arm[0] = q0;
      ik.updateKinematics(d);
      state.ResumeTiming();
    }
  }
  state.counters["constrained_fraction"] =
      steps > 0 ? static_cast<double>(constrained) / static_cast<double>(steps) : 0.0;
  state.counters["min_clearance_mm"] = d.arm[0].min_clearance_m * 1e3;
}
BENCHMARK(BM_DlsArmStepWithCollision);

void BM_KdlWdlsArmStep(benchmark::State& state) {
  const ik::IkConfig cfg;
  const KDL::Chain chain = kdlArm(robot().arm(model::Side::kLeft));
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_wdls solver(chain, cfg.singular_threshold, 150);
  Eigen::MatrixXd Mq = Eigen::MatrixXd::Identity(6, 6);
  Mq(5, 5) = 0.0;  // the dummy joint never moves
  solver.setWeightJS(Mq);
  const model::ArmJoints qa = workPose();
  const Trajectory& tr = trajectory();
  Eigen::MatrixXd Mx = Eigen::MatrixXd::Zero(6, 6);
  Mx.topLeftCorner(3, 3).setIdentity();  // w_position = 1
  const Eigen::Vector3d sqrt_w = kPointingWeights.cwiseSqrt();
  solver.setLambda(cfg.min_damping);
  KDL::JntArray q(6), qdot(6);
  for (unsigned i = 0; i < 5; ++i) q(i) = qa[static_cast<int>(i)];
  KDL::Frame X;
  long k = 0;
  double err_sum = 0.0;
  const auto clip = [](const KDL::Vector& v, double m) {
    const double n = v.Norm();
    return n > m ? v * (m / n) : v;
  };
  for (auto _ : state) {
    const std::size_t j = static_cast<std::size_t>(k % Trajectory::kSteps);
    const Eigen::Vector3d& p = tr.p[j];
    const Eigen::Vector3d& v = tr.v[j];
    const Eigen::Vector3d& w = tr.w[j];
    // The task weighting follows the desired hand axes, as ours does (KDL needs a symmetric
    // Mx: R diag(sqrt w) R^T has the same Gram matrix, so the same weighted problem, as our
    // diag(sqrt w) R^T).
    const Eigen::Matrix3d R_des = tr.R[j].toRotationMatrix();
    Mx.bottomRightCorner(3, 3) = R_des * sqrt_w.asDiagonal() * R_des.transpose();
    solver.setWeightTS(Mx);
    const KDL::Rotation R_des_kdl(R_des(0, 0), R_des(0, 1), R_des(0, 2), R_des(1, 0), R_des(1, 1),
                                  R_des(1, 2), R_des(2, 0), R_des(2, 1), R_des(2, 2));
    fk.JntToCart(q, X);
    const KDL::Vector e_p = KDL::Vector(p.x(), p.y(), p.z()) - X.p;
    const KDL::Vector e_o = KDL::diff(X.M, R_des_kdl);
    const KDL::Twist tw(KDL::Vector(v.x(), v.y(), v.z()) +
                            cfg.position_gain_1_s * clip(e_p, cfg.max_position_error_m),
                        KDL::Vector(w.x(), w.y(), w.z()) +
                            cfg.orientation_gain_1_s * clip(e_o, cfg.max_orientation_error_rad));
    benchmark::DoNotOptimize(solver.CartToJnt(q, tw, qdot));
    for (unsigned i = 0; i < 6; ++i) q(i) += qdot(i) * kDt;
    benchmark::DoNotOptimize(q.data);
    err_sum += e_p.Norm();
    ++k;
  }
  state.counters["err_mm"] = k > 0 ? 1e3 * err_sum / static_cast<double>(k) : 0.0;
}
BENCHMARK(BM_KdlWdlsArmStep);

}  // namespace

BENCHMARK_MAIN();

#include "shared/ik/dls_ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "shared/model/capsule_distance.hpp"

namespace coverbal::ik {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Matrix5d = Eigen::Matrix<double, kArmDof, kArmDof>;
using Matrix65d = Eigen::Matrix<double, 6, kArmDof>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

bool finite3(const Eigen::Vector3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

bool validTarget(const ArmTarget& t) {
  const Eigen::Vector4d q = t.R_WH.coeffs();
  if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3])))
    return false;
  if (!(q.norm() > 1e-6)) return false;
  if (!finite3(t.p_WH) || !finite3(t.v_WH) || !finite3(t.w_WH) || !finite3(t.w_orientation_H))
    return false;
  if (!std::isfinite(t.w_position) || t.w_position < 0.0) return false;
  return t.w_orientation_H.minCoeff() >= 0.0;
}

Eigen::Vector3d clipNorm(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

double dampingSquared(const IkConfig& c, double sigma) {
  double l2 = c.min_damping * c.min_damping;
  if (sigma < c.singular_threshold) {
    const double r = sigma / c.singular_threshold;
    l2 += c.max_damping * c.max_damping * (1.0 - r * r);
  }
  return l2;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("IkConfig: " + what);
}

}  // namespace

Eigen::Vector3d orientationError(const Eigen::Quaterniond& R_des_W,
                                 const Eigen::Quaterniond& R_cur_W) {
  Eigen::Quaterniond q = R_des_W * R_cur_W.conjugate();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest way round
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();
  if (n < 1e-12) return 2.0 * v;
  return v * (2.0 * std::atan2(n, q.w()) / n);
}

IkData::IkData(const model::RobotModel& model) : robot(model) {}

IkSolver::IkSolver(const model::RobotModel& model, IkConfig config)
    : model_(&model), config_(std::move(config)) {
  const IkConfig& c = config_;
  require(c.position_gain_1_s > 0 && c.orientation_gain_1_s > 0, "gains must be > 0 (1/s)");
  require(c.max_position_error_m > 0 && c.max_orientation_error_rad > 0, "error clips must be > 0");
  require(c.min_damping > 0 && c.max_damping >= 0 && c.singular_threshold > 0,
          "min_damping and singular_threshold must be > 0, max_damping >= 0");
  require(c.joint_limit_buffer_fraction >= 0 && c.joint_limit_buffer_fraction < 0.5,
          "joint_limit_buffer_fraction must be in [0, 0.5)");
  require(c.joint_limit_gain_1_s >= 0 && c.posture_gain_1_s >= 0, "null-space gains must be >= 0");
  require(c.position_margin_rad >= 0, "position_margin_rad must be >= 0");
  require(c.velocity_scale > 0 && c.velocity_scale <= 1.0, "velocity_scale must be in (0, 1]");
  require(c.collision_clearance_m >= 0 && c.collision_influence_m > c.collision_clearance_m,
          "collision_influence_m must exceed collision_clearance_m >= 0");
  require(c.collision_approach_speed_m_s > 0, "collision_approach_speed_m_s must be > 0");
  require(c.gaze_axis_T.norm() > 0.5, "gaze_axis_T must be a unit vector");
  require(c.gaze_gain_1_s > 0, "gaze_gain_1_s must be > 0");
  require(c.solve_dt_s > 0 && c.solve_max_iterations > 0,
          "solve_dt_s and solve_max_iterations must be > 0");
  config_.gaze_axis_T.normalize();

  for (int a = 0; a < kNumArms; ++a) {
    const model::ArmChain& ch = model.arm(static_cast<Side>(a));
    const std::vector<double>& pref =
        a == 0 ? c.preferred_posture_left_rad : c.preferred_posture_right_rad;
    require(pref.empty() || pref.size() == static_cast<std::size_t>(kArmDof),
            "preferred posture needs " + std::to_string(kArmDof) + " values per arm");
    for (int i = 0; i < kArmDof; ++i) {
      const model::JointLimits& l = ch.limits[static_cast<std::size_t>(i)];
      lower_[a][i] = l.lower_rad + c.position_margin_rad;
      upper_[a][i] = l.upper_rad - c.position_margin_rad;
      require(lower_[a][i] < upper_[a][i], "position_margin_rad leaves no range for joint '" +
                                               ch.joint_names[static_cast<std::size_t>(i)] + "'");
      vmax_[a][i] = l.velocity_rad_s * c.velocity_scale;
      preferred_[a][i] =
          pref.empty() ? 0.5 * (lower_[a][i] + upper_[a][i])
                       : std::clamp(pref[static_cast<std::size_t>(i)], lower_[a][i], upper_[a][i]);
    }
  }
  for (int i = 0; i < kHeadDof; ++i) {
    const model::JointLimits& l = model.head().limits[static_cast<std::size_t>(i)];
    head_lower_[i] = l.lower_rad + c.position_margin_rad;
    head_upper_[i] = l.upper_rad - c.position_margin_rad;
    require(head_lower_[i] < head_upper_[i],
            "position_margin_rad leaves no range for a head joint");
    head_vmax_[i] = l.velocity_rad_s * c.velocity_scale;
  }

  // Capsule pairs: this arm's distal capsules against the base (torso), the head and every
  // capsule of the other arm.
  const auto& caps = model.capsules();
  for (int a = 0; a < kNumArms; ++a) {
    for (std::size_t i = 0; i < caps.size(); ++i) {
      if (caps[i].chain != a || caps[i].segment < c.first_distal_segment) continue;
      for (std::size_t j = 0; j < caps.size(); ++j) {
        const int ch = caps[j].chain;
        if (ch == a) continue;
        pairs_[a].push_back({static_cast<int>(i), static_cast<int>(j)});
      }
    }
    require(pairs_[a].size() <= static_cast<std::size_t>(kMaxCollisionPairs),
            "more than " + std::to_string(kMaxCollisionPairs) + " self-collision pairs per arm");
  }
}

void IkSolver::updateKinematics(IkData& d) const {
  for (int a = 0; a < kNumArms; ++a)
    model::forwardKinematicsAndJacobian(model_->arm(static_cast<Side>(a)), d.q_arm[a],
                                        d.robot.arm[a]);
  model::forwardKinematicsAndJacobian(model_->head(), d.q_head, d.robot.head);
  model::updateCapsules(*model_, d.robot);
}

int IkSolver::buildConstraints(Side s, double dt_s, IkData& d) const {
  (void)dt_s;
  const int a = model::index(s);
  const IkConfig& c = config_;
  const model::ArmChain& ch = model_->arm(s);
  const model::ArmData& ad = d.robot.arm[a];
  const auto& caps = model_->capsules();
  int n = 0;
  double min_clear = std::numeric_limits<double>::infinity();
  for (const Pair& p : pairs_[a]) {
    const model::CapsuleW& c1 = d.robot.capsules_W[static_cast<std::size_t>(p.self)];
    const model::CapsuleW& c2 = d.robot.capsules_W[static_cast<std::size_t>(p.other)];
    const model::SegmentClosest sc =
        model::closestPointsSegments(c1.p_WA, c1.p_WB, c2.p_WA, c2.p_WB);
    const double clearance = sc.distance_m - c1.radius_m - c2.radius_m;
    min_clear = std::min(min_clear, clearance);
    if (clearance >= c.collision_influence_m) continue;
    // Direction of separation; for touching axes fall back to the line between segment middles.
    Eigen::Vector3d nrm = sc.p1 - sc.p2;
    double len = nrm.norm();
    if (len < 1e-9) {
      nrm = 0.5 * (c1.p_WA + c1.p_WB) - 0.5 * (c2.p_WA + c2.p_WB);
      len = nrm.norm();
      if (len < 1e-9) continue;  // coincident: no usable direction this step
    }
    nrm /= len;
    CollisionConstraint& k = d.constraints[a][static_cast<std::size_t>(n)];
    const int seg = caps[static_cast<std::size_t>(p.self)].segment;
    for (int i = 0; i < kArmDof; ++i) {
      if (i > seg) {
        k.a[i] = 0.0;
        continue;
      }
      const Eigen::Vector3d z_W =
          ad.X_WJ[static_cast<std::size_t>(i)].linear() * ch.axis_J[static_cast<std::size_t>(i)];
      k.a[i] = nrm.dot(z_W.cross(sc.p1 - ad.X_WJ[static_cast<std::size_t>(i)].translation()));
    }
    k.distance_m = clearance;
    k.bound_m_s = -c.collision_approach_speed_m_s * (clearance - c.collision_clearance_m) /
                  (c.collision_influence_m - c.collision_clearance_m);
    k.capsule_self = p.self;
    k.capsule_other = p.other;
    ++n;
  }
  d.arm[a].min_clearance_m =
      pairs_[a].empty() ? std::numeric_limits<double>::infinity() : min_clear;
  return n;
}

double IkSolver::minClearance(Side s, const IkData& d) const {
  double m = std::numeric_limits<double>::infinity();
  for (const Pair& p : pairs_[model::index(s)]) {
    const model::CapsuleW& c1 = d.robot.capsules_W[static_cast<std::size_t>(p.self)];
    const model::CapsuleW& c2 = d.robot.capsules_W[static_cast<std::size_t>(p.other)];
    const model::SegmentClosest sc =
        model::closestPointsSegments(c1.p_WA, c1.p_WB, c2.p_WA, c2.p_WB);
    m = std::min(m, sc.distance_m - c1.radius_m - c2.radius_m);
  }
  return m;
}

void IkSolver::taskError(Side s, const ArmTarget& t, IkData& d, double& position_error_m,
                         double& orientation_error_rad) const {
  const int a = model::index(s);
  model::forwardKinematicsAndJacobian(model_->arm(s), d.q_arm[a], d.robot.arm[a]);
  const Eigen::Isometry3d& X = d.robot.arm[a].X_WT;
  position_error_m = (t.p_WH - X.translation()).norm();
  const Eigen::Quaterniond R_des = t.R_WH.normalized();
  const Eigen::Vector3d e_H = R_des.toRotationMatrix().transpose() *
                              orientationError(R_des, Eigen::Quaterniond(X.linear()));
  double e2 = 0.0;
  for (int i = 0; i < 3; ++i)
    if (t.w_orientation_H[i] > 0.0) e2 += e_H[i] * e_H[i];
  orientation_error_rad = std::sqrt(e2);
}

IkStatus IkSolver::stepArm(Side s, const ArmTarget& t, double dt_s, IkData& d) const {
  return stepArmImpl(s, t, dt_s, 1.0, std::numeric_limits<double>::infinity(), d);
}

IkStatus IkSolver::stepArmImpl(Side s, const ArmTarget& t, double dt_s, double velocity_scale,
                               double max_step_rad, IkData& d) const {
  const int a = model::index(s);
  const IkConfig& c = config_;
  ArmIkDiagnostics& diag = d.arm[a];
  diag = ArmIkDiagnostics{};
  ArmJoints& q = d.q_arm[a];
  d.dq_arm[a].setZero();
  if (!validTarget(t) || !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    diag.status = IkStatus::kInvalidTarget;
    return diag.status;
  }
  const model::ArmData& ad = d.robot.arm[a];
  const Eigen::Quaterniond R_des = t.R_WH.normalized();
  const Eigen::Matrix3d R_des_m = R_des.toRotationMatrix();
  const Eigen::Vector3d e_p = t.p_WH - ad.X_WT.translation();
  const Eigen::Vector3d e_o = orientationError(R_des, Eigen::Quaterniond(ad.X_WT.linear()));
  diag.position_error_m = e_p.norm();

  // Weighted task rows. Orientation rows are the error components on the desired hand axes.
  const double sw_p = std::sqrt(t.w_position);
  Eigen::Matrix3d S_o;
  int active_rows = t.w_position > 0.0 ? 3 : 0;
  double eo2 = 0.0;
  const Eigen::Vector3d e_oH = R_des_m.transpose() * e_o;
  for (int i = 0; i < 3; ++i) {
    S_o.row(i) =
        std::sqrt(c.orientation_task_scale * t.w_orientation_H[i]) * R_des_m.col(i).transpose();
    if (t.w_orientation_H[i] > 0.0) {
      ++active_rows;
      eo2 += e_oH[i] * e_oH[i];
    }
  }
  diag.orientation_error_rad = std::sqrt(eo2);
  Matrix65d A;
  A.topRows<3>() = sw_p * ad.J_W.topRows<3>();
  A.bottomRows<3>() = S_o * ad.J_W.bottomRows<3>();
  Vector6d b;
  b.head<3>() = sw_p * (t.v_WH + c.position_gain_1_s * clipNorm(e_p, c.max_position_error_m));
  b.tail<3>() =
      S_o * (t.w_WH + c.orientation_gain_1_s * clipNorm(e_o, c.max_orientation_error_rad));

  // Secondary joint velocity: joint-limit buffers and the posture pull.
  ArmJoints z, lo_rate, hi_rate;
  for (int i = 0; i < kArmDof; ++i) {
    const double lo = lower_[a][i], hi = upper_[a][i];
    const double buf = c.joint_limit_buffer_fraction * (hi - lo);
    double zi = c.posture_gain_1_s * (preferred_[a][i] - q[i]);
    if (q[i] > hi - buf) zi -= c.joint_limit_gain_1_s * (q[i] - (hi - buf));
    if (q[i] < lo + buf) zi += c.joint_limit_gain_1_s * ((lo + buf) - q[i]);
    z[i] = zi;
    // Rate bounds that keep q within [lo, hi]; a joint already outside may not go further out.
    lo_rate[i] = std::min((lo - q[i]) / dt_s, 0.0);
    hi_rate[i] = std::max((hi - q[i]) / dt_s, 0.0);
  }

  // Selectively damped solve: with A^T A = V diag(mu) V^T,
  //   dq = sum_i v_i (v_i^T A^T b + lambda_i^2 v_i^T z) / (mu_i + lambda_i^2),
  // lambda_i from sigma_i = sqrt(mu_i): only directions near singular are damped, so the
  // others converge at full rate, and z passes unchanged through the task's null space.
  // Joints that would cross their bounds are fixed there (their column removed, z_i := the
  // fixed rate) and the rest is solved again.
  std::array<bool, kArmDof> fixed{};
  ArmJoints dq_fixed = ArmJoints::Zero();
  ArmJoints dq = ArmJoints::Zero();
  Matrix65d A_f = A;
  Eigen::SelfAdjointEigenSolver<Matrix5d> es;
  const int k = std::min(active_rows, kArmDof);
  for (int pass = 0; pass <= kArmDof; ++pass) {
    Vector6d b_f = b;
    ArmJoints z_f = z;
    for (int i = 0; i < kArmDof; ++i)
      if (fixed[static_cast<std::size_t>(i)]) {
        b_f -= A.col(i) * dq_fixed[i];
        A_f.col(i).setZero();
        z_f[i] = dq_fixed[i];
      }
    es.compute(A_f.transpose() * A_f, Eigen::ComputeEigenvectors);
    const ArmJoints g = es.eigenvectors().transpose() * (A_f.transpose() * b_f);
    const ArmJoints gz = es.eigenvectors().transpose() * z_f;
    ArmJoints y;
    for (int i = 0; i < kArmDof; ++i) {
      const double mu = std::max(0.0, es.eigenvalues()[i]);
      const double l2 = dampingSquared(c, std::sqrt(mu));
      y[i] = (g[i] + l2 * gz[i]) / (mu + l2);
    }
    dq = es.eigenvectors() * y;
    if (pass == 0) {
      // Reported: the smallest singular value the task can have nonzero, the k-th largest,
      // k = min(active rows, dof) (zero-weight rows contribute structural zeros).
      const double sigma = k > 0 ? std::sqrt(std::max(0.0, es.eigenvalues()[kArmDof - k])) : 0.0;
      diag.sigma_min = sigma;
      diag.damping = std::sqrt(dampingSquared(c, sigma));
    }
    bool any = false;
    for (int i = 0; i < kArmDof; ++i) {
      if (fixed[static_cast<std::size_t>(i)]) continue;
      if (dq[i] < lo_rate[i] || dq[i] > hi_rate[i]) {
        fixed[static_cast<std::size_t>(i)] = true;
        dq_fixed[i] = std::clamp(dq[i], lo_rate[i], hi_rate[i]);
        any = true;
      }
    }
    if (!any) break;
  }
  for (int i = 0; i < kArmDof; ++i) diag.fixed_joints += fixed[static_cast<std::size_t>(i)] ? 1 : 0;

  // Uniform scaling to the velocity limits (and the per-step cap of the host-side solve).
  // Done before the collision projection, so the projection corrects the motion actually made.
  double scale = 1.0;
  ArmJoints vlim;
  for (int i = 0; i < kArmDof; ++i) {
    vlim[i] = std::min(vmax_[a][i] * velocity_scale, max_step_rad / dt_s);
    const double m = std::abs(dq[i]);
    if (m > vlim[i]) scale = std::min(scale, vlim[i] / m);
  }
  dq *= scale;
  diag.velocity_scale = scale;

  // Self-collision: project dq onto {a . dq >= bound} cyclically, in the metric
  // A^T A + mu^2 I: the correction prefers directions that leave the task alone, while mu keeps
  // it from turning into large null-space motion. A correction that pushes a joint against its
  // box (velocity or position bound) fixes that joint and the projection is repeated without it.
  const int nc = buildConstraints(s, dt_s, d);
  if (nc > 0) {
    constexpr double kMu2 = 0.01;
    std::array<ArmJoints, kMaxCollisionPairs> w, am;  // am: rows with fixed joints masked
    std::array<double, kMaxCollisionPairs> denom{};
    for (int round = 0; round < 3; ++round) {
      Matrix5d Mp = A_f.transpose() * A_f;
      for (int i = 0; i < kArmDof; ++i)
        if (fixed[static_cast<std::size_t>(i)]) {
          Mp.row(i).setZero();
          Mp.col(i).setZero();
        }
      Mp.diagonal().array() += kMu2;
      const Eigen::LLT<Matrix5d> lp(Mp);
      for (int j = 0; j < nc; ++j) {
        const std::size_t js = static_cast<std::size_t>(j);
        am[js] = d.constraints[a][js].a;
        for (int i = 0; i < kArmDof; ++i)
          if (fixed[static_cast<std::size_t>(i)]) am[js][i] = 0.0;
        w[js] = lp.solve(am[js]);
        denom[js] = am[js].dot(w[js]);
      }
      for (int sweep = 0; sweep < 8; ++sweep) {
        bool moved = false;
        for (int j = 0; j < nc; ++j) {
          const CollisionConstraint& k2 = d.constraints[a][static_cast<std::size_t>(j)];
          const double r = k2.bound_m_s - k2.a.dot(dq);  // fixed joints' dq is final
          if (r > 1e-12 && denom[static_cast<std::size_t>(j)] > 1e-12) {
            dq += w[static_cast<std::size_t>(j)] * (r / denom[static_cast<std::size_t>(j)]);
            moved = true;
            diag.active_collision_constraints = nc;
          }
        }
        if (!moved) break;
      }
      bool clamped = false;
      for (int i = 0; i < kArmDof; ++i) {
        const double c2 =
            std::clamp(dq[i], std::max(lo_rate[i], -vlim[i]), std::min(hi_rate[i], vlim[i]));
        if (c2 != dq[i]) {
          dq[i] = c2;
          fixed[static_cast<std::size_t>(i)] = true;
          clamped = true;
        }
      }
      if (!clamped) break;
    }
  }
  // Final box (no-op unless the last round still clamped).
  for (int i = 0; i < kArmDof; ++i)
    dq[i] = std::clamp(dq[i], std::max(lo_rate[i], -vlim[i]), std::min(hi_rate[i], vlim[i]));

  for (int i = 0; i < kArmDof; ++i)
    q[i] =
        std::clamp(q[i] + dq[i] * dt_s, std::min(lower_[a][i], q[i]), std::max(upper_[a][i], q[i]));
  d.dq_arm[a] = dq;
  model::forwardKinematicsAndJacobian(model_->arm(s), q, d.robot.arm[a]);
  model::updateCapsules(*model_, d.robot);

  if (diag.active_collision_constraints > 0)
    diag.status = IkStatus::kCollisionLimited;
  else if (diag.fixed_joints > 0)
    diag.status = IkStatus::kJointLimited;
  else if (scale < 1.0)
    diag.status = IkStatus::kVelocityLimited;
  else
    diag.status = IkStatus::kOk;
  return diag.status;
}

IkStatus IkSolver::stepHead(const GazeTarget& g, double dt_s, IkData& d) const {
  d.dq_head.setZero();
  if (!g.active) return IkStatus::kOk;
  if (!finite3(g.p_WG) || !(dt_s > 0.0) || !std::isfinite(dt_s)) return IkStatus::kInvalidTarget;
  const IkConfig& c = config_;
  model::HeadData& hd = d.robot.head;
  model::forwardKinematicsAndJacobian(model_->head(), d.q_head, hd);
  const Eigen::Vector3d a_W = hd.X_WT.linear() * c.gaze_axis_T;
  const Eigen::Vector3d to = g.p_WG - hd.X_WT.translation();
  const double dist = to.norm();
  if (dist < 1e-6) return IkStatus::kOk;  // target at the eye point: any direction will do
  const Eigen::Vector3d dir = to / dist;
  const Eigen::Vector3d ax = a_W.cross(dir);
  const double sn = ax.norm(), cs = a_W.dot(dir);
  const double angle = std::atan2(sn, cs);
  d.gaze_error_rad = angle;
  Eigen::Vector3d omega;
  if (sn > 1e-9)
    omega = ax * (std::min(angle, c.max_orientation_error_rad) / sn);
  else if (cs < 0.0)
    omega = hd.J_W.block<3, 1>(3, 0) * c.max_orientation_error_rad;  // behind: turn the first axis
  else
    omega.setZero();
  omega *= c.gaze_gain_1_s;
  // Rolling about the gaze axis does not change where the head looks: drop that component.
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a_W * a_W.transpose();
  const Eigen::Matrix<double, 3, kHeadDof> J = P * hd.J_W.bottomRows<3>();
  Eigen::Matrix2d M = J.transpose() * J;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M, Eigen::EigenvaluesOnly);
  const double lambda2 = dampingSquared(c, std::sqrt(std::max(0.0, es.eigenvalues()[0])));
  M.diagonal().array() += lambda2;
  HeadJoints dq = M.ldlt().solve(J.transpose() * omega);
  double scale = 1.0;
  for (int i = 0; i < kHeadDof; ++i) {
    dq[i] = std::clamp(dq[i], std::min((head_lower_[i] - d.q_head[i]) / dt_s, 0.0),
                       std::max((head_upper_[i] - d.q_head[i]) / dt_s, 0.0));
    if (std::abs(dq[i]) > head_vmax_[i]) scale = std::min(scale, head_vmax_[i] / std::abs(dq[i]));
  }
  dq *= scale;
  for (int i = 0; i < kHeadDof; ++i)
    d.q_head[i] = std::clamp(d.q_head[i] + dq[i] * dt_s, std::min(head_lower_[i], d.q_head[i]),
                             std::max(head_upper_[i], d.q_head[i]));
  d.dq_head = dq;
  model::forwardKinematicsAndJacobian(model_->head(), d.q_head, hd);
  model::updateCapsules(*model_, d.robot);
  return scale < 1.0 ? IkStatus::kVelocityLimited : IkStatus::kOk;
}

SolveResult IkSolver::solveArm(Side s, const ArmTarget& target, IkData& d) const {
  SolveResult r;
  ArmTarget t = target;
  t.v_WH.setZero();  // a static goal
  t.w_WH.setZero();
  if (!validTarget(t)) {
    r.last_status = IkStatus::kInvalidTarget;
    return r;
  }
  updateKinematics(d);
  const IkConfig& c = config_;
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (r.iterations = 0; r.iterations < c.solve_max_iterations; ++r.iterations) {
    taskError(s, t, d, r.position_error_m, r.orientation_error_rad);
    if ((t.w_position <= 0.0 || r.position_error_m <= c.solve_position_tolerance_m) &&
        r.orientation_error_rad <= c.solve_orientation_tolerance_rad) {
      r.converged = true;
      break;
    }
    // Stalled (unreachable, limits, collision): stop once 50 iterations bring no 0.1% progress.
    const double cost = r.position_error_m + 0.1 * r.orientation_error_rad;
    if (cost < best * 0.999) {
      best = cost;
      since_best = 0;
    } else if (++since_best > 50) {
      break;
    }
    r.last_status = stepArmImpl(s, t, c.solve_dt_s, 1e9, 0.2, d);
  }
  updateKinematics(d);
  r.min_clearance_m = minClearance(s, d);
  return r;
}

}  // namespace coverbal::ik

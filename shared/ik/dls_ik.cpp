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

// LDL^T of G + shift I for a symmetric 5x5 matrix G (lower triangle read): unit lower L
// (strictly lower part written) and pivots D. Returns false at the first pivot that is not > 0,
// i.e. iff G + shift I is not positive definite. No square roots; fixed bounds, fully unrolled.
inline __attribute__((always_inline)) bool ldlt5(const Matrix5d& G, double shift,
                                                 double (&L)[kArmDof][kArmDof],
                                                 double (&D)[kArmDof], double (&inv_d)[kArmDof]) {
#pragma GCC unroll 5
  for (int j = 0; j < kArmDof; ++j) {
    double d = G(j, j) + shift;
#pragma GCC unroll 5
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k] * D[k];
    if (!(d > 0.0)) return false;
    D[j] = d;
    inv_d[j] = 1.0 / d;
#pragma GCC unroll 5
    for (int i = j + 1; i < kArmDof; ++i) {
      double v = G(i, j);
#pragma GCC unroll 5
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * D[k];
      L[i][j] = v * inv_d[j];
    }
  }
  return true;
}

// True when every singular value of A that is not a structural zero is >= sqrt(threshold2).
// Structural zeros come from the zero rows of zero-weight task components (row_on false) and the
// zeroed columns of fixed joints (col_on false); the rest is the compact R x C matrix A_rc, whose
// min(R, C) singular values are the square roots of the eigenvalues of the smaller Gram matrix
// (A_rc A_rc^T, or A_rc^T A_rc = AtA restricted to the free joints). All of them are >= the
// threshold iff Gram - threshold2 I is positive definite, which an unpivoted Cholesky decides
// (n <= 5; fixed arrays, no allocation).
bool relevantSingularValuesAbove(const Matrix65d& A, const Matrix5d& AtA,
                                 const std::array<bool, 6>& row_on,
                                 const std::array<bool, kArmDof>& col_on, double threshold2) {
  int nr = 0, nc = 0;
  for (int i = 0; i < 6; ++i) nr += row_on[static_cast<std::size_t>(i)] ? 1 : 0;
  for (int j = 0; j < kArmDof; ++j) nc += col_on[static_cast<std::size_t>(j)] ? 1 : 0;
  if (nc == kArmDof && nr >= kArmDof) {
    // The common case (no fixed joint, >= 5 weighted rows): the Gram matrix is AtA itself.
    double L[kArmDof][kArmDof], D[kArmDof], inv_d[kArmDof];
    return ldlt5(AtA, -threshold2, L, D, inv_d);
  }
  std::array<int, 6> rows{};
  std::array<int, kArmDof> cols{};
  nr = nc = 0;
  for (int i = 0; i < 6; ++i)
    if (row_on[static_cast<std::size_t>(i)]) rows[static_cast<std::size_t>(nr++)] = i;
  for (int j = 0; j < kArmDof; ++j)
    if (col_on[static_cast<std::size_t>(j)]) cols[static_cast<std::size_t>(nc++)] = j;
  const bool by_rows = nr < nc;
  const int n = by_rows ? nr : nc;
  double L[kArmDof][kArmDof];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      if (by_rows) {
        double g = 0.0;
        for (int k = 0; k < nc; ++k)
          g += A(rows[static_cast<std::size_t>(i)], cols[static_cast<std::size_t>(k)]) *
               A(rows[static_cast<std::size_t>(j)], cols[static_cast<std::size_t>(k)]);
        L[i][j] = g;
      } else {
        L[i][j] = AtA(cols[static_cast<std::size_t>(i)], cols[static_cast<std::size_t>(j)]);
      }
    }
  // LDL^T of Gram - threshold2 I: positive definite iff every pivot is > 0 (no square roots).
  double inv_d[kArmDof];
  for (int j = 0; j < n; ++j) {
    double d = L[j][j] - threshold2;
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k] * L[k][k];
    if (!(d > 0.0)) return false;
    L[j][j] = d;
    inv_d[j] = 1.0 / d;
    for (int i = j + 1; i < n; ++i) {
      double v = L[i][j];
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * L[k][k];
      L[i][j] = v * inv_d[j];
    }
  }
  return true;
}

// Solves (M + shift I) x = r for symmetric M with M + shift I positive definite (here
// A^T A + lambda^2 I, lambda > 0) by LDL^T: fixed size, no square roots; much cheaper than a
// general LLT.
ArmJoints spdSolve(const Matrix5d& M, double shift, const ArmJoints& r) {
  double L[kArmDof][kArmDof], D[kArmDof], inv_d[kArmDof];
  // Cannot fail for M + shift I >= lambda^2 I; a NaN in M would: no motion then.
  if (!ldlt5(M, shift, L, D, inv_d)) return ArmJoints::Zero();
  double y[kArmDof];
#pragma GCC unroll 5
  for (int i = 0; i < kArmDof; ++i) {
    double v = r[i];
#pragma GCC unroll 5
    for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
    y[i] = v;
  }
  ArmJoints x;
#pragma GCC unroll 5
  for (int i = kArmDof - 1; i >= 0; --i) {
    double v = y[i] * inv_d[i];
#pragma GCC unroll 5
    for (int k = i + 1; k < kArmDof; ++k) v -= L[k][i] * x[k];
    x[i] = v;
  }
  return x;
}

// The selectively damped solve (the near-singular case), from the eigendecomposition
// M1 = A1_f^T A1_f = V diag(mu) V^T and lambda_i from sigma_i = sqrt(mu_i):
//   (M + V diag(lambda^2) V^T) dq = r + V diag(lambda^2) V^T z,   M = A_f^T A_f, r = A_f^T b_f;
// when M = M1 (same) V diagonalises both and dq = sum_i v_i (v_i^T r + lambda_i^2 v_i^T z) /
// (mu_i + lambda_i^2). Reports sigma_min and damping in diag when given. Out of line: it is the
// rare path and several times the size of the rest of the step.
__attribute__((noinline)) ArmJoints selectivelyDampedSolve(const IkConfig& c, const Matrix5d& M,
                                                           const Matrix5d& M1, bool same,
                                                           const ArmJoints& r, const ArmJoints& z,
                                                           int k, ArmIkDiagnostics* diag) {
  const Eigen::SelfAdjointEigenSolver<Matrix5d> es(M1, Eigen::ComputeEigenvectors);
  const Matrix5d& V = es.eigenvectors();
  ArmJoints l2;
  for (int i = 0; i < kArmDof; ++i)
    l2[i] = dampingSquared(c, std::sqrt(std::max(0.0, es.eigenvalues()[i])));
  if (diag != nullptr) {
    // Reported: the smallest singular value the task can have nonzero, the k-th largest,
    // k = min(active rows, dof) (zero-weight rows contribute structural zeros).
    const double sigma = k > 0 ? std::sqrt(std::max(0.0, es.eigenvalues()[kArmDof - k])) : 0.0;
    diag->sigma_min = sigma;
    diag->damping = std::sqrt(dampingSquared(c, sigma));
  }
  const ArmJoints gz = V.transpose() * z;
  if (same) {
    const ArmJoints g = V.transpose() * r;
    ArmJoints y;
    for (int i = 0; i < kArmDof; ++i) {
      const double mu = std::max(0.0, es.eigenvalues()[i]);
      y[i] = (g[i] + l2[i] * gz[i]) / (mu + l2[i]);
    }
    return V * y;
  }
  const Matrix5d D = V * l2.asDiagonal() * V.transpose();  // >= min_damping^2 I
  const Matrix5d K = M + D;
  return spdSolve(K, 0.0, r + V * l2.cwiseProduct(gz));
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
  const double w = q.w();  // >= 0
  if (n < 1e-3 * w) {
    // Small angle (the tracking case): atan2(n, w) / n = atan(x) / (x w), x = n / w <= 1e-3, by
    // its series; the first omitted term is x^8 / 9 < 1.2e-25 relative, far below rounding,
    // so this equals the atan2 below to the last bit or two, at a fraction of the cost.
    const double x2 = (n / w) * (n / w);
    return v * (2.0 / w * (1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 * (1.0 / 7.0)))));
  }
  return v * (2.0 * std::atan2(n, w) / n);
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
  require(c.solve_restarts >= 0 && c.solve_restarts <= 4, "solve_restarts must be in 0..4");
  config_.gaze_axis_T.normalize();
  require(c.collision_reference_radius_m >= 0, "collision_reference_radius_m must be >= 0");
  if (c.collision_reference_radius_m > 0) {
    double thinnest = std::numeric_limits<double>::infinity();
    for (const model::Capsule& k : model.capsules())
      if ((k.chain == 0 || k.chain == 1) && k.segment >= c.first_distal_segment && k.radius_m > 0.0)
        thinnest = std::min(thinnest, k.radius_m);
    if (std::isfinite(thinnest)) {  // a body without arm capsules keeps the values as given
      const double scale = thinnest / c.collision_reference_radius_m;
      config_.collision_clearance_m *= scale;
      config_.collision_influence_m *= scale;
    }
  }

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
  for (const model::Capsule& cap : caps)
    capsule_reach_.push_back(0.5 * (cap.p_FB - cap.p_FA).norm() + cap.radius_m);
  for (int a = 0; a < kNumArms; ++a) {
    for (std::size_t i = 0; i < caps.size(); ++i)
      if (caps[i].chain == a) arm_capsules_[a].push_back(static_cast<int>(i));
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
    for (std::size_t j = 0; j < pairs_[a].size(); ++j) {
      pair_reach_[a][j] = capsule_reach_[static_cast<std::size_t>(pairs_[a][j].self)] +
                          capsule_reach_[static_cast<std::size_t>(pairs_[a][j].other)];
      for (int e = 0; e < 2; ++e) {
        const int ci = e == 0 ? pairs_[a][j].self : pairs_[a][j].other;
        auto it = std::find(pair_capsules_[a].begin(), pair_capsules_[a].end(), ci);
        if (it == pair_capsules_[a].end()) {
          require(pair_capsules_[a].size() < static_cast<std::size_t>(kMaxPairCapsules),
                  "more than " + std::to_string(kMaxPairCapsules) +
                      " capsules in self-collision pairs per arm");
          pair_capsules_[a].push_back(ci);
          it = pair_capsules_[a].end() - 1;
        }
        pair_slots_[a][j][static_cast<std::size_t>(e)] =
            static_cast<std::uint8_t>(it - pair_capsules_[a].begin());
      }
    }
  }
}

void IkSolver::updateKinematics(IkData& d) const {
  for (int a = 0; a < kNumArms; ++a)
    model::forwardKinematicsAndJacobian(model_->arm(static_cast<Side>(a)), d.q_arm[a],
                                        d.robot.arm[a]);
  model::forwardKinematicsAndJacobian(model_->head(), d.q_head, d.robot.head);
  model::updateCapsules(*model_, d.robot);
}

void IkSolver::updateArmKinematics(Side s, IkData& d) const {
  const int a = model::index(s);
  model::forwardKinematicsAndJacobian(model_->arm(s), d.q_arm[a], d.robot.arm[a]);
  // Only this arm's capsules moved (same formula as model::updateCapsules).
  const auto& caps = model_->capsules();
  for (const int ci : arm_capsules_[a]) {
    const model::Capsule& cap = caps[static_cast<std::size_t>(ci)];
    model::CapsuleW& w = d.robot.capsules_W[static_cast<std::size_t>(ci)];
    const Eigen::Isometry3d& X_WF = d.robot.arm[a].X_WJ[static_cast<std::size_t>(cap.segment)];
    w.p_WA = X_WF * cap.p_FA;
    w.p_WB = X_WF * cap.p_FB;
  }
}

int IkSolver::buildConstraints(Side s, double dt_s, IkData& d) const {
  (void)dt_s;
  const int a = model::index(s);
  const IkConfig& c = config_;
  const model::ArmChain& ch = model_->arm(s);
  const model::ArmData& ad = d.robot.arm[a];
  const auto& caps = model_->capsules();
  const std::vector<Pair>& pairs = pairs_[a];
  const int np = static_cast<int>(pairs.size());
  // Cheap exact lower bound of each pair's clearance: |m1 - m2| - reach1 - reach2 (m: segment
  // middle, reach: half length + radius). Only pairs whose bound is below the influence distance
  // can constrain; they are computed in pair order (the projection below is order-dependent).
  // In free space no segment distance is computed at all.
  // Twice each involved capsule's middle, once per capsule rather than per pair.
  std::array<Eigen::Vector3d, kMaxPairCapsules> m2;
  const std::vector<int>& involved = pair_capsules_[a];
  for (std::size_t u = 0; u < involved.size(); ++u) {
    const model::CapsuleW& cw = d.robot.capsules_W[static_cast<std::size_t>(involved[u])];
    m2[u] = cw.p_WA + cw.p_WB;
  }
  std::array<double, kMaxCollisionPairs> lower;
  for (int j = 0; j < np; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    const std::array<std::uint8_t, 2>& slot = pair_slots_[a][js];
    lower[js] = 0.5 * (m2[slot[0]] - m2[slot[1]]).norm() - pair_reach_[a][js];
  }
  int n = 0;
  double min_clear = std::numeric_limits<double>::infinity();
  for (int j = 0; j < np; ++j) {
    if (!(lower[static_cast<std::size_t>(j)] < c.collision_influence_m)) {
      // Cannot constrain. The reported minimum is thus exact below the influence distance and a
      // lower bound (>= collision_influence_m) above it (minClearance() is exact).
      min_clear = std::min(min_clear, lower[static_cast<std::size_t>(j)]);
      continue;
    }
    const Pair& p = pairs[static_cast<std::size_t>(j)];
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
  d.arm[a].min_clearance_m = pairs.empty() ? std::numeric_limits<double>::infinity() : min_clear;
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
  taskErrorAtFk(s, t, d, position_error_m, orientation_error_rad);
}

void IkSolver::taskErrorAtFk(Side s, const ArmTarget& t, const IkData& d, double& position_error_m,
                             double& orientation_error_rad) const {
  const Eigen::Isometry3d& X = d.robot.arm[model::index(s)].X_WT;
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
  return stepArmImpl(s, t, dt_s, 1.0, std::numeric_limits<double>::infinity(), false, d);
}

IkStatus IkSolver::stepArmImpl(Side s, const ArmTarget& t, double dt_s, double velocity_scale,
                               double max_step_rad, bool polish, IkData& d) const {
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

  // Weighted task rows. Orientation rows are the error components on the desired hand axes,
  // weighted by the frame (sqrt w_orientation_H) and by sqrt(orientation_task_scale): A =
  // [A_p; sqrt(rho) A1_o], b = [b_p; sqrt(rho) b1_o]. A1 = [A_p; A1_o] (the frame's weights
  // alone) is what the singularity test and the selective damping look at (see below).
  const double rho = c.orientation_task_scale;
  const double sw_p = std::sqrt(t.w_position);
  Eigen::Matrix3d S_o;
  int active_rows = t.w_position > 0.0 ? 3 : 0;
  double eo2 = 0.0;
  const Eigen::Vector3d e_oH = R_des_m.transpose() * e_o;
  for (int i = 0; i < 3; ++i) {
    S_o.row(i) = std::sqrt(t.w_orientation_H[i]) * R_des_m.col(i).transpose();
    if (t.w_orientation_H[i] > 0.0) {
      ++active_rows;
      eo2 += e_oH[i] * e_oH[i];
    }
  }
  diag.orientation_error_rad = std::sqrt(eo2);
  Matrix65d A1;
  A1.topRows<3>() = sw_p * ad.J_W.topRows<3>();
  A1.bottomRows<3>() = S_o * ad.J_W.bottomRows<3>();
  Vector6d b1;
  b1.head<3>() = sw_p * (t.v_WH + c.position_gain_1_s * clipNorm(e_p, c.max_position_error_m));
  b1.tail<3>() =
      S_o * (t.w_WH + c.orientation_gain_1_s * clipNorm(e_o, c.max_orientation_error_rad));

  // Secondary joint velocity: joint-limit buffers and the posture pull.
  const double inv_dt = 1.0 / dt_s;
  ArmJoints z, lo_rate, hi_rate;
  for (int i = 0; i < kArmDof; ++i) {
    const double lo = lower_[a][i], hi = upper_[a][i];
    const double buf = c.joint_limit_buffer_fraction * (hi - lo);
    double zi = c.posture_gain_1_s * (preferred_[a][i] - q[i]);
    if (q[i] > hi - buf) zi -= c.joint_limit_gain_1_s * (q[i] - (hi - buf));
    if (q[i] < lo + buf) zi += c.joint_limit_gain_1_s * ((lo + buf) - q[i]);
    z[i] = polish ? 0.0 : zi;
    // Rate bounds that keep q within [lo, hi]; a joint already outside may not go further out.
    lo_rate[i] = std::min((lo - q[i]) * inv_dt, 0.0);
    hi_rate[i] = std::max((hi - q[i]) * inv_dt, 0.0);
  }

  // Selectively damped solve: with A1^T A1 = V diag(mu) V^T,
  //   min ||A dq - b||^2 + sum_i lambda_i^2 (v_i . (dq - z))^2,
  // lambda_i from sigma_i = sqrt(mu_i): only directions near singular are damped, so the
  // others converge at full rate, and z passes unchanged through the task's null space. The
  // singular values are those of A1, the task without orientation_task_scale: a scaled row block
  // scales its right-hand side alike, so how close the step is to blowing up does not depend on
  // the scale; the threshold thus stays relative to the task weights (the controller's tracking
  // scale of 0.02 would otherwise put its orientation rows below the threshold at every posture).
  // With rho = 1 (A1 = A) this is the classic selectively damped least squares,
  //   dq = sum_i v_i (v_i^T A^T b + lambda_i^2 v_i^T z) / (mu_i + lambda_i^2).
  // Joints that would cross their bounds are fixed there (their column removed, z_i := the
  // fixed rate) and the rest is solved again.
  // Fast path (the common, well-conditioned case): when every singular value of A1 that is not a
  // structural zero (zero-weight rows, fixed joints) is >= singular_threshold, every lambda_i is
  // min_damping except on the structural zeros (fixed joints: their step is dq_fixed whatever
  // lambda_i is). The solution is then exactly dq = (A^T A + min_damping^2 I)^-1 (A^T b +
  // min_damping^2 z): one 5x5 LDL^T solve instead of an eigendecomposition.
  std::array<bool, 6> row_on{};
  for (int i = 0; i < 3; ++i) {
    row_on[static_cast<std::size_t>(i)] = t.w_position > 0.0;
    row_on[static_cast<std::size_t>(3 + i)] = t.w_orientation_H[i] > 0.0;
  }
  const double thr2 = c.singular_threshold * c.singular_threshold;
  const double l2_min = c.min_damping * c.min_damping;
  std::array<bool, kArmDof> fixed{};
  ArmJoints dq_fixed = ArmJoints::Zero();
  ArmJoints dq = ArmJoints::Zero();
  // Gram matrices and A^T b once, from the position and orientation blocks (A^T A = P + rho O,
  // A1^T A1 = P + O); a pass with fixed joints derives its own from them (the fixed columns
  // zeroed, their motion moved to the right-hand side), equal to forming them from the reduced A
  // up to rounding.
  Matrix5d AtA, G1;
  const double* col = A1.data();  // column-major, 6 rows: column i at col + 6 i
#pragma GCC unroll 5
  for (int j = 0; j < kArmDof; ++j)
#pragma GCC unroll 5
    for (int i = j; i < kArmDof; ++i) {
      const double* ci = col + 6 * i;
      const double* cj = col + 6 * j;
      const double gp = ci[0] * cj[0] + ci[1] * cj[1] + ci[2] * cj[2];
      const double go = ci[3] * cj[3] + ci[4] * cj[4] + ci[5] * cj[5];
      AtA(i, j) = AtA(j, i) = gp + rho * go;
      G1(i, j) = G1(j, i) = gp + go;
    }
  const ArmJoints Atb = A1.topRows<3>().transpose() * b1.head<3>() +
                        rho * (A1.bottomRows<3>().transpose() * b1.tail<3>());
  Matrix5d M = AtA, M1 = G1;  // of the free joints (fixed rows/columns zero)
  const int k = std::min(active_rows, kArmDof);
  int nfixed = 0;
  for (int pass = 0; pass <= kArmDof; ++pass) {
    ArmJoints r = Atb;  // A_f^T b_f
    ArmJoints z_f = z;
    std::array<bool, kArmDof> col_on{};
    col_on.fill(true);
    if (nfixed > 0) {
      M = AtA;
      M1 = G1;
      for (int i = 0; i < kArmDof; ++i) {
        if (!fixed[static_cast<std::size_t>(i)]) continue;
        col_on[static_cast<std::size_t>(i)] = false;
        z_f[i] = dq_fixed[i];
        r -= AtA.col(i) * dq_fixed[i];
      }
      for (int i = 0; i < kArmDof; ++i)
        if (fixed[static_cast<std::size_t>(i)]) {
          M.row(i).setZero();
          M.col(i).setZero();
          M1.row(i).setZero();
          M1.col(i).setZero();
          r[i] = 0.0;
        }
    }
    // Polish (solveArm near its goal): uniform min_damping, no selective damping.
    if (polish || relevantSingularValuesAbove(A1, M1, row_on, col_on, thr2)) {
      dq = spdSolve(M, l2_min, r + l2_min * z_f);
      if (pass == 0) {
        // Not computed on this path: every relevant singular value is >= the threshold.
        diag.sigma_min = k > 0 ? c.singular_threshold : 0.0;
        diag.damping = c.min_damping;
        ++d.fast_solves[static_cast<std::size_t>(a)];
      }
    } else {
      dq = selectivelyDampedSolve(c, M, M1, rho == 1.0, r, z_f, k, pass == 0 ? &diag : nullptr);
      if (pass == 0) ++d.decomposition_solves[static_cast<std::size_t>(a)];
    }
    bool any = false;
    for (int i = 0; i < kArmDof; ++i) {
      if (fixed[static_cast<std::size_t>(i)]) continue;
      if (dq[i] < lo_rate[i] || dq[i] > hi_rate[i]) {
        fixed[static_cast<std::size_t>(i)] = true;
        dq_fixed[i] = std::clamp(dq[i], lo_rate[i], hi_rate[i]);
        any = true;
        ++nfixed;
      }
    }
    if (!any) break;
  }
  for (int i = 0; i < kArmDof; ++i) diag.fixed_joints += fixed[static_cast<std::size_t>(i)] ? 1 : 0;

  // Uniform scaling to the velocity limits (and the per-step cap of the host-side solve).
  // Done before the collision projection, so the projection corrects the motion actually made.
  double scale = 1.0;
  ArmJoints vlim;
  const double step_rate_cap = max_step_rad * inv_dt;
  for (int i = 0; i < kArmDof; ++i) {
    vlim[i] = std::min(vmax_[a][i] * velocity_scale, step_rate_cap);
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
      Matrix5d Mp = AtA;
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
  updateArmKinematics(s, d);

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

SolveResult IkSolver::solveArm(Side s, const ArmTarget& target, IkData& d,
                               bool others_current) const {
  SolveResult r;
  ArmTarget t = target;
  t.v_WH.setZero();  // a static goal
  t.w_WH.setZero();
  if (!validTarget(t)) {
    r.last_status = IkStatus::kInvalidTarget;
    return r;
  }
  const IkConfig& c = config_;
  const int a = model::index(s);
  const auto cost = [](double pe, double oe) { return pe + 0.1 * oe; };
  // One attempt from the seed in d.q_arm[s]: iterate the RT step (selective damping, secondary
  // task of joint-limit avoidance and posture pull) until converged or stalled, then polish:
  // no secondary task and only the min_damping floor. The secondary velocity z is damped into
  // the step (lambda^2 z), so near the goal it holds the arm a little off the target, and the
  // selective damping makes the last millimetre slow next to a singular direction; the
  // polish's fixed point is the target itself and it converges at full rate (the 0.2 rad
  // per-iteration cap keeps its steps bounded). Hard joint bounds hold throughout.
  // The whole robot's kinematics once (the caller may have set any joints); the attempts and the
  // result move this arm only.
  if (others_current) {
    updateArmKinematics(s, d);
  } else {
    updateKinematics(d);
  }
  const auto attempt = [&](int budget, bool restart, SolveResult& out) {
    if (restart) updateArmKinematics(s, d);
    out = SolveResult{};
    for (const bool polish : {false, true}) {
      double best = std::numeric_limits<double>::infinity();
      int since_best = 0;
      // The first phase gets half the budget, so a slow approach leaves room for the polish.
      const int phase_end = polish ? budget : budget / 2;
      for (; out.iterations < phase_end; ++out.iterations) {
        taskErrorAtFk(s, t, d, out.position_error_m, out.orientation_error_rad);
        if ((t.w_position <= 0.0 || out.position_error_m <= c.solve_position_tolerance_m) &&
            out.orientation_error_rad <= c.solve_orientation_tolerance_rad) {
          out.converged = true;
          return;
        }
        // Stalled (unreachable, limits, collision): 50 iterations without 0.1% progress.
        const double k = cost(out.position_error_m, out.orientation_error_rad);
        if (k < best * 0.999) {
          best = k;
          since_best = 0;
        } else if (++since_best > 50) {
          break;
        }
        out.last_status = stepArmImpl(s, t, c.solve_dt_s, 1e9, 0.2, polish, d);
      }
    }
    taskErrorAtFk(s, t, d, out.position_error_m, out.orientation_error_rad);
  };

  // The seed first; then, if it does not converge, restarts (IkConfig::solve_restarts) from the
  // preferred posture and from the seed moved by fixed joint offsets (deterministic), each with
  // the full iteration budget. The first converged end state is kept, else the one with the
  // smallest error.
  static constexpr double kOffsets[3][kArmDof] = {
      {0.5, -0.5, 0.5, -0.5, 0.5}, {-0.5, 0.5, -0.5, 0.5, -0.5}, {0.8, 0.4, -0.4, -0.8, 0.0}};
  const ArmJoints seed = d.q_arm[a];
  ArmJoints best_q = seed;
  SolveResult best_r;
  int total = 0;
  const int restarts = std::min(c.solve_restarts, 4);
  for (int k = 0; k <= restarts; ++k) {
    if (k == 1) d.q_arm[a] = preferred_[a];
    if (k >= 2)
      for (int i = 0; i < kArmDof; ++i)
        d.q_arm[a][i] = std::clamp(seed[i] + kOffsets[k - 2][i], lower_[a][i], upper_[a][i]);
    SolveResult ri;
    attempt(c.solve_max_iterations, k > 0, ri);
    total += ri.iterations;
    if (k == 0 || (ri.converged && !best_r.converged) ||
        (ri.converged == best_r.converged &&
         cost(ri.position_error_m, ri.orientation_error_rad) <
             cost(best_r.position_error_m, best_r.orientation_error_rad))) {
      best_r = ri;
      best_q = d.q_arm[a];
    }
    if (best_r.converged) break;
  }
  d.q_arm[a] = best_q;
  best_r.iterations = total;
  updateArmKinematics(s, d);
  best_r.min_clearance_m = minClearance(s, d);
  return best_r;
}

}  // namespace coverbal::ik

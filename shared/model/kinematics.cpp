#include "shared/model/kinematics.hpp"

namespace coverbal::model {

Eigen::Matrix3d axisRotation(const Eigen::Vector3d& axis, double angle_rad) {
  // Rodrigues' formula; axis is unit by construction (RobotModel normalises it).
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  const double t = 1.0 - c;
  const double x = axis.x(), y = axis.y(), z = axis.z();
  Eigen::Matrix3d R;
  R << t * x * x + c, t * x * y - s * z, t * x * z + s * y,  //
      t * x * y + s * z, t * y * y + c, t * y * z - s * x,   //
      t * x * z - s * y, t * y * z + s * x, t * z * z + c;
  return R;
}

namespace {

// Small helpers of the FK loop below: forced inline (GCC kept them out of line at -O3, and the
// calls cost as much as their arithmetic).
#define COVERBAL_FK_INLINE inline __attribute__((always_inline))

// R := R * axisRotation(axis, angle). About e_k (k = axis_index >= 0; URDF joints almost always
// have one of +-x, +-y, +-z) only the other two columns (i, j) of R mix, cyclically:
// col_i' = c col_i + s col_j, col_j' = c col_j - s col_i (12 multiplications instead of forming
// the rotation and a 27-multiplication product; the skipped terms are exact zeros and ones of the
// Rodrigues matrix).
COVERBAL_FK_INLINE void rotateAboutJointAxis(Eigen::Matrix3d& R, const Eigen::Vector3d& axis, int k,
                                             double sign, double angle_rad) {
  if (k < 0) {
    R = R * axisRotation(axis, angle_rad);
    return;
  }
  const double c = std::cos(angle_rad);
  const double s = sign * std::sin(angle_rad);
  // One case per axis so the column indices are constants (vectorised column operations).
  const auto mix = [&](int i, int j) __attribute__((always_inline)) {
    const Eigen::Vector3d ci = R.col(i), cj = R.col(j);
    R.col(i) = c * ci + s * cj;
    R.col(j) = c * cj - s * ci;
  };
  switch (k) {
    case 0:
      mix(1, 2);
      break;
    case 1:
      mix(2, 0);
      break;
    default:
      mix(0, 1);
      break;
  }
}

// (R, p) := (R, p) * X_BC. Without rotation in X_BC (URDF origin rpy 0 0 0, the usual case) the
// rotation carries over: the same result as the general product, whose extra terms are exact
// zeros, at a third of the cost.
COVERBAL_FK_INLINE void compose(Eigen::Matrix3d& R, Eigen::Vector3d& p,
                                const Eigen::Isometry3d& X_BC, bool rotation_free) {
  p = R * X_BC.translation() + p;
  if (!rotation_free) R = R * X_BC.linear();
}

COVERBAL_FK_INLINE void store(Eigen::Isometry3d& X, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& p) {
  X.linear() = R;
  X.translation() = p;
  X.makeAffine();
}

// FK on a rotation matrix and a position (no 4x4 temporaries); also writes each joint's axis in
// W when z_W is given.
template <int N>
COVERBAL_FK_INLINE void chainKinematics(const KinematicChain<N>& chain, const JointVector<N>& q,
                                        ChainData<N>& data, std::array<Eigen::Vector3d, N>* z_W) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < N; ++i) {
    const std::size_t n = static_cast<std::size_t>(i);
    const int k = chain.axis_index[n];
    compose(R, p, chain.X_PJ[n], chain.X_PJ_rotation_free[n]);
    rotateAboutJointAxis(R, chain.axis_J[n], k, chain.axis_sign[n], q[i]);
    store(data.X_WJ[n], R, p);
    if (z_W != nullptr)
      (*z_W)[n] = k >= 0 ? Eigen::Vector3d(chain.axis_sign[n] * R.col(k))
                         : Eigen::Vector3d(R * chain.axis_J[n]);
  }
  compose(R, p, chain.X_NT, chain.X_NT_rotation_free);
  store(data.X_WT, R, p);
}

#undef COVERBAL_FK_INLINE

}  // namespace

template <int N>
void classifyChain(KinematicChain<N>& chain) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const Eigen::Vector3d& a = chain.axis_J[i];
    chain.axis_index[i] = -1;
    chain.axis_sign[i] = 1.0;
    for (int k = 0; k < 3; ++k) {
      const int u = (k + 1) % 3, v = (k + 2) % 3;
      if (a[u] == 0.0 && a[v] == 0.0 && (a[k] == 1.0 || a[k] == -1.0)) {
        chain.axis_index[i] = k;
        chain.axis_sign[i] = a[k];
      }
    }
    chain.X_PJ_rotation_free[i] = chain.X_PJ[i].linear() == Eigen::Matrix3d::Identity();
  }
  chain.X_NT_rotation_free = chain.X_NT.linear() == Eigen::Matrix3d::Identity();
}

template <int N>
void forwardKinematics(const KinematicChain<N>& chain,
                       const std::type_identity_t<JointVector<N>>& q, ChainData<N>& data) {
  chainKinematics<N>(chain, q, data, nullptr);
}

template <int N>
void forwardKinematicsAndJacobian(const KinematicChain<N>& chain,
                                  const std::type_identity_t<JointVector<N>>& q,
                                  ChainData<N>& data) {
  std::array<Eigen::Vector3d, N> z_W;
  chainKinematics<N>(chain, q, data, &z_W);
  const Eigen::Vector3d p_WT = data.X_WT.translation();
  for (int i = 0; i < N; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    data.J_W.template block<3, 1>(0, i) = z_W[k].cross(p_WT - data.X_WJ[k].translation());
    data.J_W.template block<3, 1>(3, i) = z_W[k];
  }
}

template void classifyChain<kArmDof>(ArmChain&);
template void classifyChain<kHeadDof>(HeadChain&);
template void forwardKinematics<kArmDof>(const ArmChain&, const ArmJoints&, ArmData&);
template void forwardKinematics<kHeadDof>(const HeadChain&, const HeadJoints&, HeadData&);
template void forwardKinematicsAndJacobian<kArmDof>(const ArmChain&, const ArmJoints&, ArmData&);
template void forwardKinematicsAndJacobian<kHeadDof>(const HeadChain&, const HeadJoints&,
                                                     HeadData&);

RobotData::RobotData(const RobotModel& model) : capsules_W(model.capsules().size()) {
  for (auto& a : arm) {
    a.X_WJ.fill(Eigen::Isometry3d::Identity());
  }
  head.X_WJ.fill(Eigen::Isometry3d::Identity());
}

void updateCapsules(const RobotModel& model, RobotData& data) {
  const auto& caps = model.capsules();
  for (std::size_t k = 0; k < caps.size(); ++k) {
    const Capsule& c = caps[k];
    CapsuleW& w = data.capsules_W[k];
    w.radius_m = c.radius_m;
    if (c.chain < 0) {
      w.p_WA = c.p_FA;
      w.p_WB = c.p_FB;
      continue;
    }
    const Eigen::Isometry3d& X_WF =
        c.chain == 2 ? data.head.X_WJ[c.segment] : data.arm[c.chain].X_WJ[c.segment];
    w.p_WA = X_WF * c.p_FA;
    w.p_WB = X_WF * c.p_FB;
  }
}

}  // namespace coverbal::model

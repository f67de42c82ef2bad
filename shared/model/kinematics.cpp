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

// R_X := R_X * axisRotation(axis, angle). For an axis along +-x, +-y or +-z (what URDF joints
// almost always have) only two columns of R mix: 12 multiplications instead of forming the
// rotation and a 27-multiplication product, with the same result (the skipped terms are exact
// zeros and ones of the Rodrigues matrix).
void rotateAboutJointAxis(Eigen::Isometry3d& X, const Eigen::Vector3d& axis, double angle_rad) {
  auto R = X.linear();
  const double x = axis.x(), y = axis.y(), z = axis.z();
  int k = -1;
  double sign = 1.0;
  if (y == 0.0 && z == 0.0 && (x == 1.0 || x == -1.0)) {
    k = 0;
    sign = x;
  } else if (x == 0.0 && z == 0.0 && (y == 1.0 || y == -1.0)) {
    k = 1;
    sign = y;
  } else if (x == 0.0 && y == 0.0 && (z == 1.0 || z == -1.0)) {
    k = 2;
    sign = z;
  }
  if (k < 0) {
    X.linear() = X.linear() * axisRotation(axis, angle_rad);
    return;
  }
  const double c = std::cos(angle_rad);
  const double s = sign * std::sin(angle_rad);
  // Rotation about e_k mixes the other two columns (i, j) cyclically: col_i' = c col_i + s col_j,
  // col_j' = c col_j - s col_i.
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const Eigen::Vector3d ci = R.col(i), cj = R.col(j);
  R.col(i) = c * ci + s * cj;
  R.col(j) = c * cj - s * ci;
}

// X_AB * X_BC. For an X_BC without rotation (URDF origin rpy 0 0 0, the usual case) X_AB's
// rotation carries over: the same result as the general product, whose extra terms are exact
// zeros, at a third of the cost.
Eigen::Isometry3d compose(const Eigen::Isometry3d& X_AB, const Eigen::Isometry3d& X_BC) {
  if (X_BC.linear() == Eigen::Matrix3d::Identity()) {
    Eigen::Isometry3d X_AC = X_AB;
    X_AC.translation() = X_AB.linear() * X_BC.translation() + X_AB.translation();
    return X_AC;
  }
  return X_AB * X_BC;
}

}  // namespace

template <int N>
void forwardKinematics(const KinematicChain<N>& chain,
                       const std::type_identity_t<JointVector<N>>& q, ChainData<N>& data) {
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
  for (int i = 0; i < N; ++i) {
    Eigen::Isometry3d X_WJ = compose(X_WP, chain.X_PJ[i]);
    rotateAboutJointAxis(X_WJ, chain.axis_J[i], q[i]);
    data.X_WJ[i] = X_WJ;
    X_WP = X_WJ;
  }
  data.X_WT = compose(X_WP, chain.X_NT);
}

template <int N>
void forwardKinematicsAndJacobian(const KinematicChain<N>& chain,
                                  const std::type_identity_t<JointVector<N>>& q,
                                  ChainData<N>& data) {
  forwardKinematics(chain, q, data);
  const Eigen::Vector3d p_WT = data.X_WT.translation();
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d z_W = data.X_WJ[i].linear() * chain.axis_J[i];
    const Eigen::Vector3d p_WJ = data.X_WJ[i].translation();
    data.J_W.template block<3, 1>(0, i) = z_W.cross(p_WT - p_WJ);
    data.J_W.template block<3, 1>(3, i) = z_W;
  }
}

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

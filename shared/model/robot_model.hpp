// RobotModel: the robot's kinematic chains (left arm, right arm, head), hand joints, limits and
// collision capsules, loaded from a URDF with urdfdom. Configure-time object: build it once before
// the loop, then evaluate kinematics into preallocated RobotData (see kinematics.hpp).
//
// Frames: W is the robot's base link (the fixed torso), x forward, y left, z up (REP 103).
// Every chain is expressed in W even when its URDF base link sits below the torso.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace coverbal::model {

inline constexpr int kArmDof = 5;
inline constexpr int kHeadDof = 2;
inline constexpr int kNumArms = 2;

enum class Side : int { kLeft = 0, kRight = 1 };
inline constexpr int index(Side s) {
  return static_cast<int>(s);
}

// Thrown for every problem loading a URDF; what() names the file, the joint or link and what is
// wrong ("robot.urdf:42: error: joint 'l_elbow' has no <limit>; ...").
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JointLimits {
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double velocity_rad_s = 0.0;
  double effort_Nm = 0.0;
  double acceleration_rad_s2 = 0.0;  // not in URDF: from RobotModelOptions / the hardware file
  double damping_Nms_rad = 0.0;      // URDF <dynamics damping>, used by the plant
  double friction_Nm = 0.0;
};

enum class JointRole { kArm, kHand, kHead };

struct Joint {
  std::string name;
  JointRole role = JointRole::kArm;
  int chain = -1;  // 0 left arm, 1 right arm, 2 head (hands: the arm they belong to)
  int index_in_chain = 0;
  JointLimits limits;
};

template <class T, int N>
constexpr std::array<T, N> filledArray(T value) {
  std::array<T, N> a{};
  a.fill(value);
  return a;
}

// A serial chain of N revolute joints from the base W to a tip frame T.
// Joint i's frame J_i at q = 0 is X_PJ[i] relative to its predecessor P (W for i = 0, J_{i-1}
// otherwise; fixed joints in between are folded in). The joint rotates about axis_J[i] (unit,
// in J_i). The tip frame T is X_NT relative to the last joint frame.
template <int N>
struct KinematicChain {
  std::string name;
  std::string base_link;
  std::string tip_link;
  std::array<std::string, N> joint_names;
  std::array<int, N> joint_index{};  // into RobotModel::joints()
  std::array<Eigen::Isometry3d, N> X_PJ;
  std::array<Eigen::Vector3d, N> axis_J;
  Eigen::Isometry3d X_NT = Eigen::Isometry3d::Identity();
  std::array<JointLimits, N> limits;
  std::array<std::string, N> child_links;  // link moved by joint i (its frame is J_i)
  // Derived from axis_J, X_PJ and X_NT by the loader (classifyChain, kinematics.hpp) for the FK's
  // fast paths; the defaults select the general computation, so a chain built by hand is right
  // without them. axis_index[i] = k when axis_J[i] = axis_sign[i] * e_k, else -1.
  std::array<int, N> axis_index = filledArray<int, N>(-1);
  std::array<double, N> axis_sign = filledArray<double, N>(1.0);
  std::array<bool, N> X_PJ_rotation_free{};  // X_PJ[i].linear() is exactly the identity
  bool X_NT_rotation_free = false;
};

using ArmChain = KinematicChain<kArmDof>;
using HeadChain = KinematicChain<kHeadDof>;

// A capsule: the set of points within radius_m of segment AB. A, B are in the frame it is
// attached to: W (chain < 0) or joint frame J_segment of chain `chain` (0 left arm, 1 right arm,
// 2 head). One per URDF <collision>: a <cylinder> becomes the capsule along the cylinder's z axis
// (same length and radius); a <sphere> one of zero length; a <box> and a readable <mesh> (STL or
// OBJ, its scale applied) the capsule that encloses its corners or vertices (capsule_fit.hpp:
// along the major axis, or a sphere for round shapes). A link whose collision geometry is only
// meshes none of which can be read gets one capsule guessed from the kinematic structure (see
// RobotModel::warnings()).
struct Capsule {
  std::string link;
  int chain = -1;
  int segment = 0;
  Eigen::Vector3d p_FA = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_FB = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

struct ChainSpec {
  std::string base;
  std::string tip;
  std::string hand_joint;  // arms only
};

struct RobotModelOptions {
  ChainSpec left_arm{"torso", "l_hand", "l_hand_grip"};
  ChainSpec right_arm{"torso", "r_hand", "r_hand_grip"};
  ChainSpec head{"torso", "head", ""};
  double default_acceleration_rad_s2 = 8.0;
};

class RobotModel {
 public:
  // Loads and validates a URDF file. Throws ModelError. Collision mesh files are looked for
  // relative to the file's folder (capsule_fit.hpp, resolveMeshPath).
  static RobotModel load(const std::filesystem::path& urdf_path,
                         const RobotModelOptions& options = {});
  // Same from a string; source_name appears in messages, and mesh files are looked for relative
  // to its folder, as if the string were that file.
  static RobotModel fromString(std::string_view urdf_xml, std::string_view source_name,
                               const RobotModelOptions& options = {});

  const std::string& name() const { return name_; }
  const std::string& baseLink() const { return base_link_; }
  const std::string& sourcePath() const { return source_; }
  const ArmChain& arm(Side s) const { return arms_[index(s)]; }
  const HeadChain& head() const { return head_; }
  // All actuated joints in a stable order: left arm (5), right arm (5), left hand, right hand,
  // head (2). The order is the joint-vector order used by the target and the trace.
  const std::vector<Joint>& joints() const { return joints_; }
  int numJoints() const { return static_cast<int>(joints_.size()); }
  // -1 when absent.
  int jointIndex(std::string_view name) const;
  int handJoint(Side s) const { return hand_joint_[index(s)]; }
  const std::vector<Capsule>& capsules() const { return capsules_; }
  // Capsules index by link name; -1 when the link has none.
  int capsuleIndex(std::string_view link) const;
  // What the loader approximated or left out, one message per link, as file:line: warning: ...
  // (the <link>'s line): a link whose only collision geometry is meshes that cannot be read
  // (its capsule then is fitted from its frame and its child joint origins, or its centre of
  // mass, and says so), a mesh left out beside other collision geometry, and a body without any
  // capsule (self-collision avoidance off). Empty for the reference body. The loader does not
  // print them; the programs do, once, when they load the body.
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Overrides acceleration limits (from the hardware file); throws for unknown joints or
  // non-positive values.
  void setAccelerationLimit(std::string_view joint, double acceleration_rad_s2);

  // Straight-line distance from shoulder (first joint frame) to wrist at full stretch, m.
  double armReach(Side s) const;

 private:
  std::string name_;
  std::string base_link_;
  std::string source_;
  std::array<ArmChain, kNumArms> arms_;
  HeadChain head_;
  std::array<int, kNumArms> hand_joint_{-1, -1};
  std::vector<Joint> joints_;
  std::vector<Capsule> capsules_;
  std::vector<std::string> warnings_;

  friend class ModelBuilder;
};

}  // namespace coverbal::model

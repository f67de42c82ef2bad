// The reference virtual-human skeleton on which keyframe postures are played (data file
// host/motor/data/virtual_human.json, documented inside). Only the resulting wrist poses are used:
// they are scaled into the robot's task space; the robot never receives the virtual body's joint
// angles.
//
// Scaling: for each arm, p_WH = p_WS_robot + (reach_robot / reach_human) · (p_VW − p_VS), where S
// is that arm's shoulder, V the virtual body's frame (axes aligned with W) and reach the upper-arm
// plus forearm length. The hand orientation keeps the virtual hand's finger direction and palm
// normal (HandOrientation, see hand_orientation.hpp).
//
// The head (the file's optional "head" section): the neck's joints from its base (hanging on V)
// up to the skull; the head's orientation relative to the torso is the product of their
// rotations. headAngles() reads it as the yaw and pitch of the face's forward direction (what a
// pan/tilt head can take) and the roll about that direction (what it cannot).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <string>
#include <vector>

#include "host/motor/gesture_spec.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::motor {

class VirtualHuman {
 public:
  struct Joint {
    std::string name;
    int parent = -1;  // index, -1: the body frame V
    Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R_PJ0 = Eigen::Matrix3d::Identity();  // zero-posture frame rel. parent
    int dof = 3;
  };
  struct Arm {
    int shoulder = -1, elbow = -1, wrist = -1;
    Eigen::Vector3d finger_J = Eigen::Vector3d::UnitZ();  // in the wrist frame
    Eigen::Vector3d palm_normal_J = Eigen::Vector3d::UnitY();
    double reach_m = 0.0;
  };
  struct Head {
    std::vector<int> neck;  // the neck's joints from the base (parent V) up to the skull, in order
    int skull = -1;         // the last of them: its frame is the head's
    Eigen::Vector3d forward_J = Eigen::Vector3d::UnitX();  // the face's forward, skull frame
    Eigen::Vector3d up_J = Eigen::Vector3d::UnitZ();       // the crown's up, skull frame
  };
  // The head relative to the torso (V's axes: x forward, y left, z up), rad.
  struct HeadAngles {
    double yaw_rad = 0.0;    // of the face's forward direction about z (+: to the left)
    double pitch_rad = 0.0;  // below the horizontal (+: the face nods down)
    double roll_rad = 0.0;   // about the forward direction (+: the crown leans to the right)
    Eigen::Vector3d forward_V = Eigen::Vector3d::UnitX();  // the face's forward direction
  };
  // Joint angles (rad) of every joint, index as joints(); 3 per joint.
  using Posture = std::vector<Eigen::Vector3d>;

  // Throws MotorError (wrapping json::Error's file:line:col) for malformed or inconsistent files.
  static VirtualHuman load(const std::string& path);
  static VirtualHuman fromJson(const std::string& text, const std::string& source_name);
  // host/motor/data/virtual_human.json in the source tree.
  static std::string referencePath();

  const std::vector<Joint>& joints() const { return joints_; }
  const Arm& arm(model::Side s) const { return arms_[model::index(s)]; }
  int jointIndex(const std::string& name) const;  // -1 when absent
  // Joints of other parts of a full humanoid (fingers, spine) that keyframes may name and the
  // robot ignores.
  bool isIgnored(const std::string& name) const;
  Posture zeroPosture() const { return Posture(joints_.size(), Eigen::Vector3d::Zero()); }
  // Arm joints (shoulder, elbow, wrist of either side) and the neck's and skull's joints.
  bool isArmJoint(model::Side side, int joint) const;
  bool hasHead() const { return head_.skull >= 0; }
  const Head& head() const { return head_; }
  bool isHeadJoint(int joint) const;

  // The head's orientation after the posture's neck and skull rotations (precondition:
  // hasHead()).
  HeadAngles headAngles(const Posture& q) const;

  // Wrist frame X_VW of an arm (the wrist joint's frame after its rotation) in V.
  Eigen::Isometry3d wristPose(model::Side side, const Posture& q) const;
  // The wrist pose scaled into the robot's task space: position and hand features in W.
  void robotWrist(const model::RobotModel& robot, model::Side side, const Posture& q,
                  Eigen::Vector3d& p_WH, HandOrientation& orientation) const;

 private:
  Eigen::Isometry3d jointFrame(int j, const Posture& q) const;
  std::vector<Joint> joints_;
  std::array<Arm, 2> arms_;
  Head head_;
  std::vector<std::string> ignored_prefixes_;
};

}  // namespace coverbal::motor

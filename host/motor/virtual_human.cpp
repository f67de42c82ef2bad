#include "host/motor/virtual_human.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <numbers>

#include "host/motor/motor_error.hpp"
#include "shared/util/json.hpp"

#ifndef COVERBAL_SOURCE_DIR
#error "COVERBAL_SOURCE_DIR must be defined by the build"
#endif

namespace coverbal::motor {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d vec3(const json::Value& v, const std::string& what) {
  const auto& a = v.asArray(what);
  if (a.size() != 3) throw json::Error(v.error(what + ": expected an array of 3 numbers"));
  return {a[0].asNumber(what), a[1].asNumber(what), a[2].asNumber(what)};
}

Eigen::Matrix3d eulerXyz(const Eigen::Vector3d& a_rad) {
  return (Eigen::AngleAxisd(a_rad.x(), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(a_rad.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a_rad.z(), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}
}  // namespace

std::string VirtualHuman::referencePath() {
  return std::string(COVERBAL_SOURCE_DIR) + "/host/motor/data/virtual_human.json";
}

VirtualHuman VirtualHuman::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MotorError(path + ": error: cannot open the virtual-human skeleton file");
  std::ostringstream text;
  text << in.rdbuf();
  return fromJson(text.str(), path);
}

VirtualHuman VirtualHuman::fromJson(const std::string& text, const std::string& source_name) {
  VirtualHuman vh;
  try {
    const json::Value doc = json::parse(text, source_name);
    const std::string euler = doc.at("euler").asString("euler");
    if (euler != "xyz") {
      throw json::Error(
          doc.at("euler").error("euler: only \"xyz\" (intrinsic x-y-z) is supported"));
    }
    for (const auto& jv : doc.at("joints").asArray("joints")) {
      Joint j;
      j.name = jv.at("name").asString("joints[].name");
      if (vh.jointIndex(j.name) >= 0) {
        throw json::Error(jv.error("joint '" + j.name + "' is defined twice"));
      }
      const std::string parent = jv.at("parent").asString("joints[].parent");
      if (!parent.empty()) {
        j.parent = vh.jointIndex(parent);
        if (j.parent < 0) {
          throw json::Error(jv.at("parent").error(
              "parent '" + parent + "' is not a joint defined before '" + j.name + "'"));
        }
      }
      j.offset_m = vec3(jv.at("offset_m"), "joints[].offset_m");
      const Eigen::Vector3d rpy = vec3(jv.at("zero_rpy_deg"), "joints[].zero_rpy_deg") * kDeg;
      j.R_PJ0 = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                    .toRotationMatrix();
      j.dof = static_cast<int>(jv.at("dof").asInt("joints[].dof"));
      if (j.dof < 1 || j.dof > 3) throw json::Error(jv.at("dof").error("dof must be 1, 2 or 3"));
      vh.joints_.push_back(j);
    }
    const json::Value& arms = doc.at("arms");
    for (const char* side : {"left", "right"}) {
      const json::Value& av = arms.at(side);
      Arm a;
      auto joint = [&](const char* key) {
        const std::string n = av.at(key).asString(key);
        const int i = vh.jointIndex(n);
        if (i < 0)
          throw json::Error(av.at(key).error(std::string(key) + ": unknown joint '" + n + "'"));
        return i;
      };
      a.shoulder = joint("shoulder");
      a.elbow = joint("elbow");
      a.wrist = joint("wrist");
      if (vh.joints_[a.elbow].parent != a.shoulder || vh.joints_[a.wrist].parent != a.elbow) {
        throw json::Error(av.error("arm joints must form the chain shoulder → elbow → wrist"));
      }
      a.finger_J = vec3(av.at("finger_J"), "finger_J");
      a.palm_normal_J = vec3(av.at("palm_normal_J"), "palm_normal_J");
      if (a.finger_J.norm() < 1e-9 || a.palm_normal_J.norm() < 1e-9 ||
          a.finger_J.normalized().cross(a.palm_normal_J.normalized()).norm() < 1e-6) {
        throw json::Error(av.error("finger_J and palm_normal_J must be non-zero and not parallel"));
      }
      a.reach_m = vh.joints_[a.elbow].offset_m.norm() + vh.joints_[a.wrist].offset_m.norm();
      if (!(a.reach_m > 0.0)) throw json::Error(av.error("arm has zero length"));
      vh.arms_[std::string(side) == "left" ? 0 : 1] = a;
    }
    if (const json::Value* hv = doc.find("head")) {
      Head h;
      auto joint = [&](const char* key) {
        const std::string n = hv->at(key).asString(key);
        const int i = vh.jointIndex(n);
        if (i < 0)
          throw json::Error(hv->at(key).error(std::string(key) + ": unknown joint '" + n + "'"));
        return i;
      };
      const int base = joint("base");
      h.skull = joint("skull");
      for (int j = h.skull;; j = vh.joints_[static_cast<std::size_t>(j)].parent) {
        if (j < 0) {
          throw json::Error(
              hv->error("head: the skull's joint must descend from the neck's base joint"));
        }
        h.neck.insert(h.neck.begin(), j);
        if (j == base) break;
      }
      if (vh.joints_[static_cast<std::size_t>(base)].parent >= 0) {
        throw json::Error(hv->at("base").error(
            "head: the neck's base must hang on the body frame V (parent \"\"): the spine is "
            "not modelled"));
      }
      h.forward_J = vec3(hv->at("forward_J"), "forward_J");
      h.up_J = vec3(hv->at("up_J"), "up_J");
      if (h.forward_J.norm() < 1e-9 || h.up_J.norm() < 1e-9 ||
          std::abs(h.forward_J.normalized().dot(h.up_J.normalized())) > 1e-6) {
        throw json::Error(hv->error("forward_J and up_J must be non-zero and perpendicular"));
      }
      h.forward_J.normalize();
      h.up_J.normalize();
      vh.head_ = h;
      // The zero posture looks straight ahead, crown up: yaw, pitch and roll are read from it.
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      for (int j : h.neck) R = R * vh.joints_[static_cast<std::size_t>(j)].R_PJ0;
      if ((R * h.forward_J - Eigen::Vector3d::UnitX()).norm() > 1e-6 ||
          (R * h.up_J - Eigen::Vector3d::UnitZ()).norm() > 1e-6) {
        throw json::Error(hv->error(
            "head: at the zero posture forward_J must point forward (+x of V) and up_J up (+z)"));
      }
    }
    if (const json::Value* ig = doc.find("ignored_joint_prefixes")) {
      for (const auto& p : ig->asArray("ignored_joint_prefixes")) {
        vh.ignored_prefixes_.push_back(p.asString("ignored_joint_prefixes[]"));
      }
    }
  } catch (const json::Error& e) {
    throw MotorError(e.what());
  }
  return vh;
}

int VirtualHuman::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool VirtualHuman::isArmJoint(model::Side side, int joint) const {
  const Arm& a = arm(side);
  return joint >= 0 && (joint == a.shoulder || joint == a.elbow || joint == a.wrist);
}

bool VirtualHuman::isHeadJoint(int joint) const {
  return joint >= 0 && std::find(head_.neck.begin(), head_.neck.end(), joint) != head_.neck.end();
}

VirtualHuman::HeadAngles VirtualHuman::headAngles(const Posture& q) const {
  if (!hasHead()) throw MotorError("virtual human: the skeleton has no head");
  if (q.size() != joints_.size()) throw MotorError("virtual human: posture has the wrong size");
  // The neck's base hangs on V: the skull frame's rotation in V is the neck's and skull's.
  const Eigen::Matrix3d R = jointFrame(head_.skull, q).linear();
  HeadAngles a;
  const Eigen::Vector3d d = R * head_.forward_J, u = R * head_.up_J;
  a.forward_V = d;
  a.yaw_rad = std::atan2(d.y(), d.x());
  a.pitch_rad = std::atan2(-d.z(), std::hypot(d.x(), d.y()));
  // Roll: the crown's turn about d away from where a yaw-then-pitch head (no roll) has it.
  const Eigen::Vector3d u0 =
      Eigen::AngleAxisd(a.yaw_rad, Eigen::Vector3d::UnitZ()) *
      (Eigen::AngleAxisd(a.pitch_rad, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
  a.roll_rad = std::atan2(d.dot(u0.cross(u)), u0.dot(u));
  return a;
}

bool VirtualHuman::isIgnored(const std::string& name) const {
  for (const auto& p : ignored_prefixes_) {
    if (name.compare(0, p.size(), p) == 0) return true;
  }
  return false;
}

Eigen::Isometry3d VirtualHuman::jointFrame(int j, const Posture& q) const {
  const Joint& jt = joints_[static_cast<std::size_t>(j)];
  Eigen::Isometry3d X_VP = jt.parent < 0 ? Eigen::Isometry3d::Identity() : jointFrame(jt.parent, q);
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  X_PJ.translation() = jt.offset_m;
  X_PJ.linear() = jt.R_PJ0 * eulerXyz(q[static_cast<std::size_t>(j)]);
  return X_VP * X_PJ;
}

Eigen::Isometry3d VirtualHuman::wristPose(model::Side side, const Posture& q) const {
  if (q.size() != joints_.size()) throw MotorError("virtual human: posture has the wrong size");
  return jointFrame(arm(side).wrist, q);
}

void VirtualHuman::robotWrist(const model::RobotModel& robot, model::Side side, const Posture& q,
                              Eigen::Vector3d& p_WH, HandOrientation& orientation) const {
  const Arm& a = arm(side);
  const Eigen::Isometry3d X_VW = wristPose(side, q);
  const Eigen::Vector3d p_VS = jointFrame(a.shoulder, q).translation();
  const Eigen::Vector3d p_WS = robot.arm(side).X_PJ[0].translation();
  const double scale = robot.armReach(side) / a.reach_m;
  p_WH = p_WS + scale * (X_VW.translation() - p_VS);
  orientation.ext_finger_W = X_VW.linear() * a.finger_J.normalized();
  orientation.palm_normal_W = X_VW.linear() * a.palm_normal_J.normalized();
}

}  // namespace coverbal::motor

#include "shared/model/robot_model.hpp"

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "shared/model/kinematics.hpp"

namespace coverbal::model {

namespace {

// Where each joint and link element stands in the file, for messages.
struct SourceLines {
  std::map<std::string, int> joint;
  std::map<std::string, int> link;
  int robot = 1;
};

std::string where(const std::string& source, int line) {
  return source + ":" + std::to_string(line) + ": error: ";
}

std::string attr(xmlNode* n, const char* name) {
  xmlChar* v = xmlGetProp(n, reinterpret_cast<const xmlChar*>(name));
  if (!v) return {};
  std::string s(reinterpret_cast<const char*>(v));
  xmlFree(v);
  return s;
}
bool hasAttr(xmlNode* n, const char* name) {
  return xmlHasProp(n, reinterpret_cast<const xmlChar*>(name)) != nullptr;
}
bool isElement(xmlNode* n, const char* name) {
  return n->type == XML_ELEMENT_NODE &&
         xmlStrEqual(n->name, reinterpret_cast<const xmlChar*>(name));
}

// Checks well-formedness and the joint attributes Coverbal relies on with libxml2, which (unlike
// urdfdom's parser) reports line numbers. Never loads external DTDs or entities.
SourceLines precheck(std::string_view xml, const std::string& source) {
  if (xml.size() > 16u * 1024u * 1024u)
    throw ModelError(source + ": error: file larger than 16 MiB; not a robot description");
  xmlResetLastError();
  xmlDocPtr doc = xmlReadMemory(xml.data(), static_cast<int>(xml.size()), source.c_str(), nullptr,
                                XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  if (!doc) {
    const xmlError* e = xmlGetLastError();
    std::string msg = e && e->message ? e->message : "unknown XML error";
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    const int line = e ? e->line : 0;
    const int col = e ? e->int2 : 0;
    throw ModelError(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                     ": error: not well-formed XML: " + msg);
  }
  SourceLines lines;
  std::string error;
  xmlNode* root = xmlDocGetRootElement(doc);
  if (!root || !isElement(root, "robot")) {
    error = where(source, root ? static_cast<int>(xmlGetLineNo(root)) : 1) +
            "expected a <robot> root element (a URDF robot description)";
  } else {
    lines.robot = static_cast<int>(xmlGetLineNo(root));
    for (xmlNode* n = root->children; n && error.empty(); n = n->next) {
      const int line = static_cast<int>(xmlGetLineNo(n));
      if (isElement(n, "link")) {
        lines.link[attr(n, "name")] = line;
      } else if (isElement(n, "joint")) {
        const std::string name = attr(n, "name");
        const std::string type = attr(n, "type");
        lines.joint[name] = line;
        if (name.empty()) {
          error = where(source, line) + "<joint> without a name attribute";
        } else if (type == "revolute" || type == "prismatic") {
          xmlNode* limit = nullptr;
          for (xmlNode* c = n->children; c; c = c->next)
            if (isElement(c, "limit")) limit = c;
          if (!limit) {
            error = where(source, line) + "joint '" + name + "' (" + type +
                    ") has no <limit>; expected <limit lower=\"…\" upper=\"…\" velocity=\"…\" "
                    "effort=\"…\"/> in rad, rad/s and N m";
          } else {
            for (const char* a : {"lower", "upper", "velocity", "effort"}) {
              if (!hasAttr(limit, a)) {
                error = where(source, static_cast<int>(xmlGetLineNo(limit))) + "joint '" + name +
                        "': <limit> lacks the '" + a + "' attribute";
                break;
              }
            }
          }
        }
      }
    }
  }
  xmlFreeDoc(doc);
  if (!error.empty()) throw ModelError(error);
  return lines;
}

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

const char* typeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

}  // namespace

class ModelBuilder {
 public:
  ModelBuilder(std::string_view xml, std::string_view source, const RobotModelOptions& options)
      : source_(source), options_(options) {
    lines_ = precheck(xml, source_);
    urdf_ = urdf::parseURDF(std::string(xml));
    if (!urdf_)
      throw ModelError(source_ + ":" + std::to_string(lines_.robot) +
                       ": error: urdfdom rejected the robot description (see its message above: "
                       "a missing link, a joint whose parent or child does not exist, a cycle, or "
                       "malformed numbers)");
  }

  RobotModel build() {
    RobotModel m;
    m.name_ = urdf_->getName();
    m.source_ = source_;
    m.base_link_ = urdf_->getRoot()->name;
    buildChain(m, m.arms_[0], "left_arm", options_.left_arm, 0);
    buildChain(m, m.arms_[1], "right_arm", options_.right_arm, 1);
    buildChain(m, m.head_, "head", options_.head, 2);
    // Hand joint indices are known only once the joint order is fixed (below).
    addHand(options_.left_arm, 0);
    addHand(options_.right_arm, 1);
    // Joint order: left arm, right arm, hands, head (the joint-vector order everywhere).
    std::vector<Joint> ordered;
    auto take = [&](const std::string& name) {
      for (const Joint& j : joints_)
        if (j.name == name) ordered.push_back(j);
    };
    for (const auto& arm : m.arms_)
      for (const auto& n : arm.joint_names) take(n);
    take(hand_names_[0]);
    take(hand_names_[1]);
    for (const auto& n : m.head_.joint_names) take(n);
    m.joints_ = std::move(ordered);
    for (auto& arm : m.arms_)
      for (int i = 0; i < kArmDof; ++i) arm.joint_index[i] = m.jointIndex(arm.joint_names[i]);
    for (int i = 0; i < kHeadDof; ++i)
      m.head_.joint_index[i] = m.jointIndex(m.head_.joint_names[i]);
    m.hand_joint_[0] = m.jointIndex(hand_names_[0]);
    m.hand_joint_[1] = m.jointIndex(hand_names_[1]);
    collectCapsules(m);
    return m;
  }

 private:
  int jointLine(const std::string& name) const {
    auto it = lines_.joint.find(name);
    return it == lines_.joint.end() ? lines_.robot : it->second;
  }
  int linkLine(const std::string& name) const {
    auto it = lines_.link.find(name);
    return it == lines_.link.end() ? lines_.robot : it->second;
  }

  JointLimits limitsOf(const urdf::Joint& j) {
    JointLimits l;
    l.lower_rad = j.limits->lower;
    l.upper_rad = j.limits->upper;
    l.velocity_rad_s = j.limits->velocity;
    l.effort_Nm = j.limits->effort;
    l.acceleration_rad_s2 = options_.default_acceleration_rad_s2;
    if (j.dynamics) {
      l.damping_Nms_rad = j.dynamics->damping;
      l.friction_Nm = j.dynamics->friction;
    }
    const std::string at = where(source_, jointLine(j.name)) + "joint '" + j.name + "': ";
    if (!std::isfinite(l.lower_rad) || !std::isfinite(l.upper_rad) || !(l.lower_rad < l.upper_rad))
      throw ModelError(at + "position limits must satisfy lower < upper (got lower=" +
                       std::to_string(l.lower_rad) + ", upper=" + std::to_string(l.upper_rad) +
                       ")");
    if (!(l.velocity_rad_s > 0.0) || !std::isfinite(l.velocity_rad_s))
      throw ModelError(at + "velocity limit must be > 0 rad/s (got " +
                       std::to_string(l.velocity_rad_s) + ")");
    if (!(l.effort_Nm > 0.0) || !std::isfinite(l.effort_Nm))
      throw ModelError(at + "effort limit must be > 0 N m (got " + std::to_string(l.effort_Nm) +
                       ")");
    return l;
  }

  void requireRevolute(const urdf::Joint& j, const std::string& what) {
    if (j.type == urdf::Joint::REVOLUTE) return;
    std::string why = j.type == urdf::Joint::CONTINUOUS
                          ? " is continuous (no position limits); Coverbal needs revolute joints "
                            "with limits so nothing can drive a joint past its range"
                          : std::string(" is ") + typeName(j.type) + "; expected a revolute joint";
    throw ModelError(where(source_, jointLine(j.name)) + what + ": joint '" + j.name + "'" + why);
  }

  void addJoint(const urdf::Joint& j, JointRole role, int chain, int index) {
    Joint out;
    out.name = j.name;
    out.role = role;
    out.chain = chain;
    out.index_in_chain = index;
    out.limits = limitsOf(j);
    joints_.push_back(out);
  }

  template <int N>
  void buildChain(RobotModel& m, KinematicChain<N>& chain, const std::string& name,
                  const ChainSpec& spec, int chain_id) {
    chain.name = name;
    chain.base_link = spec.base;
    chain.tip_link = spec.tip;
    const std::string what = "chain '" + name + "' (" + spec.base + " -> " + spec.tip + ")";
    urdf::LinkConstSharedPtr base = urdf_->getLink(spec.base);
    urdf::LinkConstSharedPtr tip = urdf_->getLink(spec.tip);
    if (!base)
      throw ModelError(where(source_, lines_.robot) + what + ": no link named '" + spec.base + "'");
    if (!tip)
      throw ModelError(where(source_, lines_.robot) + what + ": no link named '" + spec.tip +
                       "'; name the chain's tip link in the hardware file's \"chains\" section");
    // Walk from tip up to base collecting joints.
    std::vector<urdf::JointConstSharedPtr> path;
    for (urdf::LinkConstSharedPtr l = tip; l->name != spec.base;) {
      if (!l->parent_joint)
        throw ModelError(where(source_, linkLine(spec.tip)) + what + ": link '" + spec.tip +
                         "' is not below '" + spec.base + "'");
      path.push_back(l->parent_joint);
      l = urdf_->getLink(l->parent_joint->parent_link_name);
    }
    std::reverse(path.begin(), path.end());
    // X from W (robot root) to the chain base.
    Eigen::Isometry3d X_WBase = Eigen::Isometry3d::Identity();
    for (urdf::LinkConstSharedPtr l = base; l->parent_joint;
         l = urdf_->getLink(l->parent_joint->parent_link_name)) {
      if (l->parent_joint->type != urdf::Joint::FIXED)
        throw ModelError(where(source_, jointLine(l->parent_joint->name)) + what + ": base link '" +
                         spec.base + "' must be fixed to the robot root, but joint '" +
                         l->parent_joint->name + "' above it moves");
      X_WBase = toIsometry(l->parent_joint->parent_to_joint_origin_transform) * X_WBase;
    }
    int movable = 0;
    for (const auto& j : path)
      if (j->type != urdf::Joint::FIXED) ++movable;
    if (movable != N)
      throw ModelError(where(source_, linkLine(spec.tip)) + what + " has " +
                       std::to_string(movable) + " movable joint(s); expected " +
                       std::to_string(N));
    Eigen::Isometry3d X_pending = X_WBase;  // accumulated fixed transforms since the last joint
    int i = 0;
    for (const auto& j : path) {
      const Eigen::Isometry3d X_origin = toIsometry(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) {
        X_pending = X_pending * X_origin;
        continue;
      }
      requireRevolute(*j, what);
      Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
      if (!(axis.norm() > 1e-9))
        throw ModelError(where(source_, jointLine(j->name)) + what + ": joint '" + j->name +
                         "' has a zero axis");
      chain.joint_names[i] = j->name;
      chain.child_links[i] = j->child_link_name;
      chain.X_PJ[i] = X_pending * X_origin;
      chain.axis_J[i] = axis.normalized();
      chain.limits[i] = limitsOf(*j);
      addJoint(*j, chain_id == 2 ? JointRole::kHead : JointRole::kArm, chain_id, i);
      X_pending = Eigen::Isometry3d::Identity();
      ++i;
    }
    chain.X_NT = X_pending;
    classifyChain(chain);
    (void)m;
  }

  void addHand(const ChainSpec& spec, int arm) {
    const std::string what = std::string(arm == 0 ? "left" : "right") + " hand";
    if (spec.hand_joint.empty())
      throw ModelError(where(source_, lines_.robot) + what +
                       ": no hand joint named in the chain spec");
    urdf::JointConstSharedPtr j = urdf_->getJoint(spec.hand_joint);
    if (!j)
      throw ModelError(where(source_, lines_.robot) + what + ": no joint named '" +
                       spec.hand_joint + "'");
    requireRevolute(*j, what);
    // The hand must hang below the arm's tip link.
    bool below = false;
    for (urdf::LinkConstSharedPtr l = urdf_->getLink(j->parent_link_name); l;
         l = l->parent_joint ? urdf_->getLink(l->parent_joint->parent_link_name) : nullptr)
      if (l->name == spec.tip) below = true;
    if (!below)
      throw ModelError(where(source_, jointLine(j->name)) + what + ": joint '" + j->name +
                       "' is not below the arm tip link '" + spec.tip + "'");
    addJoint(*j, JointRole::kHand, arm, 0);
    hand_names_[arm] = j->name;
  }

  // Which chain segment (joint frame) a link moves with: walk up until a chain joint's child link.
  std::pair<int, int> attachment(const RobotModel& m, const std::string& link,
                                 Eigen::Isometry3d& X_FL) const {
    X_FL = Eigen::Isometry3d::Identity();
    for (urdf::LinkConstSharedPtr l = urdf_->getLink(link); l;) {
      for (int a = 0; a < kNumArms; ++a)
        for (int i = 0; i < kArmDof; ++i)
          if (m.arms_[a].child_links[i] == l->name) return {a, i};
      for (int i = 0; i < kHeadDof; ++i)
        if (m.head_.child_links[i] == l->name) return {2, i};
      if (!l->parent_joint) return {-1, 0};
      X_FL = toIsometry(l->parent_joint->parent_to_joint_origin_transform) * X_FL;
      l = urdf_->getLink(l->parent_joint->parent_link_name);
    }
    return {-1, 0};
  }

  void collectCapsules(RobotModel& m) {
    std::vector<urdf::LinkSharedPtr> links;
    urdf_->getLinks(links);
    std::sort(links.begin(), links.end(),
              [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& link : links) {
      for (const auto& col : link->collision_array) {
        if (!col || !col->geometry) continue;
        Capsule c;
        c.link = link->name;
        const Eigen::Isometry3d X_LC = toIsometry(col->origin);
        if (col->geometry->type == urdf::Geometry::CYLINDER) {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*col->geometry);
          c.radius_m = cyl.radius;
          c.p_FA = X_LC * Eigen::Vector3d(0, 0, 0.5 * cyl.length);
          c.p_FB = X_LC * Eigen::Vector3d(0, 0, -0.5 * cyl.length);
        } else if (col->geometry->type == urdf::Geometry::SPHERE) {
          c.radius_m = static_cast<const urdf::Sphere&>(*col->geometry).radius;
          c.p_FA = c.p_FB = X_LC.translation();
        } else {
          continue;  // boxes and meshes are not used for self-collision avoidance
        }
        if (!(c.radius_m > 0.0))
          throw ModelError(where(source_, linkLine(link->name)) + "link '" + link->name +
                           "': collision radius must be > 0 m");
        Eigen::Isometry3d X_FL;
        const auto [chain, segment] = attachment(m, link->name, X_FL);
        c.chain = chain;
        c.segment = segment;
        c.p_FA = X_FL * c.p_FA;
        c.p_FB = X_FL * c.p_FB;
        m.capsules_.push_back(c);
      }
    }
  }

  std::string source_;
  RobotModelOptions options_;
  SourceLines lines_;
  urdf::ModelInterfaceSharedPtr urdf_;
  std::vector<Joint> joints_;
  std::array<std::string, kNumArms> hand_names_;
};

RobotModel RobotModel::load(const std::filesystem::path& urdf_path,
                            const RobotModelOptions& options) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) throw ModelError(urdf_path.string() + ": error: cannot open the URDF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return fromString(ss.str(), urdf_path.string(), options);
}

RobotModel RobotModel::fromString(std::string_view urdf_xml, std::string_view source_name,
                                  const RobotModelOptions& options) {
  return ModelBuilder(urdf_xml, source_name, options).build();
}

int RobotModel::jointIndex(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::capsuleIndex(std::string_view link) const {
  for (std::size_t i = 0; i < capsules_.size(); ++i)
    if (capsules_[i].link == link) return static_cast<int>(i);
  return -1;
}

void RobotModel::setAccelerationLimit(std::string_view joint, double acceleration_rad_s2) {
  const int j = jointIndex(joint);
  if (j < 0) throw ModelError("acceleration limit for unknown joint '" + std::string(joint) + "'");
  if (!(acceleration_rad_s2 > 0.0) || !std::isfinite(acceleration_rad_s2))
    throw ModelError("acceleration limit of joint '" + std::string(joint) +
                     "' must be > 0 rad/s^2");
  joints_[j].limits.acceleration_rad_s2 = acceleration_rad_s2;
  for (auto& arm : arms_)
    for (int i = 0; i < kArmDof; ++i)
      if (arm.joint_names[i] == joint) arm.limits[i].acceleration_rad_s2 = acceleration_rad_s2;
  for (int i = 0; i < kHeadDof; ++i)
    if (head_.joint_names[i] == joint) head_.limits[i].acceleration_rad_s2 = acceleration_rad_s2;
}

double RobotModel::armReach(Side s) const {
  // Sum of the link offsets from the first joint to the tip: the reach at full stretch.
  const ArmChain& c = arms_[index(s)];
  double reach = 0.0;
  for (int i = 1; i < kArmDof; ++i) reach += c.X_PJ[i].translation().norm();
  return reach + c.X_NT.translation().norm();
}

}  // namespace coverbal::model

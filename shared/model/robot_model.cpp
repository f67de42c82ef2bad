#include "shared/model/robot_model.hpp"

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "shared/model/capsule_fit.hpp"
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

  // A link's structural segment, in its frame, for a capsule guessed without its geometry: from
  // its origin (the frame of the joint that moves it) along the mean direction of its child joint
  // origins, as far as the farthest of them reaches along it (one child: the segment to it; a
  // torso's symmetric shoulders and neck: straight up, to the neck); a link without child joints
  // away from its origin (a hand, a head, a shoulder housing) reaches twice its centre of mass (a
  // uniform body's centre of mass lies midway along it). Length 0 when all of these sit at the
  // origin.
  struct StructuralSegment {
    Eigen::Vector3d end = Eigen::Vector3d::Zero();
    double length_m = 0.0;
    std::string from;  // for the warning: what the segment was fitted from
  };
  StructuralSegment structuralSegment(const urdf::Link& link) const {
    StructuralSegment s;
    const auto& kids = link.child_joints;
    if (!kids.empty()) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero(), farthest = Eigen::Vector3d::Zero();
      std::string names;
      for (const auto& j : kids) {
        const Eigen::Vector3d p = toIsometry(j->parent_to_joint_origin_transform).translation();
        mean += p;
        if (p.norm() > farthest.norm()) farthest = p;
        names += (names.empty() ? "'" : ", '") + j->name + "'";
      }
      mean /= static_cast<double>(kids.size());
      s.from = kids.size() == 1 ? "its child joint origin (" + names + ")"
                                : "its child joint origins (" + names + ")";
      if (farthest.norm() > 0.0) {
        // Children spread evenly about the origin (hips on a pelvis) have no mean direction:
        // then the farthest child's.
        const Eigen::Vector3d dir =
            mean.norm() > 1e-6 * farthest.norm() ? mean.normalized() : farthest.normalized();
        for (const auto& j : kids)
          s.length_m = std::max(
              s.length_m, toIsometry(j->parent_to_joint_origin_transform).translation().dot(dir));
        s.end = s.length_m * dir;
      }
    }
    if (s.length_m == 0.0 && link.inertial) {
      const Eigen::Vector3d com = toIsometry(link.inertial->origin).translation();
      if (com.norm() > 0.0) {
        s.from = "its centre of mass";
        s.end = 2.0 * com;
        s.length_m = s.end.norm();
      }
    }
    return s;
  }

  // A capsule guessed from the structure for a link whose geometry is unknown: its structural
  // segment, radius L_ref / 6 with L_ref = max(its segment, its parent link's): a human upper
  // arm or forearm is about six times as long as its radius (some 0.30 m and 0.05 m, 0.26 m and
  // 0.04 m), and a link much shorter than its parent (a hand after the forearm, a wrist or
  // shoulder housing) is about as thick as the limb it continues, not a sixth of its own
  // length. Where both are 0 (a link at its joint without children or centre of mass: a sphere
  // at the joint), the nearest ancestor's nonzero segment. Returns false when there is none.
  bool guessCapsule(const urdf::Link& link, Capsule& c, std::string& how) const {
    const StructuralSegment seg = structuralSegment(link);
    double ref = seg.length_m;
    std::string ref_link = link.name;
    bool first = true;
    for (urdf::LinkConstSharedPtr l =
             link.parent_joint ? urdf_->getLink(link.parent_joint->parent_link_name) : nullptr;
         l && (first || ref == 0.0);
         l = l->parent_joint ? urdf_->getLink(l->parent_joint->parent_link_name) : nullptr) {
      const double len = structuralSegment(*l).length_m;
      if (len > ref) {
        ref = len;
        ref_link = l->name;
      }
      first = false;
    }
    if (!(ref > 0.0)) return false;
    c.p_FA = Eigen::Vector3d::Zero();
    c.p_FB = seg.end;
    c.radius_m = ref / 6.0;
    char buf[160];
    if (seg.length_m > 0.0) {
      std::snprintf(buf, sizeof buf, ": %.3f m long, radius %.3f m", seg.length_m, c.radius_m);
      how = "from the link frame and " + seg.from + buf;
    } else {
      std::snprintf(buf, sizeof buf, "%.3f m", c.radius_m);
      how = "as a sphere at the link frame, radius " + std::string(buf) +
            " (a sixth of the segment of link '" + ref_link + "')";
    }
    return true;
  }

  std::string warningAt(int line) const {
    return source_ + ":" + std::to_string(line) + ": warning: ";
  }

  void collectCapsules(RobotModel& m) {
    std::vector<urdf::LinkSharedPtr> links;
    urdf_->getLinks(links);
    std::sort(links.begin(), links.end(),
              [](const auto& a, const auto& b) { return a->name < b->name; });
    const std::filesystem::path urdf_dir = std::filesystem::path(source_).parent_path();
    for (const auto& link : links) {
      std::vector<Capsule> made;
      std::string unread;  // "file: why; ..." of the meshes that could not be used
      for (const auto& col : link->collision_array) {
        if (!col || !col->geometry) continue;
        Capsule c;
        c.link = link->name;
        const Eigen::Isometry3d X_LC = toIsometry(col->origin);
        const int type = col->geometry->type;
        if (type == urdf::Geometry::CYLINDER) {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*col->geometry);
          c.radius_m = cyl.radius;
          c.p_FA = X_LC * Eigen::Vector3d(0, 0, 0.5 * cyl.length);
          c.p_FB = X_LC * Eigen::Vector3d(0, 0, -0.5 * cyl.length);
        } else if (type == urdf::Geometry::SPHERE) {
          c.radius_m = static_cast<const urdf::Sphere&>(*col->geometry).radius;
          c.p_FA = c.p_FB = X_LC.translation();
        } else if (type == urdf::Geometry::BOX) {
          const auto& dim = static_cast<const urdf::Box&>(*col->geometry).dim;
          const Eigen::Vector3d size(dim.x, dim.y, dim.z);
          if (!size.allFinite() || !(size.minCoeff() >= 0.0) || !(size.maxCoeff() > 0.0))
            throw ModelError(where(source_, linkLine(link->name)) + "link '" + link->name +
                             "': <box size> must be finite and >= 0 m with one edge > 0 m");
          const FittedCapsule f = boxCapsule(size);
          c.radius_m = f.radius_m;
          c.p_FA = X_LC * f.p_A;
          c.p_FB = X_LC * f.p_B;
        } else if (type == urdf::Geometry::MESH) {
          const auto& mesh = static_cast<const urdf::Mesh&>(*col->geometry);
          std::string why;
          const std::filesystem::path file = resolveMeshPath(mesh.filename, urdf_dir, &why);
          MeshVertices mv;
          if (!file.empty()) mv = readMeshVertices(file);
          if (!file.empty() && mv.error.empty()) {
            const Eigen::Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
            if (!scale.allFinite())
              throw ModelError(where(source_, linkLine(link->name)) + "link '" + link->name +
                               "': mesh '" + mesh.filename + "' has a non-finite scale");
            for (Eigen::Vector3d& v : mv.vertices) v = v.cwiseProduct(scale);
            const FittedCapsule f = fitEnclosingCapsule(mv.vertices);
            if (f.radius_m > 0.0) {
              c.radius_m = f.radius_m;
              c.p_FA = X_LC * f.p_A;
              c.p_FB = X_LC * f.p_B;
            } else {
              why = "its vertices lie on one line (or its scale is 0)";
            }
          } else if (!file.empty()) {
            why = mv.error;
          }
          if (!(c.radius_m > 0.0)) {
            unread += (unread.empty() ? "" : "; ") + mesh.filename + ": " + why;
            continue;
          }
        } else {
          continue;
        }
        if (!(c.radius_m > 0.0))
          throw ModelError(where(source_, linkLine(link->name)) + "link '" + link->name +
                           "': collision radius must be > 0 m");
        made.push_back(c);
      }
      if (!unread.empty()) {
        const std::string at = warningAt(linkLine(link->name)) + "link '" + link->name + "'";
        if (!made.empty()) {
          m.warnings_.push_back(at + ": collision mesh left out (" + unread +
                                "); its self-collision capsules are its other collision "
                                "geometry's");
        } else {
          Capsule c;
          c.link = link->name;
          std::string how;
          if (guessCapsule(*link, c, how)) {
            made.push_back(c);
            m.warnings_.push_back(at + " has only mesh collision geometry (" + unread +
                                  "); its self-collision capsule was fitted " + how);
          } else {
            m.warnings_.push_back(at + " has only mesh collision geometry (" + unread +
                                  "); it has no self-collision capsule (no child joint, centre "
                                  "of mass or parent link to size one from)");
          }
        }
      }
      for (Capsule& c : made) {
        Eigen::Isometry3d X_FL;
        const auto [chain, segment] = attachment(m, link->name, X_FL);
        c.chain = chain;
        c.segment = segment;
        c.p_FA = X_FL * c.p_FA;
        c.p_FB = X_FL * c.p_FB;
        m.capsules_.push_back(c);
      }
    }
    if (m.capsules_.empty())
      m.warnings_.push_back(warningAt(lines_.robot) + "robot '" + m.name_ +
                            "' has no self-collision capsules (no link has collision geometry "
                            "they could be made from); self-collision avoidance is off for this "
                            "body");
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

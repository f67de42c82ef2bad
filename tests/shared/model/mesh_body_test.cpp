// Bodies whose collision geometry is not the reference's cylinders and spheres (issue 21 item 5):
// the mesh-only fixture (tests/fixtures/bodies/mesh_only, written by make_mesh_only.py) loads,
// every link with a collision gets a capsule (fitted to the STL where it is readable, guessed
// from the link frame and its child joint origins where it is not, with a warning naming the
// link at its file:line), boxes get enclosing capsules, mesh files are found and read (ASCII and
// binary STL, OBJ), and a body with no collision geometry at all loads with one warning, no
// capsules, and a DLS IK that works without self-collision pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "shared/config/hardware_config.hpp"
#include "shared/ik/dls_ik.hpp"
#include "shared/model/capsule_fit.hpp"
#include "shared/model/kinematics.hpp"
#include "shared/model/robot_model.hpp"

#ifndef COVERBAL_FIXTURES_DIR
#error "COVERBAL_FIXTURES_DIR must be defined by the build"
#endif

namespace coverbal::model {
namespace {

namespace fs = std::filesystem;

const std::string kMeshDir = std::string(COVERBAL_FIXTURES_DIR) + "/bodies/mesh_only";
const std::string kMeshUrdf = kMeshDir + "/coverbal_upper_body_mesh_only.urdf";
const std::string kMeshHardware = kMeshDir + "/coverbal_upper_body_mesh_only.hardware.json";

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The 1-based line of the first line containing `needle` (0 if none).
int lineOf(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  return 0;
}

double distanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

::testing::AssertionResult encloses(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                                    const std::vector<Eigen::Vector3d>& points, double tol = 1e-9) {
  for (const Eigen::Vector3d& p : points) {
    const double d = distanceToSegment(p, a, b);
    if (d > r + tol)
      return ::testing::AssertionFailure()
             << "point " << p.transpose() << " is " << d - r << " m outside the capsule "
             << a.transpose() << " -- " << b.transpose() << " r " << r;
  }
  return ::testing::AssertionSuccess();
}

// The segments {a, b} and {c, d} are the same, either way round.
::testing::AssertionResult sameSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                                       double tol) {
  const double e =
      std::min(std::max((a - c).norm(), (b - d).norm()), std::max((a - d).norm(), (b - c).norm()));
  if (e <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a.transpose() << " -- " << b.transpose() << " vs " << c.transpose() << " -- "
         << d.transpose() << " (" << e << " m)";
}

// The test's own reading of an ASCII STL (only "vertex" lines), independent of the loader's.
std::vector<Eigen::Vector3d> asciiStlVertices(const std::string& path) {
  std::vector<Eigen::Vector3d> v;
  std::istringstream in(readText(path));
  std::string word;
  while (in >> word)
    if (word == "vertex") {
      double x, y, z;
      in >> x >> y >> z;
      v.emplace_back(x, y, z);
    }
  return v;
}

// A scratch folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() / ("coverbal-mesh-" + std::to_string(::getpid()) + "-" +
                                        info->test_suite_name() + "-" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  void write(const fs::path& rel, const std::string& text) const {
    fs::create_directories((path / rel).parent_path());
    std::ofstream(path / rel, std::ios::binary) << text;
  }
};

std::string referenceText() {
  return readText(config::referenceUrdfPath());
}

// The reference URDF with link `link`'s <collision> geometry replaced by `geometry` (and, when
// origin is given, its <origin> element by it).
std::string withCollision(const std::string& link, const std::string& geometry,
                          const std::string& origin = "") {
  std::string xml = referenceText();
  const std::size_t at = xml.find("<link name=\"" + link + "\">");
  const std::size_t col = xml.find("<collision>", at);
  const std::size_t end = xml.find("</collision>", col);
  std::string block = xml.substr(col, end - col);
  block = std::regex_replace(block, std::regex("<geometry>.*</geometry>"),
                             "<geometry>" + geometry + "</geometry>");
  if (!origin.empty()) block = std::regex_replace(block, std::regex("<origin[^>]*/>"), origin);
  return xml.replace(col, end - col, block);
}

// The reference URDF without any <collision>.
std::string withoutCollisions() {
  return std::regex_replace(referenceText(), std::regex("<collision>[\\s\\S]*?</collision>"), "");
}

std::string binaryStl(const std::vector<std::array<Eigen::Vector3f, 3>>& triangles) {
  std::string s(80, ' ');
  s.replace(0, 5, "solid");  // as some exporters write: binary nevertheless
  const auto put32 = [&](std::uint32_t u) {
    for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
  };
  const auto putf = [&](float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put32(u);
  };
  put32(static_cast<std::uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) putf(0.0f);  // normal
    for (const auto& v : t)
      for (int k = 0; k < 3; ++k) putf(v[k]);
    s.push_back('\0');
    s.push_back('\0');
  }
  return s;
}

// --- the mesh-only fixture ---------------------------------------------------------------------

class MeshOnlyRobotModel : public ::testing::Test {
 protected:
  MeshOnlyRobotModel()
      : ref_hw_(config::loadHardwareConfig(config::referenceHardwarePath())),
        ref_(config::loadRobot(config::referenceUrdfPath(), ref_hw_)),
        hw_(config::loadHardwareConfig(kMeshHardware)),
        model_(config::loadRobot(kMeshUrdf, hw_)) {}

  const Capsule& capsule(const RobotModel& m, const std::string& link) const {
    const int i = m.capsuleIndex(link);
    EXPECT_GE(i, 0) << link;
    return m.capsules().at(static_cast<std::size_t>(std::max(i, 0)));
  }

  config::HardwareConfig ref_hw_;
  RobotModel ref_;
  config::HardwareConfig hw_;
  RobotModel model_;
};

TEST_F(MeshOnlyRobotModel, LoadsWithTheReferencesKinematics) {
  EXPECT_EQ(model_.name(), "coverbal_upper_body_mesh_only");
  EXPECT_EQ(hw_.robot, "coverbal_upper_body_mesh_only");
  ASSERT_EQ(model_.numJoints(), ref_.numJoints());
  for (std::size_t j = 0; j < ref_.joints().size(); ++j) {
    EXPECT_EQ(model_.joints()[j].name, ref_.joints()[j].name);
    EXPECT_EQ(model_.joints()[j].limits.lower_rad, ref_.joints()[j].limits.lower_rad);
    EXPECT_EQ(model_.joints()[j].limits.upper_rad, ref_.joints()[j].limits.upper_rad);
  }
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial)
    for (Side s : {Side::kLeft, Side::kRight}) {
      ArmJoints q;
      for (int i = 0; i < kArmDof; ++i) {
        const JointLimits& l = ref_.arm(s).limits[static_cast<std::size_t>(i)];
        q[i] = std::uniform_real_distribution<double>(l.lower_rad, l.upper_rad)(rng);
      }
      ArmData a, b;
      forwardKinematics(model_.arm(s), q, a);
      forwardKinematics(ref_.arm(s), q, b);
      EXPECT_LT((a.X_WT.translation() - b.X_WT.translation()).norm(), 1e-12);
    }
  // The missing meshes are missing (else the structure fits below test nothing).
  for (const char* f : {"meshes/forearm.stl", "meshes/hand.stl"})
    EXPECT_FALSE(fs::exists(fs::path(kMeshDir) / f)) << f;
}

TEST_F(MeshOnlyRobotModel, EveryLinkWithACollisionGetsOneCapsuleOnTheSameSegment) {
  ASSERT_EQ(ref_.capsules().size(), 8u);
  ASSERT_EQ(model_.capsules().size(), ref_.capsules().size());
  for (const Capsule& r : ref_.capsules()) {
    SCOPED_TRACE(r.link);
    const auto n = std::count_if(model_.capsules().begin(), model_.capsules().end(),
                                 [&](const Capsule& c) { return c.link == r.link; });
    EXPECT_EQ(n, 1);
    const Capsule& c = capsule(model_, r.link);
    EXPECT_EQ(c.chain, r.chain);
    EXPECT_EQ(c.segment, r.segment);
    EXPECT_GT(c.radius_m, 0.0);
  }
  EXPECT_TRUE(ref_.warnings().empty());
}

// Torso, upper arms (one by a relative path, one by package://) and head: the capsule encloses
// every vertex of the scaled, placed STL, and since the meshes are the reference's shapes (an
// octagonal prism with its vertices on the cylinder's rim, an octahedron with its vertices on the
// sphere) it is the reference's capsule.
TEST_F(MeshOnlyRobotModel, StlFittedCapsulesEncloseTheMeshAndAreTheReferences) {
  const auto cylinder = asciiStlVertices(kMeshDir + "/meshes/unit_cylinder.stl");
  const auto octahedron = asciiStlVertices(kMeshDir + "/meshes/unit_octahedron.stl");
  ASSERT_EQ(cylinder.size(), 28u * 3u);
  ASSERT_EQ(octahedron.size(), 8u * 3u);
  for (const char* link : {"torso", "l_upper_arm", "r_upper_arm", "head"}) {
    SCOPED_TRACE(link);
    const Capsule& r = capsule(ref_, link);
    const Capsule& c = capsule(model_, link);
    // Every one of these links sits in its capsule frame F (its collision origin has no
    // rotation): the mesh's vertices in F are the reference shape's centre + scale * vertex.
    const bool round = r.p_FA == r.p_FB;
    const Eigen::Vector3d centre = 0.5 * (r.p_FA + r.p_FB);
    const Eigen::Vector3d scale(r.radius_m, r.radius_m,
                                round ? r.radius_m : (r.p_FA - r.p_FB).norm());
    std::vector<Eigen::Vector3d> placed;
    for (const Eigen::Vector3d& v : round ? octahedron : cylinder)
      placed.push_back(centre + v.cwiseProduct(scale));
    EXPECT_TRUE(encloses(c.p_FA, c.p_FB, c.radius_m, placed));
    EXPECT_NEAR(c.radius_m, r.radius_m, 1e-9);
    EXPECT_TRUE(sameSegment(c.p_FA, c.p_FB, r.p_FA, r.p_FB, 1e-8));
  }
}

// Forearms and hands (files missing): the capsule runs from the link frame (its joint) to its
// child joint's origin, with the radius a sixth of the longer of its and its parent's segment,
// along the reference capsule's axis and overlapping it, its radius within a factor of 1.5 of the
// reference's.
TEST_F(MeshOnlyRobotModel, StructureFittedCapsulesSpanTheLinkFrameToItsChildJoint) {
  for (Side s : {Side::kLeft, Side::kRight}) {
    const ArmChain& ch = ref_.arm(s);
    const std::string p = s == Side::kLeft ? "l_" : "r_";
    // forearm: J3 (elbow) to the wrist joint origin, X_PJ[4]; parent segment: the upper arm's.
    // hand: J4 (wrist) to the hand joint origin (0, 0, -0.06 in the URDF); parent: the forearm.
    struct Expect {
      std::string link;
      Eigen::Vector3d end;
      double radius;
    };
    const double upper = ch.X_PJ[3].translation().norm(), fore = ch.X_PJ[4].translation().norm();
    ASSERT_NEAR(upper, 0.28, 1e-12);
    ASSERT_NEAR(fore, 0.25, 1e-12);
    for (const Expect& e :
         {Expect{p + "forearm", ch.X_PJ[4].translation(), std::max(fore, upper) / 6.0},
          Expect{p + "hand", Eigen::Vector3d(0, 0, -0.06), std::max(0.06, fore) / 6.0}}) {
      SCOPED_TRACE(e.link);
      const Capsule& c = capsule(model_, e.link);
      const Capsule& r = capsule(ref_, e.link);
      EXPECT_TRUE(sameSegment(c.p_FA, c.p_FB, Eigen::Vector3d::Zero(), e.end, 1e-12));
      EXPECT_NEAR(c.radius_m, e.radius, 1e-12);
      const Eigen::Vector3d axis = (c.p_FB - c.p_FA).normalized();
      const Eigen::Vector3d ref_axis = (r.p_FB - r.p_FA).normalized();
      EXPECT_GT(std::abs(axis.dot(ref_axis)), 1.0 - 1e-12);
      // Overlap along the axis (both start at or below the joint and run down -z).
      const double lo =
          std::max(std::min(c.p_FA.z(), c.p_FB.z()), std::min(r.p_FA.z(), r.p_FB.z()));
      const double hi =
          std::min(std::max(c.p_FA.z(), c.p_FB.z()), std::max(r.p_FA.z(), r.p_FB.z()));
      EXPECT_LT(lo, hi);
      EXPECT_LT(c.radius_m, 1.5 * r.radius_m);
      EXPECT_GT(c.radius_m, r.radius_m / 1.5);
    }
  }
}

TEST_F(MeshOnlyRobotModel, WarningsNameExactlyTheApproximatedLinksAtTheirLines) {
  const std::string text = readText(kMeshUrdf);
  const std::map<std::string, std::string> expected = {
      {"l_forearm", "meshes/forearm.stl: not found"},
      {"r_forearm",
       "package://mesh_only/meshes/forearm.stl: not found (no folder 'mesh_only' at or above the "
       "URDF's folder holds 'meshes/forearm.stl')"},
      {"l_hand", "meshes/hand.stl: not found"},
      {"r_hand",
       "package://mesh_only/meshes/hand.stl: not found (no folder 'mesh_only' at or above the "
       "URDF's folder holds 'meshes/hand.stl')"},
  };
  const std::map<std::string, std::string> child = {{"l_forearm", "l_wrist"},
                                                    {"r_forearm", "r_wrist"},
                                                    {"l_hand", "l_hand_grip"},
                                                    {"r_hand", "r_hand_grip"}};
  ASSERT_EQ(model_.warnings().size(), expected.size());
  std::set<std::string> named;
  for (const std::string& w : model_.warnings()) {
    SCOPED_TRACE(w);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(w, m, std::regex("link '([a-z_]+)'")));
    const std::string link = m[1];
    ASSERT_TRUE(expected.count(link));
    named.insert(link);
    const Capsule& c = capsule(model_, link);
    char numbers[96];
    std::snprintf(numbers, sizeof numbers, ": %.3f m long, radius %.3f m", (c.p_FB - c.p_FA).norm(),
                  c.radius_m);
    const int line = lineOf(text, "<link name=\"" + link + "\">");
    ASSERT_GT(line, 0);
    EXPECT_EQ(w, kMeshUrdf + ":" + std::to_string(line) + ": warning: link '" + link +
                     "' has only mesh collision geometry (" + expected.at(link) +
                     "); its self-collision capsule was fitted from the link frame and its "
                     "child joint origin ('" +
                     child.at(link) + "')" + numbers);
  }
  EXPECT_EQ(named.size(), expected.size());
}

// The IK keeps the same self-collision pairs (each arm's forearm and hand against torso, head and
// the other arm) and scales its distances by the (guessed) hand capsules.
TEST_F(MeshOnlyRobotModel, IkChecksTheSamePairsAsOnTheReference) {
  const ik::IkSolver ref(ref_), mesh(model_);
  for (Side s : {Side::kLeft, Side::kRight}) {
    EXPECT_EQ(mesh.collisionPairs(s).size(), ref.collisionPairs(s).size());
    EXPECT_EQ(mesh.collisionPairs(s).size(), 10u);
  }
  const double thinnest = capsule(model_, "l_hand").radius_m;
  EXPECT_NEAR(mesh.config().collision_clearance_m,
              ref.config().collision_clearance_m * thinnest / capsule(ref_, "l_hand").radius_m,
              1e-12);
}

// --- fitting, reading and finding -------------------------------------------------------------

TEST(RobotModelCapsuleFit, BoxGetsAnEnclosingCapsuleAlongItsLongestEdge) {
  // A 4 x 6 x 20 cm box on the left forearm, turned 90 degrees about x: its long edge along y.
  const std::string xml =
      withCollision("l_forearm", "<box size=\"0.04 0.06 0.2\"/>",
                    "<origin xyz=\"0.01 0 -0.125\" rpy=\"1.5707963267948966 0 0\"/>");
  const RobotModel m = RobotModel::fromString(xml, "box.urdf");
  EXPECT_TRUE(m.warnings().empty());
  const Capsule& c = m.capsules().at(static_cast<std::size_t>(m.capsuleIndex("l_forearm")));
  EXPECT_EQ(c.chain, 0);
  EXPECT_EQ(c.segment, 3);
  Eigen::Isometry3d X_LC = Eigen::Isometry3d::Identity();
  X_LC.translation() = Eigen::Vector3d(0.01, 0, -0.125);
  X_LC.linear() =
      Eigen::AngleAxisd(1.5707963267948966, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back(
        X_LC * Eigen::Vector3d(i & 1 ? 0.02 : -0.02, i & 2 ? 0.03 : -0.03, i & 4 ? 0.1 : -0.1));
  EXPECT_TRUE(encloses(c.p_FA, c.p_FB, c.radius_m, corners));
  EXPECT_NEAR(c.radius_m, std::hypot(0.02, 0.03), 1e-12);  // half the cross-section's diagonal
  EXPECT_TRUE(sameSegment(c.p_FA, c.p_FB, Eigen::Vector3d(0.01, -0.1, -0.125),
                          Eigen::Vector3d(0.01, 0.1, -0.125), 1e-12));
  // A cube's smallest enclosing capsule is the sphere through its corners.
  const FittedCapsule cube = boxCapsule(Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_NEAR((cube.p_A - cube.p_B).norm(), 0.0, 1e-12);
  EXPECT_NEAR(cube.radius_m, 0.05 * std::sqrt(3.0), 1e-12);
}

TEST(RobotModelCapsuleFit, FittedCapsulesEncloseEveryPointAndAreTightForCylindersAndSpheres) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (const Eigen::Vector3d& spread :
       {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(1, 1, 0.05),
        Eigen::Vector3d(0.01, 0.01, 1)}) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 500; ++i)
      pts.push_back(Eigen::Vector3d(0.3, -0.2, 0.5) +
                    R * Eigen::Vector3d(n(rng), n(rng), n(rng)).cwiseProduct(spread));
    const FittedCapsule f = fitEnclosingCapsule(pts);
    EXPECT_TRUE(encloses(f.p_A, f.p_B, f.radius_m, pts)) << spread.transpose();
    // Never worse than the bounding sphere about the centroid (one of the candidates).
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= static_cast<double>(pts.size());
    double r = 0.0;
    for (const auto& p : pts) r = std::max(r, (p - c).norm());
    const double len = (f.p_A - f.p_B).norm();
    EXPECT_LE(f.radius_m * f.radius_m * (len + 4.0 / 3.0 * f.radius_m),
              4.0 / 3.0 * r * r * r + 1e-12);
  }
  // Points on a cylinder's rims (radius 0.05, from z = -0.1 to 0.1, tilted): that capsule. (Its
  // ends to 1e-8 m: an end moves by sqrt(2 r e) for a rounding error e in a rim point's distance
  // from the axis.)
  std::vector<Eigen::Vector3d> rim;
  for (int k = 0; k < 24; ++k)
    for (double z : {-0.1, 0.1})
      rim.push_back(R * Eigen::Vector3d(0.05 * std::cos(k * 0.2617993877991494),
                                        0.05 * std::sin(k * 0.2617993877991494), z));
  FittedCapsule f = fitEnclosingCapsule(rim);
  EXPECT_NEAR(f.radius_m, 0.05, 1e-12);
  EXPECT_TRUE(sameSegment(f.p_A, f.p_B, R * Eigen::Vector3d(0, 0, 0.1),
                          R * Eigen::Vector3d(0, 0, -0.1), 1e-8));
  // Points on a sphere: the sphere.
  std::vector<Eigen::Vector3d> sphere;
  for (int i = 0; i < 300; ++i)
    sphere.push_back(Eigen::Vector3d(1, 2, 3) +
                     0.2 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized());
  f = fitEnclosingCapsule(sphere);
  EXPECT_TRUE(encloses(f.p_A, f.p_B, f.radius_m, sphere));
  EXPECT_LT(f.radius_m, 0.2 + 1e-9);
  EXPECT_LT((f.p_A - f.p_B).norm(), 0.02);
  EXPECT_THROW(fitEnclosingCapsule({}), std::invalid_argument);
}

TEST(RobotModelCapsuleFit, ReadsAsciiAndBinaryStlAndObjVertices) {
  TempDir dir;
  const std::vector<std::array<Eigen::Vector3f, 3>> tris = {
      {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 0)},
      {Eigen::Vector3f(0, 0, 2), Eigen::Vector3f(1, 0, 2), Eigen::Vector3f(0, 1, 2)}};
  dir.write("b.stl", binaryStl(tris));
  dir.write("a.STL",
            "solid a\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
            "   vertex 0 1 0\n  endloop\n endfacet\nendsolid a\n");
  dir.write("m.obj", "# OBJ\nv 0 0 0\nv 1 0 0 1.0\nvn 0 0 1\nvt 0 0\nv 0 1 2\nf 1 2 3\n");
  const MeshVertices b = readMeshVertices(dir.path / "b.stl");
  ASSERT_TRUE(b.error.empty()) << b.error;
  ASSERT_EQ(b.vertices.size(), 6u);
  EXPECT_EQ(b.vertices[4], Eigen::Vector3d(1, 0, 2));
  const MeshVertices a = readMeshVertices(dir.path / "a.STL");
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_EQ(a.vertices.size(), 3u);
  EXPECT_EQ(a.vertices[1], Eigen::Vector3d(1, 0, 0));
  const MeshVertices o = readMeshVertices(dir.path / "m.obj");
  ASSERT_TRUE(o.error.empty()) << o.error;
  ASSERT_EQ(o.vertices.size(), 3u);
  EXPECT_EQ(o.vertices[2], Eigen::Vector3d(0, 1, 2));
  // What cannot be read says why.
  dir.write("bad.stl", "solid x\n vertex 1 2\n");
  dir.write("cut.stl", binaryStl(tris).substr(0, 120));
  dir.write("h.dae", "<COLLADA/>");
  dir.write("bad.obj", "v 0 0 0\nvn 0 0 1\nv 1 nan-ish 0\n");
  dir.write("empty.obj", "# nothing\nf 1 2 3\n");
  EXPECT_NE(readMeshVertices(dir.path / "bad.stl").error.find("line 2"), std::string::npos);
  const MeshVertices bad_obj = readMeshVertices(dir.path / "bad.obj");
  EXPECT_EQ(bad_obj.error, "OBJ line 3: expected 'v x y z'");
  EXPECT_TRUE(bad_obj.vertices.empty());
  EXPECT_FALSE(readMeshVertices(dir.path / "empty.obj").error.empty());
  EXPECT_FALSE(readMeshVertices(dir.path / "cut.stl").error.empty());
  EXPECT_NE(readMeshVertices(dir.path / "h.dae").error.find("unsupported mesh format '.dae'"),
            std::string::npos);
  EXPECT_FALSE(readMeshVertices(dir.path / "none.stl").error.empty());
}

TEST(RobotModelCapsuleFit, FindsMeshesByPackageUriRelativeAndAbsolutePath) {
  TempDir dir;
  dir.write("ws/pkg_a/meshes/x.stl", "solid\n");
  dir.write("ws/pkg_b/y.obj", "v 0 0 0\n");
  const fs::path urdf_dir = dir.path / "ws" / "pkg_a" / "urdf";
  fs::create_directories(urdf_dir);
  std::string why;
  // The URDF's package is a parent folder of its own...
  EXPECT_EQ(resolveMeshPath("package://pkg_a/meshes/x.stl", urdf_dir, &why),
            dir.path / "ws" / "pkg_a" / "meshes" / "x.stl");
  // ... or another package beside it.
  EXPECT_EQ(resolveMeshPath("package://pkg_b/y.obj", urdf_dir, &why),
            dir.path / "ws" / "pkg_b" / "y.obj");
  EXPECT_EQ(resolveMeshPath("../meshes/x.stl", urdf_dir, &why), urdf_dir / "../meshes/x.stl");
  const fs::path abs = dir.path / "ws" / "pkg_b" / "y.obj";
  EXPECT_EQ(resolveMeshPath(abs.string(), urdf_dir, &why), abs);
  EXPECT_EQ(resolveMeshPath("file://" + abs.string(), urdf_dir, &why), abs);
  EXPECT_TRUE(resolveMeshPath("package://pkg_c/z.stl", urdf_dir, &why).empty());
  EXPECT_NE(why.find("no folder 'pkg_c'"), std::string::npos) << why;
  EXPECT_TRUE(resolveMeshPath("package://nopath", urdf_dir, &why).empty());
  EXPECT_TRUE(resolveMeshPath("x.stl", urdf_dir, &why).empty());
  EXPECT_EQ(why, "not found");
}

// A body loaded from a file finds its meshes beside it: a binary STL, scaled (mm to m) and
// placed, gives the capsule enclosing its vertices; an unsupported format and a malformed STL are
// structure fits whose warnings say why; a missing mesh beside a cylinder is left out (warned),
// the cylinder kept.
TEST(RobotModelCapsuleFit, LoadedBodyFitsItsMeshesAndWarnsForTheRest) {
  TempDir dir;
  // A 40 x 40 x 180 mm box-shaped forearm mesh (12 triangles' worth of corners, in mm).
  std::vector<std::array<Eigen::Vector3f, 3>> tris;
  std::vector<Eigen::Vector3d> corners_m;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f c(i & 1 ? 20.f : -20.f, i & 2 ? 20.f : -20.f, i & 4 ? 90.f : -90.f);
    corners_m.push_back(Eigen::Vector3d(0, 0, -0.125) + 0.001 * c.cast<double>());
    tris.push_back({c, c, c});
  }
  dir.write("meshes/forearm.stl", binaryStl(tris));
  dir.write("meshes/hand.dae", "<COLLADA/>");
  dir.write("meshes/hand.stl", "solid broken\n vertex 0 0\n");
  std::string xml = withCollision(
      "l_forearm", "<mesh filename=\"meshes/forearm.stl\" scale=\"0.001 0.001 0.001\"/>");
  xml =
      xml.replace(xml.find("<collision>", xml.find("<link name=\"l_hand\">")),
                  std::string("<collision>").size(),
                  "<collision><geometry><mesh filename=\"meshes/hand.dae\"/></geometry></collision>"
                  "<collision>");
  // r_hand: only a mesh, and a broken one; r_forearm: a cylinder and a missing mesh.
  {
    const std::string tmp = xml;
    const std::size_t at = tmp.find("<link name=\"r_hand\">");
    const std::size_t col = tmp.find("<collision>", at);
    const std::size_t end = tmp.find("</collision>", col) + std::string("</collision>").size();
    xml = tmp.substr(0, col) +
          "<collision><geometry><mesh filename=\"meshes/hand.stl\"/></geometry></collision>" +
          tmp.substr(end);
    const std::size_t fore = xml.find("<collision>", xml.find("<link name=\"r_forearm\">"));
    xml.insert(fore,
               "<collision><geometry><mesh filename=\"meshes/gone.stl\"/></geometry></collision>");
  }
  dir.write("body.urdf", xml);
  const RobotModel m = RobotModel::load(dir.path / "body.urdf");
  // l_forearm: fitted to the STL.
  const Capsule& f = m.capsules().at(static_cast<std::size_t>(m.capsuleIndex("l_forearm")));
  EXPECT_TRUE(encloses(f.p_FA, f.p_FB, f.radius_m, corners_m, 1e-7));
  EXPECT_NEAR(f.radius_m, 0.02 * std::sqrt(2.0), 1e-7);
  // l_hand: the .dae is not read but the hand's cylinder is; r_hand: guessed; r_forearm: its
  // cylinder.
  std::map<std::string, int> per_link;
  for (const Capsule& c : m.capsules()) ++per_link[c.link];
  EXPECT_EQ(per_link["l_hand"], 1);
  EXPECT_EQ(per_link["r_hand"], 1);
  EXPECT_EQ(per_link["r_forearm"], 1);
  EXPECT_EQ(m.capsules().size(), 8u);
  const RobotModel ref = RobotModel::load(config::referenceUrdfPath());
  const Capsule& rf = m.capsules().at(static_cast<std::size_t>(m.capsuleIndex("r_forearm")));
  const Capsule& rr = ref.capsules().at(static_cast<std::size_t>(ref.capsuleIndex("r_forearm")));
  EXPECT_EQ(rf.radius_m, rr.radius_m);
  ASSERT_EQ(m.warnings().size(), 3u);
  const std::string src = (dir.path / "body.urdf").string();
  auto warningFor = [&](const std::string& link) {
    for (const auto& w : m.warnings())
      if (w.find("link '" + link + "'") != std::string::npos) return w;
    return std::string();
  };
  EXPECT_TRUE(std::regex_search(
      warningFor("l_hand"),
      std::regex("^" + std::regex_replace(src, std::regex("[.^$|()\\[\\]{}*+?\\\\]"), "\\$&") +
                 ":[0-9]+: warning: link 'l_hand': collision mesh left out \\(meshes/hand.dae: "
                 "unsupported mesh format '.dae' \\(STL and OBJ meshes are read\\)\\); its "
                 "self-collision capsules are its other collision geometry's$")))
      << warningFor("l_hand");
  EXPECT_NE(warningFor("r_hand").find("has only mesh collision geometry (meshes/hand.stl: ASCII "
                                      "STL line 2: expected 'vertex x y z'); its self-collision "
                                      "capsule was fitted from the link frame"),
            std::string::npos)
      << warningFor("r_hand");
  EXPECT_NE(warningFor("r_forearm").find("meshes/gone.stl: not found"), std::string::npos)
      << warningFor("r_forearm");
}

// A leaf link (no child joint) is guessed from its centre of mass; at its joint without one, as
// a sphere sized from its parent.
TEST(RobotModelCapsuleFit, LeafLinksAreGuessedFromTheirCentreOfMassOrParent) {
  std::string xml = withCollision("head", "<mesh filename=\"nowhere/head.stl\"/>");
  // l_fingers (a leaf, centre of mass 4 cm down) gets a missing mesh too.
  const std::string fingers = "<link name=\"l_fingers\">";
  xml.replace(xml.find(fingers), fingers.size(),
              fingers +
                  "<collision><geometry><mesh filename=\"nowhere/f.stl\"/></geometry>"
                  "</collision>");
  const RobotModel m = RobotModel::fromString(xml, "leaf.urdf");
  const Capsule& h = m.capsules().at(static_cast<std::size_t>(m.capsuleIndex("head")));
  // head: centre of mass (0, 0, 0.09): segment to twice it; radius a sixth of 0.18 m (longer
  // than the neck's 0.06 m).
  EXPECT_TRUE(
      sameSegment(h.p_FA, h.p_FB, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.18), 1e-12));
  EXPECT_NEAR(h.radius_m, 0.18 / 6.0, 1e-12);
  const Capsule& f = m.capsules().at(static_cast<std::size_t>(m.capsuleIndex("l_fingers")));
  EXPECT_EQ(f.chain, 0);
  EXPECT_EQ(f.segment, 4);
  // In the wrist frame J4: the hand joint is at (0, 0, -0.06), the fingers' centre of mass 0.04 m
  // below it: segment -0.06 .. -0.14; radius a sixth of max(0.08, the hand's 0.06) m.
  EXPECT_TRUE(sameSegment(f.p_FA, f.p_FB, Eigen::Vector3d(0, 0, -0.06),
                          Eigen::Vector3d(0, 0, -0.14), 1e-12));
  EXPECT_NEAR(f.radius_m, 0.08 / 6.0, 1e-12);
  ASSERT_EQ(m.warnings().size(), 2u);
  for (const auto& w : m.warnings())
    EXPECT_NE(w.find("its self-collision capsule was fitted from the link frame and its centre "
                     "of mass: "),
              std::string::npos)
        << w;
  // A link at its joint without children or inertia: a sphere at the joint, sized from the
  // nearest ancestor with a segment (l_shoulder_roll_link's parent l_shoulder_link has none:
  // the torso's, straight up to the neck joint, 0.56 m).
  xml = referenceText();
  const std::string roll = "<link name=\"l_shoulder_roll_link\">";
  const std::size_t at = xml.find(roll);
  xml.replace(at, xml.find("</link>", at) - at,
              roll + "<collision><geometry><mesh filename=\"x.stl\"/></geometry></collision>");
  const RobotModel s = RobotModel::fromString(xml, "sphere.urdf");
  const Capsule& c =
      s.capsules().at(static_cast<std::size_t>(s.capsuleIndex("l_shoulder_roll_link")));
  EXPECT_EQ(c.chain, 0);
  EXPECT_EQ(c.segment, 1);
  EXPECT_EQ(c.p_FA, Eigen::Vector3d::Zero());
  EXPECT_EQ(c.p_FB, Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.radius_m, 0.56 / 6.0, 1e-12);
  ASSERT_EQ(s.warnings().size(), 1u);
  EXPECT_NE(s.warnings()[0].find("its self-collision capsule was fitted as a sphere at the link "
                                 "frame, radius 0.093 m (a sixth of the segment of link 'torso')"),
            std::string::npos)
      << s.warnings()[0];
}

// --- a body without collision geometry --------------------------------------------------------

TEST(RobotModelNoCollision, LoadsWithOneWarningAndNoCapsules) {
  const std::string xml = withoutCollisions();
  ASSERT_EQ(xml.find("<collision"), std::string::npos);
  const RobotModel m = RobotModel::fromString(xml, "bare.urdf");
  EXPECT_TRUE(m.capsules().empty());
  ASSERT_EQ(m.warnings().size(), 1u);
  EXPECT_EQ(m.warnings()[0],
            "bare.urdf:" + std::to_string(lineOf(xml, "<robot name=")) +
                ": warning: robot 'coverbal_upper_body' has no self-collision capsules (no link "
                "has collision geometry they could be made from); self-collision avoidance is off "
                "for this body");
  EXPECT_EQ(m.capsuleIndex("l_hand"), -1);
  RobotData d(m);
  updateCapsules(m, d);  // nothing to update
  EXPECT_TRUE(d.capsules_W.empty());
}

// The DLS IK on such a body: no pairs, no constraints, an infinite clearance, and it still
// tracks (even into where the torso is: nothing keeps the hand out).
TEST(DlsIkWithoutCapsules, StepsAndSolvesWithoutSelfCollisionPairs) {
  const RobotModel m = RobotModel::fromString(withoutCollisions(), "bare.urdf");
  const ik::IkSolver ik(m);
  ik::IkData d(m);
  for (Side s : {Side::kLeft, Side::kRight}) EXPECT_TRUE(ik.collisionPairs(s).empty());
  d.q_arm[0] << 0.0, 0.12, 0.0, -0.35, 0.0;
  d.q_arm[1] << 0.0, -0.12, 0.0, -0.35, 0.0;
  ik.updateKinematics(d);
  EXPECT_EQ(ik.minClearance(Side::kLeft, d), std::numeric_limits<double>::infinity());
  ArmJoints q_goal;
  q_goal << -0.6, 0.3, 0.2, -1.2, 0.1;
  ArmData goal;
  forwardKinematics(m.arm(Side::kLeft), q_goal, goal);
  ik::ArmTarget t;
  t.p_WH = goal.X_WT.translation();
  for (int k = 0; k < 2000; ++k) {
    ik.stepArm(Side::kLeft, t, 1e-3, d);
    ASSERT_TRUE(d.q_arm[0].allFinite() && d.dq_arm[0].allFinite()) << "tick " << k;
  }
  double pe = 0.0, oe = 0.0;
  ik.taskError(Side::kLeft, t, d, pe, oe);
  EXPECT_LT(pe, 1e-3);
  EXPECT_EQ(d.arm[0].active_collision_constraints, 0);
  // A wrist goal inside the torso's volume (the reference would keep the hand out): reached.
  t.p_WH = Eigen::Vector3d(0.05, 0.08, 0.2);
  ik::IkData e(m);
  e.q_arm[0] = d.q_arm[0];
  const ik::SolveResult r = ik.solveArm(Side::kLeft, t, e);
  EXPECT_TRUE(std::isfinite(r.position_error_m));
  EXPECT_TRUE(e.q_arm[0].allFinite());
  EXPECT_EQ(r.min_clearance_m, std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace coverbal::model

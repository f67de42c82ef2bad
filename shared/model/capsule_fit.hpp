// Self-collision capsules for URDF collision geometry that is not already one: an enclosing
// capsule fitted to a point set (a <box>'s corners, a <mesh>'s vertices), and the mesh reading
// it needs (STL, ASCII and binary; OBJ vertex lines). Configure-time only (allocates, reads
// files); RobotModel's loader uses it, tests call it directly.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace coverbal::model {

// The points within radius_m of segment AB (A = B: a sphere).
struct FittedCapsule {
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

// A capsule that encloses every point (exactly, up to rounding), the smallest by volume among
// these candidates: for each principal direction u of the covariance of the distinct points
// (Eigen's SelfAdjointEigenSolver), the axis line along u through the centre of the smallest
// circle holding the points' projections on the plane normal to u, with that circle's radius,
// and the segment the shortest stretch of the line whose capsule of that radius still holds every
// point (each end pulled in as far as the points near it allow: a cylinder's rim vertices keep
// the segment at the cylinder's ends, a sphere's collapse it to the centre); and the sphere about
// the centroid. Elongated shapes get their major axis, round ones a sphere; where the points
// crowd (a mesh's detail) moves neither the axis line nor the radius. Throws
// std::invalid_argument for no points or non-finite ones; a result of radius 0 (every point on
// one line) is the caller's to reject.
FittedCapsule fitEnclosingCapsule(const std::vector<Eigen::Vector3d>& points);

// The capsule fitted to a box of the given full edge lengths (centred, axis-aligned): through
// fitEnclosingCapsule of its 8 corners, so it encloses the box (conservative, as a self-collision
// capsule must be). For a box whose longest edge is clearly the longest that is the capsule along
// that edge, as long as the edge, with the radius half the diagonal of the cross-section (the
// corners lie on its rim; the end caps bulge out by that radius); for a near-cube, the sphere
// through the corners (smaller than any axis capsule).
FittedCapsule boxCapsule(const Eigen::Vector3d& size_m);

// Vertices of a mesh file in its own units and frame: STL (binary when the file's size is the
// 84 + 50 n bytes its triangle count n says, else ASCII "vertex x y z" lines) or Wavefront OBJ
// ("v x y z" lines), chosen by the extension (case-insensitive). error is set (and vertices
// empty) when the file cannot be read: not found, not an STL or OBJ, malformed, no vertices.
struct MeshVertices {
  std::vector<Eigen::Vector3d> vertices;
  std::string error;
};
MeshVertices readMeshVertices(const std::filesystem::path& file);

// The file a URDF <mesh filename> names, for a URDF in folder urdf_dir: "package://PKG/REST" is
// looked for as D/PKG/REST and, where D's own name is PKG, D/REST, for D = urdf_dir and each of
// its parents (a URDF in PKG/urdf/ or in PKG/ itself, or beside PKG); "file://" and absolute
// paths as they are; any other path relative to urdf_dir. Returns the path when the file
// exists, else an empty path with *why saying what was looked for.
std::filesystem::path resolveMeshPath(std::string_view filename,
                                      const std::filesystem::path& urdf_dir, std::string* why);

}  // namespace coverbal::model

#include "shared/model/capsule_fit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace coverbal::model {

namespace {

constexpr double kPi = 3.14159265358979323846;

double capsuleVolume(double radius, double length) {
  return kPi * radius * radius * length + 4.0 / 3.0 * kPi * radius * radius * radius;
}

struct Circle {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0.0;
};

bool outside(const Circle& k, const Eigen::Vector2d& p) {
  return (p - k.c).norm() > k.r * (1.0 + 1e-12) + 1e-300;
}

Circle diameter(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {0.5 * (a + b), 0.5 * (a - b).norm()};
}

// The circle through a, b, c; for (nearly) collinear points the one on their farthest pair.
Circle circumcircle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (!(std::abs(d) > 1e-14 * ab.norm() * ac.norm())) {  // sin(angle at a) ~ 0
    Circle k = diameter(a, b);
    for (const Circle& o : {diameter(a, c), diameter(b, c)})
      if (o.r > k.r) k = o;
    return k;
  }
  const Eigen::Vector2d o((ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm()) / d,
                          (ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm()) / d);
  return {a + o, o.norm()};
}

// The smallest circle holding every point (Welzl's algorithm, iterative, in a fixed shuffled
// order: expected linear time whatever order the mesh file lists its vertices in).
Circle smallestCircle(std::vector<Eigen::Vector2d> p) {
  std::mt19937 rng(1);
  std::shuffle(p.begin(), p.end(), rng);
  Circle k{p[0], 0.0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (!outside(k, p[i])) continue;
    k = {p[i], 0.0};
    for (std::size_t j = 0; j < i; ++j) {
      if (!outside(k, p[j])) continue;
      k = diameter(p[i], p[j]);
      for (std::size_t m = 0; m < j; ++m)
        if (outside(k, p[m])) k = circumcircle(p[i], p[j], p[m]);
    }
  }
  return k;
}

// The enclosing capsule along unit axis u (v1, v2 completing an orthonormal basis), relative to
// the points' centroid c (see fitEnclosingCapsule).
FittedCapsule alongAxis(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& u, const Eigen::Vector3d& v1,
                        const Eigen::Vector3d& v2) {
  // The axis line: through the centre of the smallest circle holding the points' projections on
  // the plane normal to u (not through the centroid: a mesh's vertices crowd where its detail is).
  std::vector<Eigen::Vector2d> q(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    q[i] = Eigen::Vector2d((points[i] - c).dot(v1), (points[i] - c).dot(v2));
  const Circle k = smallestCircle(q);
  const Eigen::Vector3d o = c + k.c.x() * v1 + k.c.y() * v2;
  std::vector<double> t(points.size()), d(points.size());
  double r = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d w = points[i] - o;
    t[i] = w.dot(u);
    d[i] = (w - t[i] * u).norm();
    r = std::max(r, d[i]);  // the circle's radius, but exactly what the points need
  }
  // A point (t, d) lies in the capsule [lo, hi] x radius r iff lo - s <= t <= hi + s with
  // s = sqrt(r^2 - d^2) (within the cylinder, or within r of the nearer end). The shortest
  // segment: hi = max(t - s), lo = min(t + s); lo > hi means a single centre in [hi, lo] holds
  // every point, a sphere.
  double hi = -std::numeric_limits<double>::infinity();
  double lo = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double s = std::sqrt(std::max(0.0, r * r - d[i] * d[i]));
    hi = std::max(hi, t[i] - s);
    lo = std::min(lo, t[i] + s);
  }
  if (lo > hi) lo = hi = 0.5 * (lo + hi);
  return {o + hi * u, o + lo * u, r};
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

constexpr std::uintmax_t kMaxMeshBytes = 256u * 1024u * 1024u;

bool readFile(const std::filesystem::path& file, std::string& out, std::string& error) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) {
    error = "not readable (" + ec.message() + ")";
    return false;
  }
  if (size > kMaxMeshBytes) {
    error = "larger than 256 MiB; not read";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    error = "cannot be opened";
    return false;
  }
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    error = "read error";
    return false;
  }
  return true;
}

float littleEndianFloat(const char* p) {
  std::uint32_t u = 0;
  for (int i = 3; i >= 0; --i) u = (u << 8) | static_cast<unsigned char>(p[i]);
  return std::bit_cast<float>(u);
}

// The vertices of a text mesh: every line whose first word is `keyword` (any letter case where
// any_case) reads "keyword x y z"; other lines are skipped. false, no vertices and out.error
// naming the line where one is malformed; `format` names the format in that message.
bool readVertexLines(const std::string& data, const std::string& keyword, bool any_case,
                     const char* format, MeshVertices& out) {
  std::istringstream in(data);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word) || (any_case ? lower(word) : word) != keyword) continue;
    double x = 0, y = 0, z = 0;
    if (!(ls >> x >> y >> z)) {
      out.vertices.clear();
      out.error = std::string(format) + " line " + std::to_string(line_no) + ": expected '" +
                  keyword + " x y z'";
      return false;
    }
    out.vertices.emplace_back(x, y, z);
  }
  return true;
}

void readStl(const std::string& data, MeshVertices& out) {
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    for (int i = 3; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(data[80 + i]);
    if (84u + 50u * static_cast<std::uint64_t>(n) == data.size()) {
      out.vertices.reserve(3u * n);
      for (std::uint32_t k = 0; k < n; ++k) {
        const char* tri = data.data() + 84 + 50 * static_cast<std::size_t>(k) + 12;  // skip normal
        for (int v = 0; v < 3; ++v)
          out.vertices.emplace_back(littleEndianFloat(tri + 12 * v),
                                    littleEndianFloat(tri + 12 * v + 4),
                                    littleEndianFloat(tri + 12 * v + 8));
      }
      if (n == 0) out.error = "binary STL without triangles";
      return;
    }
  }
  // ASCII: "vertex x y z" wherever it stands (solid / facet / outer loop are not checked).
  if (!readVertexLines(data, "vertex", true, "ASCII STL", out)) return;
  if (out.vertices.empty())
    out.error = data.rfind("solid", 0) == 0
                    ? "ASCII STL without vertices"
                    : "neither a binary STL (its size is not the 84 + 50 n bytes its triangle "
                      "count says) nor an ASCII STL";
}

void readObj(const std::string& data, MeshVertices& out) {
  if (!readVertexLines(data, "v", false, "OBJ", out)) return;  // vn, vt, f, comments: skipped
  if (out.vertices.empty()) out.error = "OBJ without vertices ('v x y z' lines)";
}

}  // namespace

FittedCapsule fitEnclosingCapsule(const std::vector<Eigen::Vector3d>& input) {
  if (input.empty()) throw std::invalid_argument("fitEnclosingCapsule: no points");
  for (const Eigen::Vector3d& p : input)
    if (!p.allFinite()) throw std::invalid_argument("fitEnclosingCapsule: non-finite point");
  // Each point once (an STL repeats a vertex for every triangle that has it, unevenly).
  std::vector<Eigen::Vector3d> points = input;
  const auto less = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(points.begin(), points.end(), less);
  points.erase(std::unique(points.begin(), points.end()), points.end());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) cov += (p - c) * (p - c).transpose();
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  // The sphere about the centroid first, then the axes from the major one down: the first of
  // equal volumes is kept.
  double r_sphere = 0.0;
  for (const Eigen::Vector3d& p : points) r_sphere = std::max(r_sphere, (p - c).norm());
  FittedCapsule best{c, c, r_sphere};
  double best_volume = capsuleVolume(r_sphere, 0.0);
  if (es.info() != Eigen::Success) return best;
  for (int k = 2; k >= 0; --k) {
    const Eigen::Vector3d u = es.eigenvectors().col(k).normalized();
    const Eigen::Vector3d v1 = es.eigenvectors().col((k + 1) % 3).normalized();
    const Eigen::Vector3d v2 = u.cross(v1).normalized();
    const FittedCapsule f = alongAxis(points, c, u, v1, v2);
    const double v = capsuleVolume(f.radius_m, (f.p_A - f.p_B).norm());
    if (v < best_volume * (1.0 - 1e-12)) {
      best = f;
      best_volume = v;
    }
  }
  return best;
}

FittedCapsule boxCapsule(const Eigen::Vector3d& size_m) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i)
    corners.emplace_back((i & 1 ? 0.5 : -0.5) * size_m.x(), (i & 2 ? 0.5 : -0.5) * size_m.y(),
                         (i & 4 ? 0.5 : -0.5) * size_m.z());
  return fitEnclosingCapsule(corners);
}

MeshVertices readMeshVertices(const std::filesystem::path& file) {
  MeshVertices out;
  const std::string ext = lower(file.extension().string());
  if (ext != ".stl" && ext != ".obj") {
    out.error =
        "unsupported mesh format '" + file.extension().string() + "' (STL and OBJ meshes are read)";
    return out;
  }
  std::string data;
  if (!readFile(file, data, out.error)) return out;
  if (ext == ".stl")
    readStl(data, out);
  else
    readObj(data, out);
  for (const Eigen::Vector3d& v : out.vertices) {
    if (!v.allFinite()) {
      out.vertices.clear();
      out.error = "non-finite vertex coordinates";
      break;
    }
  }
  return out;
}

std::filesystem::path resolveMeshPath(std::string_view filename,
                                      const std::filesystem::path& urdf_dir, std::string* why) {
  namespace fs = std::filesystem;
  std::error_code ec;
  auto exists = [&](const fs::path& p) { return fs::is_regular_file(p, ec); };
  const std::string name(filename);
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  const fs::path base = urdf_dir.empty() ? fs::path(".") : urdf_dir;
  if (name.rfind(kPackage, 0) == 0) {
    const std::string rest = name.substr(kPackage.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) {
      if (why) *why = "not a package://PACKAGE/PATH name";
      return {};
    }
    const std::string pkg = rest.substr(0, slash);
    const fs::path rel = rest.substr(slash + 1);
    fs::path d = fs::absolute(base, ec).lexically_normal();
    if (ec) d = base;
    for (;;) {
      if (exists(d / pkg / rel)) return d / pkg / rel;
      if (d.filename() == pkg && exists(d / rel)) return d / rel;
      if (!d.has_parent_path() || d.parent_path() == d) break;
      d = d.parent_path();
    }
    if (why)
      *why = "not found (no folder '" + pkg + "' at or above the URDF's folder holds '" +
             rel.string() + "')";
    return {};
  }
  fs::path p = name.rfind(kFile, 0) == 0 ? fs::path(name.substr(kFile.size())) : fs::path(name);
  if (p.is_relative()) p = base / p;
  if (exists(p)) return p;
  if (why) *why = "not found";
  return {};
}

}  // namespace coverbal::model

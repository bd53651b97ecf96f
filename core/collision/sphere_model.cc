#include "core/collision/sphere_model.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

namespace taskseq::collision {

namespace {

// Added to every radius so that a sphere grazing a surface the exact check calls touching
// is never called clear by rounding.
constexpr double kMargin = 1e-6;

SphereSet FromLists(const std::vector<Eigen::Vector3d>& centers, const std::vector<double>& radii) {
  SphereSet set;
  set.centers.resize(3, static_cast<Eigen::Index>(centers.size()));
  set.radii.resize(static_cast<Eigen::Index>(radii.size()));
  for (size_t i = 0; i < centers.size(); ++i) {
    set.centers.col(static_cast<Eigen::Index>(i)) = centers[i];
    set.radii[static_cast<Eigen::Index>(i)] = radii[i] + kMargin;
  }
  return set;
}

// Spheres over k equal slabs of [-half_length, half_length] along `axis`, each of radius
// sqrt(cross_radius^2 + (slab/2)^2): the slab's bounding sphere when every cross-section lies
// within cross_radius of the axis.
void AxisSlabs(const Eigen::Vector3d& axis, double half_length, double cross_radius, int k,
               std::vector<Eigen::Vector3d>& centers, std::vector<double>& radii) {
  const double slab = 2.0 * half_length / k;
  for (int j = 0; j < k; ++j) {
    centers.emplace_back(axis * (-half_length + (j + 0.5) * slab));
    radii.push_back(std::hypot(cross_radius, slab / 2.0));
  }
}

int SlabCount(double length, double width, int max_spheres) {
  const double k = width > 0.0 ? std::ceil(length / width) : 1.0;
  return static_cast<int>(std::clamp(k, 1.0, static_cast<double>(std::max(1, max_spheres))));
}

SphereSet BoxSpheres(const Eigen::Vector3d& size, int max_spheres) {
  int a = 0;
  size.maxCoeff(&a);
  const double b = size[(a + 1) % 3];
  const double c = size[(a + 2) % 3];
  std::vector<Eigen::Vector3d> centers;
  std::vector<double> radii;
  AxisSlabs(Eigen::Vector3d::Unit(a), size[a] / 2.0, std::hypot(b, c) / 2.0,
            SlabCount(size[a], std::max(b, c), max_spheres), centers, radii);
  return FromLists(centers, radii);
}

// A cylinder (or a capsule's side) by slabs along z; a capsule's end caps by spheres of its
// radius when there is room for them, or else by widening every slab's sphere to hold them.
SphereSet CapsuleSpheres(double radius, double length, bool capsule, int max_spheres) {
  std::vector<Eigen::Vector3d> centers;
  std::vector<double> radii;
  const bool caps = capsule && max_spheres >= 3;
  const int slabs = SlabCount(length, radius, caps ? max_spheres - 2 : max_spheres);
  AxisSlabs(Eigen::Vector3d::UnitZ(), length / 2.0, radius, slabs, centers, radii);
  if (caps) {
    for (const double z : {-length / 2.0, length / 2.0}) {
      centers.emplace_back(0.0, 0.0, z);
      radii.push_back(radius);
    }
  } else if (capsule) {
    for (double& r : radii) r = radius + length / (2.0 * slabs);
  }
  return FromLists(centers, radii);
}

// A cluster of a mesh's triangles and the sphere that holds all their vertices.
struct TriangleCluster {
  std::vector<int> triangles;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// A small ball around the cluster's vertices: the better of its box's centre and a
// Badoiu-Clarkson walk towards the farthest vertex (a (1 + 1/sqrt(steps)) approximation of
// the smallest ball). Either way every vertex is inside. The vertices are gathered into
// columns first, so that each farthest-vertex scan is one vectorised pass.
void FitBall(const TriangleMesh& mesh, TriangleCluster& cluster) {
  std::vector<int> vertices;
  for (const int t : cluster.triangles) {
    for (const int v : mesh.triangles[t]) vertices.push_back(v);
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(vertices.size()));
  for (size_t i = 0; i < vertices.size(); ++i) {
    points.col(static_cast<Eigen::Index>(i)) = mesh.vertices[vertices[i]];
  }
  const auto farthest = [&](const Eigen::Vector3d& c) {
    Eigen::Index far = 0;
    const double d2 = (points.colwise() - c).colwise().squaredNorm().maxCoeff(&far);
    return std::pair(far, std::sqrt(d2));
  };
  cluster.center = (points.rowwise().minCoeff() + points.rowwise().maxCoeff()) / 2.0;
  cluster.radius = farthest(cluster.center).second;
  Eigen::Vector3d c = cluster.center;
  constexpr int kSteps = 64;
  for (int step = 1; step <= kSteps; ++step) {
    const auto [far, r] = farthest(c);
    if (r < cluster.radius) std::tie(cluster.center, cluster.radius) = std::pair(c, r);
    c += (points.col(far) - c) / (step + 1.0);
  }
}

// Splits a cluster in two at the median of its triangles' centroids along its widest axis;
// false if it cannot be split.
bool Split(const TriangleMesh& mesh, const TriangleCluster& cluster, TriangleCluster& a,
           TriangleCluster& b) {
  if (cluster.triangles.size() < 2) return false;
  std::vector<std::pair<Eigen::Vector3d, int>> centroids;
  Eigen::AlignedBox3d box;
  for (const int t : cluster.triangles) {
    const auto& tri = mesh.triangles[t];
    centroids.emplace_back(
        (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0, t);
    box.extend(centroids.back().first);
  }
  int axis = 0;
  box.sizes().maxCoeff(&axis);
  if (!(box.sizes()[axis] > 0.0)) return false;
  const auto middle = centroids.begin() + static_cast<std::ptrdiff_t>(centroids.size() / 2);
  std::nth_element(centroids.begin(), middle, centroids.end(),
                   [&](const auto& x, const auto& y) { return x.first[axis] < y.first[axis]; });
  a = {};
  b = {};
  for (auto it = centroids.begin(); it != centroids.end(); ++it) {
    (it < middle ? a : b).triangles.push_back(it->second);
  }
  FitBall(mesh, a);
  FitBall(mesh, b);
  return true;
}

// The mesh with every triangle bisected across its longest edge until no edge is longer than
// `max_edge` (or the triangle budget is spent): the same surface, in pieces small enough for
// tight balls. Long thin triangles are common in low-polygon collision meshes, and no ball
// that holds one is smaller than half its length.
TriangleMesh Subdivided(const TriangleMesh& mesh, double max_edge) {
  constexpr size_t kMaxTriangles = 50000;
  TriangleMesh fine{mesh.vertices, {}};
  std::vector<std::array<int, 3>> pending(mesh.triangles.rbegin(), mesh.triangles.rend());
  while (!pending.empty()) {
    const std::array<int, 3> tri = pending.back();
    pending.pop_back();
    int longest = 0;
    double length = 0.0;
    for (int e = 0; e < 3; ++e) {
      const double l = (fine.vertices[tri[e]] - fine.vertices[tri[(e + 1) % 3]]).norm();
      if (l > length) std::tie(longest, length) = std::pair(e, l);
    }
    if (length <= max_edge || fine.triangles.size() + pending.size() >= kMaxTriangles) {
      fine.triangles.push_back(tri);
      continue;
    }
    const int a = tri[longest];
    const int b = tri[(longest + 1) % 3];
    const int c = tri[(longest + 2) % 3];
    const Eigen::Vector3d middle = (fine.vertices[a] + fine.vertices[b]) / 2.0;
    fine.vertices.push_back(middle);
    const int m = static_cast<int>(fine.vertices.size()) - 1;
    pending.push_back({a, m, c});
    pending.push_back({m, b, c});
  }
  return fine;
}

// Top-down: the cluster with the largest ball is split until there are max_spheres of them
// or none can be split. Each triangle stays in exactly one cluster, whose ball holds it.
SphereSet MeshSpheres(const TriangleMesh& coarse, int max_spheres) {
  Eigen::AlignedBox3d extent;
  for (const auto& v : coarse.vertices) extent.extend(v);
  // One ball holds its triangles when it holds their corners; smaller pieces serve a split.
  TriangleMesh subdivided;
  if (max_spheres > 1) {
    subdivided = Subdivided(coarse, std::max(extent.diagonal().norm() / 50.0, 0.005));
  }
  const TriangleMesh& mesh = max_spheres > 1 ? subdivided : coarse;
  std::vector<TriangleCluster> clusters(1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    clusters[0].triangles.push_back(static_cast<int>(t));
  }
  FitBall(mesh, clusters[0]);
  std::vector<bool> splittable(1, true);
  while (static_cast<int>(clusters.size()) < max_spheres) {
    int widest = -1;
    for (size_t i = 0; i < clusters.size(); ++i) {
      if (splittable[i] && (widest < 0 || clusters[i].radius > clusters[widest].radius)) {
        widest = static_cast<int>(i);
      }
    }
    if (widest < 0) break;
    TriangleCluster a;
    TriangleCluster b;
    if (!Split(mesh, clusters[widest], a, b)) {
      splittable[widest] = false;
      continue;
    }
    clusters[widest] = std::move(a);
    clusters.push_back(std::move(b));
    splittable.push_back(true);
  }
  std::vector<Eigen::Vector3d> centers;
  std::vector<double> radii;
  for (const TriangleCluster& c : clusters) {
    centers.push_back(c.center);
    radii.push_back(c.radius);
  }
  return FromLists(centers, radii);
}

}  // namespace

SphereSet EnclosingSpheres(const Shape& shape, int max_spheres) {
  switch (shape.kind) {
    case ShapeKind::kSphere:
      return FromLists({Eigen::Vector3d::Zero()}, {shape.radius});
    case ShapeKind::kBox:
      return BoxSpheres(shape.box_size, max_spheres);
    case ShapeKind::kCylinder:
      return CapsuleSpheres(shape.radius, shape.length, false, max_spheres);
    case ShapeKind::kCapsule:
      return CapsuleSpheres(shape.radius, shape.length, true, max_spheres);
    case ShapeKind::kMesh:
      if (shape.mesh && !shape.mesh->triangles.empty())
        return MeshSpheres(*shape.mesh, max_spheres);
      break;
  }
  return {};
}

ObstacleBound::ObstacleBound(Kind kind, const Eigen::Isometry3d& X_WG,
                             const Eigen::Vector3d& half_size, double radius)
    : kind_(kind),
      R_GW_(X_WG.linear().transpose()),
      p_GW_(-(X_WG.linear().transpose() * X_WG.translation())),
      half_size_(half_size),
      radius_(radius) {
  // The box in W: the bound's own box (a capsule's and a cylinder's: the segment's grown by
  // the radius) turned into W, grown by the margin so that rounding never culls a toucher.
  const Eigen::Vector3d half_G = half_size + Eigen::Vector3d::Constant(radius);
  const Eigen::Vector3d half_W = X_WG.linear().cwiseAbs() * half_G;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(kMargin);
  box_W_ = Eigen::AlignedBox3d(X_WG.translation() - half_W - margin,
                               X_WG.translation() + half_W + margin);
}

ObstacleBound ObstacleBound::Of(const Obstacle& obstacle) {
  const Shape& s = obstacle.shape;
  switch (s.kind) {
    case ShapeKind::kSphere:
      return {Kind::kSphere, obstacle.X_WG, Eigen::Vector3d::Zero(), s.radius};
    case ShapeKind::kCylinder:
      return {Kind::kCylinder, obstacle.X_WG, Eigen::Vector3d(0, 0, s.length / 2), s.radius};
    case ShapeKind::kCapsule:
      return {Kind::kCapsule, obstacle.X_WG, Eigen::Vector3d(0, 0, s.length / 2), s.radius};
    case ShapeKind::kBox:
      return {Kind::kBox, obstacle.X_WG, s.box_size / 2, 0.0};
    case ShapeKind::kMesh:
      break;
  }
  Eigen::AlignedBox3d box;
  if (s.mesh) {
    for (const auto& v : s.mesh->vertices) box.extend(v);
  }
  if (box.isEmpty()) box.extend(Eigen::Vector3d::Zero());
  const Eigen::Isometry3d X_WBox = obstacle.X_WG * Eigen::Translation3d(box.center());
  return {Kind::kBox, X_WBox, box.sizes() / 2, 0.0};
}

// Scalar on purpose: the same per-kind distances as AnyTouches, but passing one sphere as a
// span to it made the sphere pass 7 % slower (most calls are a link's ball, one at a time).
bool ObstacleBound::DistanceTouches(const Eigen::Vector3d& c_W, double r) const {
  const Eigen::Vector3d p = R_GW_ * c_W + p_GW_;
  const auto gap = [](double v, double half) { return std::max(std::abs(v) - half, 0.0); };
  switch (kind_) {
    case Kind::kBox:
      return Eigen::Vector3d(gap(p.x(), half_size_.x()), gap(p.y(), half_size_.y()),
                             gap(p.z(), half_size_.z()))
                 .squaredNorm() < r * r;
    case Kind::kSphere:
      return p.squaredNorm() < (r + radius_) * (r + radius_);
    case Kind::kCylinder: {
      const double radial = gap(std::hypot(p.x(), p.y()), radius_);
      const double axial = gap(p.z(), half_size_.z());
      return radial * radial + axial * axial < r * r;
    }
    case Kind::kCapsule: {
      const double axial = gap(p.z(), half_size_.z());
      return p.x() * p.x() + p.y() * p.y() + axial * axial < (r + radius_) * (r + radius_);
    }
  }
  return true;
}

bool ObstacleBound::AnyTouches(const SphereSpan& spheres) const {
  using Column = Eigen::Map<const Eigen::ArrayXd>;
  const Column x_W(spheres.x, spheres.size);
  const Column y_W(spheres.y, spheres.size);
  const Column z_W(spheres.z, spheres.size);
  const Column r(spheres.r, spheres.size);
  // One fused pass per bound kind: the centres into G and their distance, no temporaries.
  const auto x = R_GW_(0, 0) * x_W + R_GW_(0, 1) * y_W + R_GW_(0, 2) * z_W + p_GW_.x();
  const auto y = R_GW_(1, 0) * x_W + R_GW_(1, 1) * y_W + R_GW_(1, 2) * z_W + p_GW_.y();
  const auto z = R_GW_(2, 0) * x_W + R_GW_(2, 1) * y_W + R_GW_(2, 2) * z_W + p_GW_.z();
  switch (kind_) {
    case Kind::kBox:
      return ((x.abs() - half_size_.x()).max(0.0).square() +
                  (y.abs() - half_size_.y()).max(0.0).square() +
                  (z.abs() - half_size_.z()).max(0.0).square() <
              r.square())
          .any();
    case Kind::kSphere:
      return (x.square() + y.square() + z.square() < (r + radius_).square()).any();
    case Kind::kCylinder:
      return (((x.square() + y.square()).sqrt() - radius_).max(0.0).square() +
                  (z.abs() - half_size_.z()).max(0.0).square() <
              r.square())
          .any();
    case Kind::kCapsule:
      return (x.square() + y.square() + (z.abs() - half_size_.z()).max(0.0).square() <
              (r + radius_).square())
          .any();
  }
  return true;
}

bool SpheresOverlap(const SphereSpan& a, const Eigen::AlignedBox3d& box_a, const SphereSpan& b,
                    const Eigen::AlignedBox3d& box_b) {
  if (!box_a.intersects(box_b)) return false;
  // Only spheres that reach the other set's box can overlap one of its spheres. b's are
  // gathered into contiguous rows, so that each of a's that reaches box_b meets them all in
  // one vector pass.
  const auto reaches = [](const SphereSpan& s, Eigen::Index i, const Eigen::AlignedBox3d& box) {
    return s.x[i] + s.r[i] > box.min().x() && s.x[i] - s.r[i] < box.max().x() &&
           s.y[i] + s.r[i] > box.min().y() && s.y[i] - s.r[i] < box.max().y() &&
           s.z[i] + s.r[i] > box.min().z() && s.z[i] - s.r[i] < box.max().z();
  };
  thread_local Eigen::Array<double, 4, Eigen::Dynamic, Eigen::RowMajor> near_b;
  near_b.resize(4, b.size);
  Eigen::Index n = 0;
  for (Eigen::Index j = 0; j < b.size; ++j) {
    if (reaches(b, j, box_a)) {
      near_b.col(n++) << b.x[j], b.y[j], b.z[j], b.r[j];
    }
  }
  if (n == 0) return false;
  const auto x = near_b.row(0).head(n);
  const auto y = near_b.row(1).head(n);
  const auto z = near_b.row(2).head(n);
  const auto r = near_b.row(3).head(n);
  for (Eigen::Index i = 0; i < a.size; ++i) {
    if (reaches(a, i, box_b) &&
        ((x - a.x[i]).square() + (y - a.y[i]).square() + (z - a.z[i]).square() <
         (r + a.r[i]).square())
            .any()) {
      return true;
    }
  }
  return false;
}

}  // namespace taskseq::collision

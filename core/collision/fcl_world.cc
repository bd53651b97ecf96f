#include "core/collision/fcl_world.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>
#include <optional>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include "absl/strings/str_cat.h"
#include "core/collision/convex_hull.h"
#include "core/collision/sphere_model.h"
#include "core/common/parallel_for.h"
#include "core/common/status_macros.h"

namespace taskseq::collision {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

// Values made from a mesh object, kept while it lives: building them dominates a world's
// creation for large meshes, and every world of a robot shares its meshes.
template <typename Key, typename Value>
class PerMeshCache {
 public:
  std::optional<Value> Find(const Key& key, const std::shared_ptr<const TriangleMesh>& mesh) {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end() || it->second.first.lock() != mesh) return std::nullopt;
    return it->second.second;
  }
  void Put(const Key& key, const std::shared_ptr<const TriangleMesh>& mesh, Value value) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end();) {
      it = it->second.first.expired() ? entries_.erase(it) : std::next(it);
    }
    entries_[key] = {mesh, std::move(value)};
  }

 private:
  std::mutex mutex_;
  std::map<Key, std::pair<std::weak_ptr<const TriangleMesh>, Value>> entries_;
};

// The BVH of a mesh, once per mesh object.
absl::StatusOr<Geometry> MeshBvh(const std::shared_ptr<const TriangleMesh>& shared,
                                 const std::string& field) {
  static PerMeshCache<const TriangleMesh*, Geometry> cache;
  if (std::optional<Geometry> known = cache.Find(shared.get(), shared)) return *known;
  const auto& mesh = *shared;
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  const auto n = static_cast<int>(mesh.vertices.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= n) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ": triangle ", t, " names vertex ", tri[k], " of ", n));
      }
    }
    triangles.emplace_back(tri[0], tri[1], tri[2]);
  }
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite())
      return absl::InvalidArgumentError(absl::StrCat(field, ": mesh vertex is not finite"));
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(triangles.size()), n);
  model->addSubModel(mesh.vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  cache.Put(shared.get(), shared, model);
  return Geometry(model);
}

// Builds the BVHs of the meshes in `shapes` side by side, largest first, into MeshBvh's
// cache: two large gripper meshes made most of a robot world's creation one after the other.
// A mesh that fails (or throws: no exception may leave a worker thread) is left for the
// caller's own MeshBvh call to report.
void PrebuildBvhs(const std::vector<const Shape*>& shapes) {
  std::vector<std::shared_ptr<const TriangleMesh>> meshes;
  for (const Shape* shape : shapes) {
    if (shape->kind == ShapeKind::kMesh && shape->mesh) meshes.push_back(shape->mesh);
  }
  std::sort(meshes.begin(), meshes.end(), [](const auto& a, const auto& b) {
    return std::pair(a->triangles.size(), a.get()) > std::pair(b->triangles.size(), b.get());
  });
  meshes.erase(std::unique(meshes.begin(), meshes.end()), meshes.end());
  common::ParallelFor(static_cast<int>(meshes.size()), 0, [&](int i, int /*worker*/) {
    try {
      MeshBvh(meshes[i], "").IgnoreError();
    } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch)
    }
  });
}

// The bounding spheres of a shape, fitted once per mesh object and count (fitting a large
// mesh takes milliseconds).
SphereSet CachedSpheres(const Shape& shape, int max_spheres) {
  if (shape.kind != ShapeKind::kMesh) return EnclosingSpheres(shape, max_spheres);
  static PerMeshCache<std::pair<const TriangleMesh*, int>, SphereSet> cache;
  const auto key = std::pair(shape.mesh.get(), max_spheres);
  if (std::optional<SphereSet> known = cache.Find(key, shape.mesh)) return *known;
  SphereSet spheres = EnclosingSpheres(shape, max_spheres);
  cache.Put(key, shape.mesh, spheres);
  return spheres;
}

// The convex bound the exact check is tried against first: a mesh's hull (null when it has
// none), or a primitive itself.
Geometry HullBound(const Shape& shape, const Geometry& exact) {
  if (shape.kind != ShapeKind::kMesh) return exact;
  static PerMeshCache<const TriangleMesh*, Geometry> cache;
  if (std::optional<Geometry> known = cache.Find(shape.mesh.get(), shape.mesh)) return *known;
  Geometry bound;
  if (std::optional<ConvexHull> hull = HullOf(*shape.mesh)) {
    auto faces = std::make_shared<std::vector<int>>();
    faces->reserve(4 * hull->triangles.size());
    for (const std::array<int, 3>& t : hull->triangles)
      faces->insert(faces->end(), {3, t[0], t[1], t[2]});
    const int num_faces = static_cast<int>(hull->triangles.size());
    bound = std::make_shared<fcl::Convexd>(
        std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(hull->vertices)), num_faces,
        std::move(faces));
    bound->computeLocalAABB();
  }
  cache.Put(shape.mesh.get(), shape.mesh, bound);
  return bound;
}

absl::StatusOr<Geometry> ToFcl(const Shape& shape, const std::string& field) {
  const auto positive = [&](double x, const char* what) -> absl::Status {
    if (!(x > 0.0) || !std::isfinite(x)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": ", what, " must be > 0, got ", x));
    }
    return absl::OkStatus();
  };
  switch (shape.kind) {
    case ShapeKind::kBox:
      for (int i = 0; i < 3; ++i) TASKSEQ_RETURN_IF_ERROR(positive(shape.box_size[i], "box size"));
      return std::make_shared<fcl::Boxd>(shape.box_size);
    case ShapeKind::kSphere:
      TASKSEQ_RETURN_IF_ERROR(positive(shape.radius, "sphere radius"));
      return std::make_shared<fcl::Sphered>(shape.radius);
    case ShapeKind::kCylinder:
      TASKSEQ_RETURN_IF_ERROR(positive(shape.radius, "cylinder radius"));
      TASKSEQ_RETURN_IF_ERROR(positive(shape.length, "cylinder length"));
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case ShapeKind::kCapsule:
      TASKSEQ_RETURN_IF_ERROR(positive(shape.radius, "capsule radius"));
      TASKSEQ_RETURN_IF_ERROR(positive(shape.length, "capsule length"));
      return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
    case ShapeKind::kMesh: {
      if (!shape.mesh || shape.mesh->triangles.empty()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": mesh has no triangles"));
      }
      return MeshBvh(shape.mesh, field);
    }
  }
  return absl::InvalidArgumentError(absl::StrCat(field, ": unknown shape kind"));
}

struct LinkShape {
  int link;
  Geometry geometry;
  Eigen::Isometry3d X_LG;
  Geometry hull;  // HullBound of geometry, with the sphere prefilter
};

bool Collides(const fcl::CollisionGeometryd* a, const Eigen::Isometry3d& X_WA,
              const fcl::CollisionGeometryd* b, const Eigen::Isometry3d& X_WB) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(a, X_WA, b, X_WB, request, result);
  return result.isCollision();
}

// Broadphase callback: stop at the first colliding pair.
struct BroadphaseData {
  bool collision = false;
};

bool BroadphaseCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* d = static_cast<BroadphaseData*>(data);
  if (d->collision) return true;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(o1, o2, request, result);
  d->collision = result.isCollision();
  return d->collision;
}

}  // namespace

// Identifies a world for per-thread caches, never reused.
std::atomic<uint64_t> next_world_id{1};

struct FclWorld::Impl {
  Impl(uint64_t id, const kinematics::SerialChain& chain, const Eigen::Isometry3d& X_WB,
       FclWorldOptions options)
      : id(id), chain(chain), X_WB(X_WB), options(std::move(options)) {}

  uint64_t id;
  kinematics::SerialChain chain;
  Eigen::Isometry3d X_WB;
  FclWorldOptions options;
  std::vector<LinkShape> links;
  std::vector<Geometry> obstacle_geometry;
  std::vector<Geometry> obstacle_hulls;  // HullBound of each, with the sphere prefilter
  std::vector<Eigen::Isometry3d> X_WO;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_objects;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;
  std::vector<std::pair<int, int>> self_pairs;  // indices into links
  // The sphere prefilter (empty sphere_begin: off). Centres are in each geometry's frame G,
  // concatenated: geometry i owns columns [sphere_begin[i], sphere_begin[i + 1]) and the
  // ball outer_*[i] around them all.
  Eigen::Matrix3Xd outer_centers_G;
  Eigen::ArrayXd outer_radii;
  // One ball per chain link around its geometries' outer balls (a gripper's dozen meshes ride
  // on one link), tested before them: centre in the frame G of the link's first geometry.
  std::vector<int> link_ball_of;               // geometry -> its link's ball
  std::vector<int> ball_geometry;              // ball -> the geometry whose frame holds its centre
  std::vector<std::vector<int>> ball_members;  // ball -> its geometries
  Eigen::Matrix3Xd ball_centers_G;
  Eigen::ArrayXd ball_radii;
  // Self pairs grouped by their links' balls: pairs [begin, end) of self_pairs.
  struct BallPair {
    int a;
    int b;
    size_t begin;
    size_t end;
  };
  std::vector<BallPair> ball_pairs;
  // Rows x, y, z [m] in G and radius [m]: each row contiguous, so the passes over one
  // geometry's spheres run as SIMD.
  Eigen::Array<double, 4, Eigen::Dynamic, Eigen::RowMajor> spheres_G;
  std::vector<Eigen::Index> sphere_begin;
  std::vector<ObstacleBound> obstacle_bounds;
  bool base_blocked = false;  // geometry on the base (link 0) touches an obstacle
  mutable std::atomic<long> exact_checks{0};

  void BuildSpheres(const std::vector<LinkGeometry>& geometry,
                    const std::vector<Obstacle>& obstacles);
  bool ExactIsFree(const std::vector<Eigen::Isometry3d>& X_WG) const;
  // A pair whose spheres touch: robot geometry a with obstacle b, or with geometry b (self).
  struct Candidate {
    int a;
    int b;
    bool self;
  };
  void SpherePass(const std::vector<Eigen::Isometry3d>& X_WG,
                  std::vector<Candidate>& candidates) const;
  bool FilteredIsFree(const std::vector<Eigen::Isometry3d>& X_WG) const;
  void BuildLinkBalls();
  void CalcGeometryPoses(const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>& X_WG) const;
};

void FclWorld::Impl::BuildSpheres(const std::vector<LinkGeometry>& geometry,
                                  const std::vector<Obstacle>& obstacles) {
  const auto n = static_cast<Eigen::Index>(geometry.size());
  // Fitting dominates a robot world's creation: the geometries are fitted side by side.
  std::vector<SphereSet> outers(geometry.size());
  std::vector<SphereSet> sets(geometry.size());
  // A fit that throws (out of memory) may not leave its worker thread: its slot stays empty,
  // and an empty sphere set or hull only means exact checks, with the same verdicts.
  common::ParallelFor(static_cast<int>(3 * n), 0, [&](int k, int /*worker*/) {
    const int i = k / 3;
    const Shape& shape = geometry[i].shape;
    try {
      if (k % 3 == 0) {
        outers[i] = CachedSpheres(shape, 1);
      } else if (k % 3 == 1) {
        sets[i] = CachedSpheres(shape, options.spheres_per_geometry);
      } else {
        links[i].hull = HullBound(shape, links[i].geometry);
      }
    } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch)
    }
  });
  for (size_t o = 0; o < obstacles.size(); ++o) {
    obstacle_hulls.push_back(HullBound(obstacles[o].shape, obstacle_geometry[o]));
  }
  Eigen::Index total = 0;
  outer_centers_G.resize(3, n);
  outer_radii.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const SphereSet& outer = outers[i];
    if (outer.size() != 1 || sets[i].size() == 0) return;  // no bound: check exactly
    outer_centers_G.col(i) = outer.centers.col(0);
    outer_radii[i] = outer.radii[0];
    total += sets[i].size();
  }
  spheres_G.resize(4, total);
  sphere_begin = {0};
  for (const SphereSet& set : sets) {
    spheres_G.block(0, sphere_begin.back(), 3, set.size()) = set.centers.array();
    spheres_G.block(3, sphere_begin.back(), 1, set.size()) = set.radii.transpose();
    sphere_begin.push_back(sphere_begin.back() + set.size());
  }
  BuildLinkBalls();
  for (const Obstacle& o : obstacles) obstacle_bounds.push_back(ObstacleBound::Of(o));
  // Geometry on the base never moves: its verdict against the obstacles is decided here, once.
  for (size_t i = 0; i < links.size() && !base_blocked; ++i) {
    if (links[i].link != 0) continue;
    const Eigen::Isometry3d X_WG = X_WB * links[i].X_LG;
    for (size_t o = 0; o < obstacle_geometry.size() && !base_blocked; ++o) {
      base_blocked = Collides(links[i].geometry.get(), X_WG, obstacle_geometry[o].get(), X_WO[o]);
    }
  }
}

void FclWorld::Impl::BuildLinkBalls() {
  std::map<int, int> ball_of_link;
  for (size_t i = 0; i < links.size(); ++i) {
    auto [it, added] =
        ball_of_link.try_emplace(links[i].link, static_cast<int>(ball_members.size()));
    if (added) {
      ball_members.emplace_back();
      ball_geometry.push_back(static_cast<int>(i));
    }
    ball_members[it->second].push_back(static_cast<int>(i));
    link_ball_of.push_back(it->second);
  }
  const auto n = static_cast<Eigen::Index>(ball_members.size());
  ball_centers_G.resize(3, n);
  ball_radii.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    // Outer-ball centres in the first geometry's frame G (every geometry of a link is fixed in
    // it); the ball around them: their mean, reaching the farthest.
    const LinkShape& first = links[ball_geometry[k]];
    std::vector<std::pair<Eigen::Vector3d, double>> balls;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int g : ball_members[k]) {
      const Eigen::Isometry3d X_FG = first.X_LG.inverse() * links[g].X_LG;
      balls.emplace_back(X_FG * outer_centers_G.col(g), outer_radii[g]);
      mean += balls.back().first;
    }
    mean /= static_cast<double>(balls.size());
    double radius = 0.0;
    for (const auto& [c, r] : balls) radius = std::max(radius, (c - mean).norm() + r);
    ball_centers_G.col(k) = mean;
    ball_radii[k] = radius;
  }
  std::stable_sort(self_pairs.begin(), self_pairs.end(), [&](const auto& x, const auto& y) {
    return std::pair(link_ball_of[x.first], link_ball_of[x.second]) <
           std::pair(link_ball_of[y.first], link_ball_of[y.second]);
  });
  for (size_t p = 0; p < self_pairs.size(); ++p) {
    const int a = link_ball_of[self_pairs[p].first];
    const int b = link_ball_of[self_pairs[p].second];
    if (ball_pairs.empty() || ball_pairs.back().a != a || ball_pairs.back().b != b) {
      ball_pairs.push_back({a, b, p, p});
    }
    ball_pairs.back().end = p + 1;
  }
}

bool FclWorld::Impl::ExactIsFree(const std::vector<Eigen::Isometry3d>& X_WG) const {
  exact_checks.fetch_add(1, std::memory_order_relaxed);
  // This thread's collision objects for the links of the world it last checked: FCL
  // objects carry a pose, so they cannot be shared between threads.
  thread_local uint64_t cached_world = 0;
  thread_local std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  if (cached_world != id) {
    objects.clear();
    for (const LinkShape& link : links) {
      objects.push_back(std::make_unique<fcl::CollisionObjectd>(link.geometry));
    }
    cached_world = id;
  }
  for (size_t i = 0; i < links.size(); ++i) {
    const fcl::CollisionGeometryd* g = links[i].geometry.get();
    if (options.use_broadphase) {
      fcl::CollisionObjectd& object = *objects[i];
      object.setTransform(X_WG[i]);
      object.computeAABB();
      BroadphaseData data;
      manager->collide(&object, &data, BroadphaseCallback);
      if (data.collision) return false;
    } else {
      for (size_t o = 0; o < obstacle_geometry.size(); ++o) {
        if (Collides(g, X_WG[i], obstacle_geometry[o].get(), X_WO[o])) return false;
      }
    }
  }
  for (const auto& [a, b] : self_pairs) {
    if (Collides(links[a].geometry.get(), X_WG[a], links[b].geometry.get(), X_WG[b])) {
      return false;
    }
  }
  return true;
}

namespace {

// One configuration's spheres in W, made only for the geometries the coarser levels cannot
// clear: rows x, y, z [m]; a geometry's columns are current when its stamp is this pass's.
struct SpherePassScratch {
  Eigen::Matrix3Xd balls_W;
  Eigen::Matrix3Xd outer_W;
  Eigen::Array<double, 3, Eigen::Dynamic, Eigen::RowMajor> spheres_W;
  std::vector<uint64_t> stamp_of;
  std::vector<Eigen::AlignedBox3d> box_W;  // holds the geometry's spheres whole
  uint64_t stamp = 0;
};

}  // namespace

void FclWorld::Impl::SpherePass(const std::vector<Eigen::Isometry3d>& X_WG,
                                std::vector<Candidate>& candidates) const {
  thread_local SpherePassScratch s;
  candidates.clear();
  const auto n_links = static_cast<Eigen::Index>(links.size());
  const auto n_balls = static_cast<Eigen::Index>(ball_members.size());
  s.balls_W.resize(3, n_balls);
  s.outer_W.resize(3, n_links);
  s.spheres_W.resize(3, spheres_G.cols());
  s.stamp_of.resize(links.size(), 0);
  s.box_W.resize(links.size());
  ++s.stamp;
  for (Eigen::Index k = 0; k < n_balls; ++k) {
    s.balls_W.col(k) = X_WG[ball_geometry[k]] * ball_centers_G.col(k);
  }
  for (Eigen::Index i = 0; i < n_links; ++i) s.outer_W.col(i) = X_WG[i] * outer_centers_G.col(i);
  const auto fine = [&](int i) -> SphereSpan {
    const Eigen::Index begin = sphere_begin[i];
    const Eigen::Index size = sphere_begin[i + 1] - begin;
    if (s.stamp_of[i] != s.stamp) {
      s.stamp_of[i] = s.stamp;
      const Eigen::Matrix3d& R = X_WG[i].linear();
      const Eigen::Vector3d& p = X_WG[i].translation();
      const auto x = spheres_G.row(0).segment(begin, size);
      const auto y = spheres_G.row(1).segment(begin, size);
      const auto z = spheres_G.row(2).segment(begin, size);
      const auto r = spheres_G.row(3).segment(begin, size);
      for (int k = 0; k < 3; ++k) {
        auto w = s.spheres_W.row(k).segment(begin, size);
        w = R(k, 0) * x + R(k, 1) * y + R(k, 2) * z + p[k];
        s.box_W[i].min()[k] = (w - r).minCoeff();
        s.box_W[i].max()[k] = (w + r).maxCoeff();
      }
    }
    return {&s.spheres_W(0, begin), &s.spheres_W(1, begin), &s.spheres_W(2, begin),
            &spheres_G(3, begin), size};
  };
  // Coarse to fine: a link's ball, then each geometry's ball, then its spheres.
  for (size_t o = 0; o < obstacle_bounds.size(); ++o) {
    const ObstacleBound& bound = obstacle_bounds[o];
    for (Eigen::Index k = 0; k < n_balls; ++k) {
      if (!bound.Touches(s.balls_W.col(k), ball_radii[k])) continue;
      for (const int i : ball_members[k]) {
        if (links[i].link == 0 || !bound.Touches(s.outer_W.col(i), outer_radii[i])) continue;
        if (bound.AnyTouches(fine(i))) candidates.push_back({i, static_cast<int>(o), false});
      }
    }
  }
  const auto apart = [](const auto& c_a, double r_a, const auto& c_b, double r_b) {
    return (c_a - c_b).squaredNorm() >= (r_a + r_b) * (r_a + r_b);
  };
  for (const BallPair& group : ball_pairs) {
    if (apart(s.balls_W.col(group.a), ball_radii[group.a], s.balls_W.col(group.b),
              ball_radii[group.b])) {
      continue;
    }
    for (size_t p = group.begin; p < group.end; ++p) {
      const auto [a, b] = self_pairs[p];
      if (apart(s.outer_W.col(a), outer_radii[a], s.outer_W.col(b), outer_radii[b])) continue;
      const SphereSpan spheres_a = fine(a);
      const SphereSpan spheres_b = fine(b);
      if (SpheresOverlap(spheres_a, s.box_W[a], spheres_b, s.box_W[b])) {
        candidates.push_back({a, b, true});
      }
    }
  }
}

bool FclWorld::Impl::FilteredIsFree(const std::vector<Eigen::Isometry3d>& X_WG) const {
  if (base_blocked) return false;
  thread_local std::vector<Candidate> candidates;
  SpherePass(X_WG, candidates);
  bool counted = false;
  for (const Candidate& c : candidates) {
    const LinkShape& a = links[c.a];
    const Geometry& b = c.self ? links[c.b].geometry : obstacle_geometry[c.b];
    const Geometry& b_hull = c.self ? links[c.b].hull : obstacle_hulls[c.b];
    const Eigen::Isometry3d& X_W_b = c.self ? X_WG[c.b] : X_WO[c.b];
    // Hulls apart, the meshes inside them are too (two primitives are their own hulls).
    const bool hulls_decide = a.hull && b_hull && (a.hull != a.geometry || b_hull != b);
    if (hulls_decide && !Collides(a.hull.get(), X_WG[c.a], b_hull.get(), X_W_b)) continue;
    if (!counted) exact_checks.fetch_add(1, std::memory_order_relaxed);
    counted = true;
    if (Collides(a.geometry.get(), X_WG[c.a], b.get(), X_W_b)) return false;
  }
  return true;
}

FclWorld::FclWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FclWorld::~FclWorld() = default;

absl::StatusOr<std::unique_ptr<FclWorld>> FclWorld::Create(const kinematics::SerialChain& chain,
                                                           const Eigen::Isometry3d& X_WB,
                                                           std::vector<LinkGeometry> links,
                                                           std::vector<Obstacle> obstacles,
                                                           FclWorldOptions options) {
  try {
    auto impl = std::make_unique<Impl>(next_world_id.fetch_add(1), chain, X_WB, std::move(options));
    std::vector<const Shape*> shapes;
    for (const LinkGeometry& link : links) shapes.push_back(&link.shape);
    for (const Obstacle& obstacle : obstacles) shapes.push_back(&obstacle.shape);
    PrebuildBvhs(shapes);
    for (size_t i = 0; i < links.size(); ++i) {
      const std::string field = absl::StrCat("links[", i, "]");
      if (links[i].link < 0 || links[i].link >= chain.num_links()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": link ", links[i].link,
                                                       " is not on the chain (0..",
                                                       chain.num_links() - 1, ")"));
      }
      auto geometry = ToFcl(links[i].shape, field);
      if (!geometry.ok()) return geometry.status();
      impl->links.push_back({links[i].link, *std::move(geometry), links[i].X_LG, nullptr});
    }
    impl->manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
    for (size_t i = 0; i < obstacles.size(); ++i) {
      auto geometry = ToFcl(obstacles[i].shape, absl::StrCat("obstacles[", i, "]"));
      if (!geometry.ok()) return geometry.status();
      impl->obstacle_geometry.push_back(*geometry);
      impl->X_WO.push_back(obstacles[i].X_WG);
      impl->obstacle_objects.push_back(
          std::make_unique<fcl::CollisionObjectd>(*geometry, obstacles[i].X_WG));
      impl->manager->registerObject(impl->obstacle_objects.back().get());
    }
    impl->manager->setup();
    if (impl->options.self_collision) {
      const auto disabled = [&](int a, int b) {
        if (std::abs(a - b) <= 1) return true;  // same or adjacent links
        for (const auto& [x, y] : impl->options.disabled_pairs) {
          if ((x == a && y == b) || (x == b && y == a)) return true;
        }
        return false;
      };
      for (size_t i = 0; i < impl->links.size(); ++i) {
        for (size_t j = i + 1; j < impl->links.size(); ++j) {
          if (!disabled(impl->links[i].link, impl->links[j].link)) {
            impl->self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
          }
        }
      }
    }
    if (impl->options.sphere_prefilter) impl->BuildSpheres(links, obstacles);
    return std::unique_ptr<FclWorld>(new FclWorld(std::move(impl)));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("collision world: FCL failed: ", e.what()));
  }
}

void FclWorld::Impl::CalcGeometryPoses(const Eigen::VectorXd& q,
                                       std::vector<Eigen::Isometry3d>& X_WG) const {
  thread_local std::vector<Eigen::Isometry3d> X_WL;  // link poses in B, then in W
  chain.CalcLinkPoses(q, X_WL);
  for (Eigen::Isometry3d& X : X_WL) X = X_WB * X;
  X_WG.resize(links.size());
  for (size_t i = 0; i < links.size(); ++i) X_WG[i] = X_WL[links[i].link] * links[i].X_LG;
}

bool FclWorld::IsFree(const Eigen::VectorXd& q) const {
  CountCheck();
  thread_local std::vector<Eigen::Isometry3d> X_WG;
  impl_->CalcGeometryPoses(q, X_WG);
  return impl_->sphere_begin.empty() ? impl_->ExactIsFree(X_WG) : impl_->FilteredIsFree(X_WG);
}

bool FclWorld::SpheresClear(const Eigen::VectorXd& q) const {
  if (impl_->sphere_begin.empty() || impl_->base_blocked) return false;
  thread_local std::vector<Eigen::Isometry3d> X_WG;
  thread_local std::vector<Impl::Candidate> candidates;
  impl_->CalcGeometryPoses(q, X_WG);
  impl_->SpherePass(X_WG, candidates);
  return candidates.empty();
}

const kinematics::SerialChain& FclWorld::chain() const { return impl_->chain; }
int FclWorld::num_link_geometries() const { return static_cast<int>(impl_->links.size()); }
int FclWorld::num_obstacles() const { return static_cast<int>(impl_->obstacle_geometry.size()); }
int FclWorld::num_self_pairs() const { return static_cast<int>(impl_->self_pairs.size()); }
int FclWorld::num_spheres() const { return static_cast<int>(impl_->spheres_G.cols()); }
long FclWorld::num_exact_checks() const {
  return impl_->exact_checks.load(std::memory_order_relaxed);
}

}  // namespace taskseq::collision

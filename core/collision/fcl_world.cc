#include "core/collision/fcl_world.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <set>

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
  std::vector<LinkGeometry> given_links;  // as given, for drawing
  std::vector<Obstacle> given_obstacles;
  std::vector<LinkShape> links;
  std::vector<Geometry> obstacle_geometry;
  std::vector<Geometry> obstacle_hulls;  // HullBound of each, with the sphere prefilter
  std::vector<Eigen::Isometry3d> X_WO;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_objects;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;
  std::vector<std::pair<int, int>> self_pairs;  // indices into links
  // The sphere prefilter (empty sphere_begin: off), in link frames L, so that one pose per
  // link places them all. Each chain link with geometry has a ball around its geometries'
  // outer balls (a gripper's dozen meshes ride on one link), tested first; each geometry has
  // its outer ball, then its spheres: geometry i owns columns [sphere_begin[i],
  // sphere_end[i]).
  std::vector<int> ball_link;                  // ball -> its chain link
  std::vector<std::vector<int>> ball_members;  // ball -> its geometries
  Eigen::Matrix3Xd ball_centers_L;
  Eigen::ArrayXd ball_radii;
  Eigen::Matrix3Xd outer_centers_L;
  Eigen::ArrayXd outer_radii;
  std::vector<Eigen::Index> sphere_begin;
  std::vector<Eigen::Index> sphere_end;
  // The balls of two links whose geometries are checked against each other (a < b).
  struct BallPair {
    int a;
    int b;
  };
  std::vector<BallPair> ball_pairs;
  // Rows x, y, z [m] in L and radius [m]: each row contiguous, so the passes over one
  // geometry's spheres run as SIMD.
  Eigen::Array<double, 4, Eigen::Dynamic, Eigen::RowMajor> spheres_L;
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
  // Calls `visit` on each candidate in turn, until it returns false (a pair that collides):
  // then false, else true.
  template <typename Visit>
  bool SpherePass(const std::vector<Eigen::Isometry3d>& X_WL, Visit&& visit) const;
  // False when candidate `c` collides exactly; `counted` once this configuration's exact
  // check has been counted.
  bool CandidateIsFree(const std::vector<Eigen::Isometry3d>& X_WL, const Candidate& c,
                       bool& counted) const;
  bool FilteredIsFree(const std::vector<Eigen::Isometry3d>& X_WL) const;
  void GroupByLink();
  void CalcLinkPoses(const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>& X_WL) const {
    chain.CalcLinkPoses(q, X_WB, X_WL);
  }
  Eigen::Isometry3d GeometryPose(const std::vector<Eigen::Isometry3d>& X_WL, int i) const {
    return X_WL[links[i].link] * links[i].X_LG;
  }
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
  for (Eigen::Index i = 0; i < n; ++i) {
    if (outers[i].size() != 1 || sets[i].size() == 0) return;  // no bound: check exactly
  }
  GroupByLink();
  Eigen::Index total = 0;
  for (const SphereSet& set : sets) total += set.size();
  spheres_L.resize(4, total);
  outer_centers_L.resize(3, n);
  outer_radii.resize(n);
  sphere_begin.assign(geometry.size(), 0);
  sphere_end.assign(geometry.size(), 0);
  const auto n_balls = static_cast<Eigen::Index>(ball_members.size());
  ball_centers_L.resize(3, n_balls);
  ball_radii.resize(n_balls);
  Eigen::Index next = 0;
  for (Eigen::Index k = 0; k < n_balls; ++k) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int i : ball_members[k]) {
      const Eigen::Isometry3d& X_LG = links[i].X_LG;
      const SphereSet& set = sets[i];
      outer_centers_L.col(i) = X_LG * outers[i].centers.col(0);
      outer_radii[i] = outers[i].radii[0];
      mean += outer_centers_L.col(i);
      sphere_begin[i] = next;
      spheres_L.block(0, next, 3, set.size()) =
          ((X_LG.linear() * set.centers).colwise() + X_LG.translation()).array();
      spheres_L.block(3, next, 1, set.size()) = set.radii.transpose();
      next += set.size();
      sphere_end[i] = next;
    }
    // The link's ball: the mean of its outer balls' centres, reaching the farthest of them.
    mean /= static_cast<double>(ball_members[k].size());
    double radius = 0.0;
    for (const int i : ball_members[k]) {
      radius = std::max(radius, (outer_centers_L.col(i) - mean).norm() + outer_radii[i]);
    }
    ball_centers_L.col(k) = mean;
    ball_radii[k] = radius;
  }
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

void FclWorld::Impl::GroupByLink() {
  std::map<int, int> ball_of_link;
  std::vector<int> link_ball_of;  // geometry -> its link's ball
  for (size_t i = 0; i < links.size(); ++i) {
    auto [it, added] =
        ball_of_link.try_emplace(links[i].link, static_cast<int>(ball_members.size()));
    if (added) {
      ball_members.emplace_back();
      ball_link.push_back(links[i].link);
    }
    ball_members[it->second].push_back(static_cast<int>(i));
    link_ball_of.push_back(it->second);
  }
  // Pairs are disabled link by link, so the pairs between two links are all of their
  // geometries' pairs: a ball pair stands for them, whichever way round their indices are.
  std::set<std::pair<int, int>> linked;
  for (const auto& [i, j] : self_pairs) {
    const int a = link_ball_of[i];
    const int b = link_ball_of[j];
    linked.emplace(std::min(a, b), std::max(a, b));
  }
  for (const auto& [a, b] : linked) ball_pairs.push_back({a, b});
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

// One configuration's bounds in W, placed only where the coarser levels cannot clear: a
// link's outer balls when its ball is current (stamp), a geometry's spheres (rows x, y, z
// [m]) and their box when the geometry's stamp is.
struct SpherePassScratch {
  Eigen::Matrix3Xd balls_W;
  Eigen::Matrix3Xd outer_W;
  Eigen::Array<double, 3, Eigen::Dynamic, Eigen::RowMajor> spheres_W;
  std::vector<uint64_t> ball_stamp;
  std::vector<uint64_t> geometry_stamp;
  std::vector<Eigen::AlignedBox3d> box_W;  // holds the geometry's spheres whole
  std::vector<int> near_a;
  std::vector<int> near_b;
  uint64_t stamp = 0;
};

}  // namespace

template <typename Visit>
bool FclWorld::Impl::SpherePass(const std::vector<Eigen::Isometry3d>& X_WL, Visit&& visit) const {
  thread_local SpherePassScratch s;
  const auto n_balls = static_cast<Eigen::Index>(ball_members.size());
  s.balls_W.resize(3, n_balls);
  s.outer_W.resize(3, static_cast<Eigen::Index>(links.size()));
  s.spheres_W.resize(3, spheres_L.cols());
  s.ball_stamp.resize(ball_members.size(), 0);
  s.geometry_stamp.resize(links.size(), 0);
  s.box_W.resize(links.size());
  ++s.stamp;
  for (Eigen::Index k = 0; k < n_balls; ++k) {
    s.balls_W.col(k) = X_WL[ball_link[k]] * ball_centers_L.col(k);
  }
  const auto place_outer = [&](int k) {
    if (s.ball_stamp[k] == s.stamp) return;
    s.ball_stamp[k] = s.stamp;
    const Eigen::Isometry3d& X = X_WL[ball_link[k]];
    for (const int i : ball_members[k]) s.outer_W.col(i) = X * outer_centers_L.col(i);
  };
  // Plain loops: a geometry has a few spheres, often one, too few for an expression's setup
  // to pay.
  const auto fine = [&](int i) -> SphereSpan {
    const Eigen::Index begin = sphere_begin[i];
    const Eigen::Index end = sphere_end[i];
    if (s.geometry_stamp[i] != s.stamp) {
      s.geometry_stamp[i] = s.stamp;
      const Eigen::Isometry3d& X = X_WL[links[i].link];
      const Eigen::Matrix3d& R = X.linear();
      const Eigen::Vector3d& p = X.translation();
      Eigen::AlignedBox3d& box = s.box_W[i];
      box.setEmpty();
      for (Eigen::Index j = begin; j < end; ++j) {
        const double r = spheres_L(3, j);
        for (int d = 0; d < 3; ++d) {
          const double w = R(d, 0) * spheres_L(0, j) + R(d, 1) * spheres_L(1, j) +
                           R(d, 2) * spheres_L(2, j) + p[d];
          s.spheres_W(d, j) = w;
          box.min()[d] = std::min(box.min()[d], w - r);
          box.max()[d] = std::max(box.max()[d], w + r);
        }
      }
    }
    return {&s.spheres_W(0, begin), &s.spheres_W(1, begin), &s.spheres_W(2, begin),
            &spheres_L(3, begin), end - begin};
  };
  // A geometry of one sphere has it for its outer ball: both hold the geometry, so the
  // second test is skipped.
  const auto single = [&](int i) { return sphere_end[i] - sphere_begin[i] == 1; };
  // Coarse to fine: a link's ball, then each geometry's ball, then its spheres.
  for (size_t o = 0; o < obstacle_bounds.size(); ++o) {
    const ObstacleBound& bound = obstacle_bounds[o];
    for (Eigen::Index k = 0; k < n_balls; ++k) {
      if (ball_link[k] == 0 || !bound.Touches(s.balls_W.col(k), ball_radii[k])) continue;
      place_outer(static_cast<int>(k));
      for (const int i : ball_members[k]) {
        if (!bound.Touches(s.outer_W.col(i), outer_radii[i])) continue;
        if ((single(i) || bound.AnyTouches(fine(i))) &&
            !visit(Candidate{i, static_cast<int>(o), false})) {
          return false;
        }
      }
    }
  }
  const auto apart = [](const auto& c_a, double r_a, const auto& c_b, double r_b) {
    return (c_a - c_b).squaredNorm() >= (r_a + r_b) * (r_a + r_b);
  };
  // A link's geometries that reach the other link's ball: only they can touch its geometries.
  const auto near = [&](int k, int other, std::vector<int>& out) {
    out.clear();
    for (const int i : ball_members[k]) {
      if (!apart(s.outer_W.col(i), outer_radii[i], s.balls_W.col(other), ball_radii[other])) {
        out.push_back(i);
      }
    }
  };
  for (const BallPair& group : ball_pairs) {
    if (apart(s.balls_W.col(group.a), ball_radii[group.a], s.balls_W.col(group.b),
              ball_radii[group.b])) {
      continue;
    }
    place_outer(group.a);
    place_outer(group.b);
    near(group.a, group.b, s.near_a);
    if (s.near_a.empty()) continue;
    near(group.b, group.a, s.near_b);
    for (const int i : s.near_a) {
      for (const int j : s.near_b) {
        if (apart(s.outer_W.col(i), outer_radii[i], s.outer_W.col(j), outer_radii[j])) continue;
        // Named as the pair is, the lower index first.
        if (((single(i) && single(j)) ||
             SpheresOverlap(fine(i), s.box_W[i], fine(j), s.box_W[j])) &&
            !visit(Candidate{std::min(i, j), std::max(i, j), true})) {
          return false;
        }
      }
    }
  }
  return true;
}

bool FclWorld::Impl::CandidateIsFree(const std::vector<Eigen::Isometry3d>& X_WL, const Candidate& c,
                                     bool& counted) const {
  const LinkShape& a = links[c.a];
  const Geometry& b = c.self ? links[c.b].geometry : obstacle_geometry[c.b];
  const Geometry& b_hull = c.self ? links[c.b].hull : obstacle_hulls[c.b];
  const Eigen::Isometry3d X_W_a = GeometryPose(X_WL, c.a);
  const Eigen::Isometry3d X_W_b = c.self ? GeometryPose(X_WL, c.b) : X_WO[c.b];
  // Hulls apart, the meshes inside them are too (two primitives are their own hulls).
  const bool hulls_decide = a.hull && b_hull && (a.hull != a.geometry || b_hull != b);
  if (hulls_decide && !Collides(a.hull.get(), X_W_a, b_hull.get(), X_W_b)) return true;
  if (!counted) exact_checks.fetch_add(1, std::memory_order_relaxed);
  counted = true;
  return !Collides(a.geometry.get(), X_W_a, b.get(), X_W_b);
}

// The first candidate that collides ends the pass: the verdict is known.
bool FclWorld::Impl::FilteredIsFree(const std::vector<Eigen::Isometry3d>& X_WL) const {
  if (base_blocked) return false;
  bool counted = false;
  return SpherePass(X_WL, [&](const Candidate& c) { return CandidateIsFree(X_WL, c, counted); });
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
    impl->given_links = std::move(links);
    impl->given_obstacles = std::move(obstacles);
    return std::unique_ptr<FclWorld>(new FclWorld(std::move(impl)));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("collision world: FCL failed: ", e.what()));
  }
}

bool FclWorld::IsFree(const Eigen::VectorXd& q) const {
  CountCheck();
  thread_local std::vector<Eigen::Isometry3d> X_WL;
  impl_->CalcLinkPoses(q, X_WL);
  if (!impl_->sphere_begin.empty()) return impl_->FilteredIsFree(X_WL);
  thread_local std::vector<Eigen::Isometry3d> X_WG;
  X_WG.resize(impl_->links.size());
  for (size_t i = 0; i < X_WG.size(); ++i) X_WG[i] = impl_->GeometryPose(X_WL, static_cast<int>(i));
  return impl_->ExactIsFree(X_WG);
}

bool FclWorld::SpheresClear(const Eigen::VectorXd& q) const {
  if (impl_->sphere_begin.empty() || impl_->base_blocked) return false;
  thread_local std::vector<Eigen::Isometry3d> X_WL;
  impl_->CalcLinkPoses(q, X_WL);
  return impl_->SpherePass(X_WL, [](const Impl::Candidate&) { return false; });
}

const kinematics::SerialChain& FclWorld::chain() const { return impl_->chain; }
const Eigen::Isometry3d& FclWorld::X_WB() const { return impl_->X_WB; }
const std::vector<LinkGeometry>& FclWorld::link_geometries() const { return impl_->given_links; }
const std::vector<Obstacle>& FclWorld::obstacles() const { return impl_->given_obstacles; }
int FclWorld::num_link_geometries() const { return static_cast<int>(impl_->links.size()); }
int FclWorld::num_obstacles() const { return static_cast<int>(impl_->obstacle_geometry.size()); }
int FclWorld::num_self_pairs() const { return static_cast<int>(impl_->self_pairs.size()); }
int FclWorld::num_spheres() const { return static_cast<int>(impl_->spheres_L.cols()); }
long FclWorld::num_exact_checks() const {
  return impl_->exact_checks.load(std::memory_order_relaxed);
}

}  // namespace taskseq::collision

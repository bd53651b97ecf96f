#include "core/collision/fcl_world.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

namespace taskseq::collision {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

// The BVH of a mesh, built once per mesh object and shared by every world that uses it:
// building dominates world creation for large meshes.
absl::StatusOr<Geometry> MeshBvh(const std::shared_ptr<const TriangleMesh>& shared,
                                 const std::string& field) {
  static std::mutex mutex;
  static std::map<const TriangleMesh*, std::pair<std::weak_ptr<const TriangleMesh>,
                                                 std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>>>
      cache;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(shared.get());
    if (it != cache.end() && it->second.first.lock() == shared) return Geometry(it->second.second);
  }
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
  const std::lock_guard<std::mutex> lock(mutex);
  for (auto it = cache.begin(); it != cache.end();) {
    it = it->second.first.expired() ? cache.erase(it) : std::next(it);
  }
  cache[shared.get()] = {shared, model};
  return Geometry(model);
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
  uint64_t id;
  kinematics::SerialChain chain;
  Eigen::Isometry3d X_WB;
  FclWorldOptions options;
  std::vector<LinkShape> links;
  std::vector<Geometry> obstacle_geometry;
  std::vector<Eigen::Isometry3d> X_WO;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_objects;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;
  std::vector<std::pair<int, int>> self_pairs;  // indices into links
};

FclWorld::FclWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FclWorld::~FclWorld() = default;

absl::StatusOr<std::unique_ptr<FclWorld>> FclWorld::Create(const kinematics::SerialChain& chain,
                                                           const Eigen::Isometry3d& X_WB,
                                                           std::vector<LinkGeometry> links,
                                                           std::vector<Obstacle> obstacles,
                                                           FclWorldOptions options) {
  try {
    auto impl = std::make_unique<Impl>(
        Impl{next_world_id.fetch_add(1), chain, X_WB, std::move(options), {}, {}, {}, {}, {}, {}});
    for (size_t i = 0; i < links.size(); ++i) {
      const std::string field = absl::StrCat("links[", i, "]");
      if (links[i].link < 0 || links[i].link >= chain.num_links()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": link ", links[i].link,
                                                       " is not on the chain (0..",
                                                       chain.num_links() - 1, ")"));
      }
      auto geometry = ToFcl(links[i].shape, field);
      if (!geometry.ok()) return geometry.status();
      impl->links.push_back({links[i].link, *std::move(geometry), links[i].X_LG});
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
    return std::unique_ptr<FclWorld>(new FclWorld(std::move(impl)));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("collision world: FCL failed: ", e.what()));
  }
}

bool FclWorld::IsFree(const Eigen::VectorXd& q) const {
  CountCheck();
  thread_local std::vector<Eigen::Isometry3d> X_BL;
  thread_local std::vector<Eigen::Isometry3d> X_WG;
  // This thread's collision objects for the links of the world it last checked: FCL
  // objects carry a pose, so they cannot be shared between threads.
  thread_local uint64_t cached_world = 0;
  thread_local std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  const Impl& w = *impl_;
  if (cached_world != w.id) {
    objects.clear();
    for (const LinkShape& link : w.links) {
      objects.push_back(std::make_unique<fcl::CollisionObjectd>(link.geometry));
    }
    cached_world = w.id;
  }
  w.chain.CalcLinkPoses(q, X_BL);
  X_WG.resize(w.links.size());
  for (size_t i = 0; i < w.links.size(); ++i) {
    X_WG[i] = w.X_WB * X_BL[w.links[i].link] * w.links[i].X_LG;
  }
  for (size_t i = 0; i < w.links.size(); ++i) {
    const fcl::CollisionGeometryd* g = w.links[i].geometry.get();
    if (w.options.use_broadphase) {
      fcl::CollisionObjectd& object = *objects[i];
      object.setTransform(X_WG[i]);
      object.computeAABB();
      BroadphaseData data;
      w.manager->collide(&object, &data, BroadphaseCallback);
      if (data.collision) return false;
    } else {
      for (size_t o = 0; o < w.obstacle_geometry.size(); ++o) {
        if (Collides(g, X_WG[i], w.obstacle_geometry[o].get(), w.X_WO[o])) return false;
      }
    }
  }
  for (const auto& [a, b] : w.self_pairs) {
    if (Collides(w.links[a].geometry.get(), X_WG[a], w.links[b].geometry.get(), X_WG[b])) {
      return false;
    }
  }
  return true;
}

const kinematics::SerialChain& FclWorld::chain() const { return impl_->chain; }
int FclWorld::num_link_geometries() const { return static_cast<int>(impl_->links.size()); }
int FclWorld::num_obstacles() const { return static_cast<int>(impl_->obstacle_geometry.size()); }
int FclWorld::num_self_pairs() const { return static_cast<int>(impl_->self_pairs.size()); }

}  // namespace taskseq::collision

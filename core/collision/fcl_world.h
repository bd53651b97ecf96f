#pragma once

/// @file
/// A collision world for one serial chain among static obstacles, over FCL. Frames: W world,
/// B robot base, L link, G geometry. FCL stays behind a pimpl.

#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/collision/checkers.h"
#include "core/collision/shape.h"
#include "core/kinematics/serial_chain.h"

namespace taskseq::collision {

/// How FclWorld checks.
struct FclWorldOptions {
  /// Robot-versus-obstacle pairs through FCL's dynamic AABB tree; false checks all pairs.
  bool use_broadphase = true;
  /// Check link pairs against each other (adjacent links are always skipped).
  bool self_collision = true;
  /// Link pairs (link indices, 0 = base) never checked, as in an SRDF's disabled pairs.
  std::vector<std::pair<int, int>> disabled_pairs;
  /// Bound every robot geometry by spheres (EnclosingSpheres) and run the exact check only on
  /// the pairs whose bounds touch. Verdicts are the same either way; false checks every pair
  /// exactly (the baseline the spheres are measured against).
  bool sphere_prefilter = true;
  /// Spheres per robot geometry when the prefilter is on (each geometry also has one ball
  /// around it all, tested first).
  int spheres_per_geometry = 16;
};

/// The robot's links posed by forward kinematics, tested against obstacles and each other.
/// Move-only; IsFree is const and thread-safe.
class FclWorld final : public ConfigurationChecker {
 public:
  /// Builds the world. InvalidArgument names the bad geometry ("links[2]: link 9 is not on
  /// the chain", "obstacles[0]: box size must be > 0").
  static absl::StatusOr<std::unique_ptr<FclWorld>> Create(const kinematics::SerialChain& chain,
                                                          const Eigen::Isometry3d& X_WB,
                                                          std::vector<LinkGeometry> links,
                                                          std::vector<Obstacle> obstacles,
                                                          FclWorldOptions options = {});
  ~FclWorld() override;
  FclWorld(const FclWorld&) = delete;
  FclWorld& operator=(const FclWorld&) = delete;

  bool IsFree(const Eigen::VectorXd& q) const override;

  /// True if no bounding sphere touches an obstacle's bound or another geometry's spheres: q
  /// is free without an exact check (false also means "ask IsFree"). Not counted as a check.
  bool SpheresClear(const Eigen::VectorXd& q) const;

  /// The chain this world poses.
  const kinematics::SerialChain& chain() const;

  /// The chain's base in the world.
  const Eigen::Isometry3d& X_WB() const;

  /// The robot's geometries and the obstacles, as given to Create (for drawing the cell).
  const std::vector<LinkGeometry>& link_geometries() const;
  const std::vector<Obstacle>& obstacles() const;

  /// Number of robot geometries, obstacles, and self-collision pairs checked.
  int num_link_geometries() const;
  int num_obstacles() const;
  int num_self_pairs() const;

  /// Number of bounding spheres over all robot geometries (0 without the prefilter).
  int num_spheres() const;

  /// Number of IsFree calls that reached an exact check (every call without the prefilter).
  long num_exact_checks() const;

 private:
  struct Impl;
  explicit FclWorld(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace taskseq::collision

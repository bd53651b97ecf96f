#pragma once

// Fake worlds for roadmap tests: a point robot in the plane, q = (x, y), among disks or
// walls. Exact, fast and independent of FCL.

#include <vector>

#include <Eigen/Core>

#include "core/collision/checkers.h"

namespace taskseq::roadmap::testing {

/// Free unless q lies inside one of the disks.
class DiskWorld final : public collision::ConfigurationChecker {
 public:
  struct Disk {
    Eigen::Vector2d centre;
    double radius;
  };
  explicit DiskWorld(std::vector<Disk> disks) : disks_(std::move(disks)) {}
  bool IsFree(const Eigen::VectorXd& q) const override {
    CountCheck();
    for (const Disk& d : disks_) {
      if ((q.head<2>() - d.centre).norm() < d.radius) return false;
    }
    return true;
  }

 private:
  std::vector<Disk> disks_;
};

/// A vertical wall at |x - x0| < half_width, with a gap where |y - gap_y| < gap_half
/// (gap_half = 0: a closed wall).
class WallWorld final : public collision::ConfigurationChecker {
 public:
  WallWorld(double x0, double half_width, double gap_y, double gap_half)
      : x0_(x0), half_width_(half_width), gap_y_(gap_y), gap_half_(gap_half) {}
  bool IsFree(const Eigen::VectorXd& q) const override {
    CountCheck();
    if (std::abs(q[0] - x0_) >= half_width_) return true;
    return std::abs(q[1] - gap_y_) < gap_half_;
  }

 private:
  double x0_, half_width_, gap_y_, gap_half_;
};

}  // namespace taskseq::roadmap::testing

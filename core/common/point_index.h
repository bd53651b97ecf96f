#pragma once

/// @file
/// A static k-d tree over points in R^n (nanoflann underneath, hidden behind a pimpl).
/// Results are sorted by distance, ties by index, so they are deterministic.

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace taskseq::common {

/// A neighbour found by PointIndex: its index and Euclidean distance to the query.
struct PointNeighbour {
  int index = -1;
  double distance = 0.0;
};

/// Nearest-neighbour queries over a fixed set of points. Move-only; queries are const and
/// thread-safe.
class PointIndex {
 public:
  /// Indexes the columns of `points` (dim x n). The matrix is copied.
  explicit PointIndex(const Eigen::MatrixXd& points);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  /// Number of indexed points.
  int size() const;

  /// The k nearest points to `query` (fewer if the index is smaller), nearest first.
  std::vector<PointNeighbour> Nearest(const Eigen::VectorXd& query, int k) const;

  /// The k nearest points within `radius` of `query`, nearest first: Nearest cut at a
  /// radius, without visiting every point inside it. Inclusive up to a few ulps, as
  /// WithinRadius.
  std::vector<PointNeighbour> NearestWithin(const Eigen::VectorXd& query, int k,
                                            double radius) const;

  /// Every point within `radius` of `query`, nearest first. Inclusive, and may include
  /// points a few ulps beyond it: callers that need an exact cut filter themselves.
  std::vector<PointNeighbour> WithinRadius(const Eigen::VectorXd& query, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace taskseq::common

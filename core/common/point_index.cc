#include "core/common/point_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nanoflann.hpp>

#include "core/common/check.h"

namespace taskseq::common {

namespace {

// nanoflann's dataset adaptor over a column-major dim x n matrix.
struct MatrixAdaptor {
  Eigen::MatrixXd points;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(points.cols()); }
  double kdtree_get_pt(size_t index, size_t dim) const {
    return points(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(index));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;
  }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, MatrixAdaptor>,
                                        MatrixAdaptor, -1, int>;

void SortByDistanceThenIndex(std::vector<PointNeighbour>& out) {
  std::sort(out.begin(), out.end(), [](const PointNeighbour& a, const PointNeighbour& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
  });
}

}  // namespace

struct PointIndex::Impl {
  explicit Impl(const Eigen::MatrixXd& points)
      : data{points},
        tree(static_cast<int>(points.rows()), data, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    if (points.cols() > 0) tree.buildIndex();
  }
  MatrixAdaptor data;
  Tree tree;
};

PointIndex::PointIndex(const Eigen::MatrixXd& points) : impl_(std::make_unique<Impl>(points)) {
  TASKSEQ_DEMAND(points.rows() > 0);
}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

int PointIndex::size() const { return static_cast<int>(impl_->data.points.cols()); }

std::vector<PointNeighbour> PointIndex::Nearest(const Eigen::VectorXd& query, int k) const {
  return NearestWithin(query, k, std::numeric_limits<double>::infinity());
}

std::vector<PointNeighbour> PointIndex::NearestWithin(const Eigen::VectorXd& query, int k,
                                                      double radius) const {
  TASKSEQ_DEMAND(query.size() == impl_->data.points.rows());
  const int n = std::min(k, size());
  if (n <= 0 || !(radius >= 0.0)) return {};
  std::vector<int> indices(n);
  std::vector<double> dist_sq(n);
  nanoflann::KNNResultSet<double, int> result(n);
  result.init(indices.data(), dist_sq.data());
  // The set's worst distance starts at the radius: the search prunes by it from the start.
  dist_sq[n - 1] = radius * radius * (1.0 + 1e-12) + 1e-300;
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  std::vector<PointNeighbour> out(result.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = {indices[i], std::sqrt(dist_sq[i])};
  SortByDistanceThenIndex(out);
  return out;
}

std::vector<PointNeighbour> PointIndex::WithinRadius(const Eigen::VectorXd& query,
                                                     double radius) const {
  TASKSEQ_DEMAND(query.size() == impl_->data.points.rows());
  if (size() == 0 || !(radius >= 0.0)) return {};
  std::vector<std::pair<int, double>> matches;
  // nanoflann's radius is squared and exclusive: widen it a little so the bound is inclusive;
  // callers filter by their own exact distance.
  const double r_sq = radius * radius * (1.0 + 1e-12) + 1e-300;
  impl_->tree.radiusSearch(query.data(), r_sq, matches, nanoflann::SearchParams(32, 0.0f, false));
  std::vector<PointNeighbour> out;
  out.reserve(matches.size());
  for (const auto& [index, d_sq] : matches) out.push_back({index, std::sqrt(d_sq)});
  SortByDistanceThenIndex(out);
  return out;
}

}  // namespace taskseq::common

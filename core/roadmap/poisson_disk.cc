#include "core/roadmap/poisson_disk.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nanoflann.hpp>

#include "absl/strings/str_cat.h"
#include "core/common/random.h"

namespace taskseq::roadmap {

namespace {

// nanoflann adaptor over a growing list of samples.
struct Samples {
  std::vector<Eigen::VectorXd> qs;
  size_t kdtree_get_point_count() const { return qs.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return qs[i][static_cast<Eigen::Index>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;
  }
};

using DynamicTree =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Samples>,
                                               Samples, -1, size_t>;

}  // namespace

absl::StatusOr<PoissonDiskSamples> SamplePoissonDisk(const kinematics::JointSpace& space,
                                                     const collision::ConfigurationChecker& checker,
                                                     const PoissonDiskOptions& options,
                                                     const common::Termination& stop) {
  if (options.target_count <= 0 || options.candidates <= 0 || !(options.min_spacing >= 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("roadmap.sampling: target_count and candidates must be > 0, got ",
                     options.target_count, " and ", options.candidates));
  }
  const int dof = space.dof();
  const Eigen::VectorXd lo = space.lower();
  const Eigen::VectorXd hi = space.upper();
  common::Rng rng(options.seed);
  Samples samples;
  DynamicTree tree(dof, samples, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  PoissonDiskSamples out;
  const long budget = static_cast<long>(options.max_checks_per_sample) * options.target_count;
  std::vector<Eigen::VectorXd> candidates(options.candidates, Eigen::VectorXd(dof));
  std::vector<double> d2(options.candidates);
  std::vector<int> farthest_first(options.candidates);
  constexpr int kSaturation = 20;
  int too_close = 0;
  while (static_cast<int>(samples.qs.size()) < options.target_count &&
         out.collision_checks < budget) {
    if (stop.ShouldStop()) break;  // every turn: in a nearly blocked space the count stalls
    for (int c = 0; c < options.candidates; ++c) {
      for (int d = 0; d < dof; ++d) candidates[c][d] = rng.Uniform(lo[d], hi[d]);
      d2[c] = std::numeric_limits<double>::infinity();
      if (!samples.qs.empty()) {
        size_t index = 0;
        nanoflann::KNNResultSet<double, size_t> result(1);
        result.init(&index, &d2[c]);
        tree.findNeighbors(result, candidates[c].data(), nanoflann::SearchParams());
      }
      farthest_first[c] = c;
    }
    std::stable_sort(farthest_first.begin(), farthest_first.end(),
                     [&](int a, int b) { return d2[a] > d2[b]; });
    // Checked farthest first; the first free one is the sample.
    int taken = -1;
    for (int i = 0; i < options.candidates && taken < 0 && out.collision_checks < budget; ++i) {
      ++out.collision_checks;
      if (checker.IsFree(candidates[farthest_first[i]])) taken = farthest_first[i];
    }
    if (taken < 0) continue;
    if (options.min_spacing > 0.0 && d2[taken] < options.min_spacing * options.min_spacing) {
      if (++too_close >= kSaturation) break;
      continue;
    }
    too_close = 0;
    samples.qs.push_back(candidates[taken]);
    tree.addPoints(samples.qs.size() - 1, samples.qs.size() - 1);
  }
  // Spacing report: nearest-neighbour distance over all samples.
  out.min_spacing = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < samples.qs.size() && samples.qs.size() > 1 && !stop.ShouldStop(); ++i) {
    size_t index[2];
    double d2[2];
    nanoflann::KNNResultSet<double, size_t> result(2);
    result.init(index, d2);
    tree.findNeighbors(result, samples.qs[i].data(), nanoflann::SearchParams());
    out.min_spacing = std::min(out.min_spacing, std::sqrt(d2[1]));
  }
  out.qs = std::move(samples.qs);
  return out;
}

}  // namespace taskseq::roadmap

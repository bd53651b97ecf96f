#include "core/roadmap/poisson_disk.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nanoflann.hpp>

#include "absl/strings/str_cat.h"
#include "core/common/parallel_for.h"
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

// The squared distance from q to the nearest sample (infinity when there is none).
double NearestSquared(const DynamicTree& tree, const Samples& samples, const Eigen::VectorXd& q) {
  double d2 = std::numeric_limits<double>::infinity();
  if (samples.qs.empty()) return d2;
  size_t index = 0;
  nanoflann::KNNResultSet<double, size_t> result(1);
  result.init(&index, &d2);
  tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  return d2;
}

// The squared distance between a and b, summed as nanoflann's L2 metric sums it, so that the
// nearest of two sets found apart is the nearest of their union to the last bit.
double SquaredDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d2 = 0.0;
  for (Eigen::Index d = 0; d < a.size(); ++d) {
    const double diff = a[d] - b[d];
    d2 += diff * diff;
  }
  return d2;
}

// One round's candidates [first, first + count) ordered farthest first by d2.
void FarthestFirst(const std::vector<double>& d2, int first, int count, std::vector<int>& order) {
  for (int c = first; c < first + count; ++c) order[c] = c;
  std::stable_sort(order.begin() + first, order.begin() + first + count,
                   [&](int a, int b) { return d2[a] > d2[b]; });
}

}  // namespace

absl::StatusOr<PoissonDiskSamples> SamplePoissonDisk(const kinematics::JointSpace& space,
                                                     const collision::ConfigurationChecker& checker,
                                                     const PoissonDiskOptions& options,
                                                     const common::Termination& stop) {
  if (options.target_count <= 0 || options.candidates <= 0 || !(options.min_spacing >= 0.0) ||
      options.rounds_ahead <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "roadmap.sampling: target_count, candidates and rounds_ahead must be > 0, got ",
        options.target_count, ", ", options.candidates, " and ", options.rounds_ahead));
  }
  const int dof = space.dof();
  const Eigen::VectorXd lo = space.lower();
  const Eigen::VectorXd hi = space.upper();
  common::Rng rng(options.seed);
  Samples samples;
  DynamicTree tree(dof, samples, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  PoissonDiskSamples out;
  const long budget = static_cast<long>(options.max_checks_per_sample) * options.target_count;
  const int per_round = options.candidates;
  const int batch = std::min(options.rounds_ahead, options.target_count);
  std::vector<Eigen::VectorXd> candidates(static_cast<size_t>(batch) * per_round,
                                          Eigen::VectorXd(dof));
  std::vector<double> d2(candidates.size());
  std::vector<int> order(candidates.size());
  std::vector<signed char> verdict(candidates.size());  // -1 not checked, 0 blocked, 1 free
  constexpr int kSaturation = 20;
  int too_close = 0;
  bool done = false;
  while (!done && static_cast<int>(samples.qs.size()) < options.target_count &&
         out.collision_checks < budget) {
    // A batch of rounds drawn in turn. Their candidates are checked side by side, each round
    // farthest first from the samples before the batch, up to its first free one; then the
    // rounds are taken in turn as if one at a time, their distances lowered by the samples
    // the batch has added, checking whatever the guess missed. A verdict depends on the
    // configuration alone, so the samples are those of checking one round at a time, for any
    // batch and thread count.
    const int rounds = std::min(batch, options.target_count - static_cast<int>(samples.qs.size()));
    for (int c = 0; c < rounds * per_round; ++c) {
      for (int d = 0; d < dof; ++d) candidates[c][d] = rng.Uniform(lo[d], hi[d]);
      verdict[c] = -1;
    }
    common::ParallelFor(rounds, options.num_threads, [&](int round, int /*worker*/) {
      const int first = round * per_round;
      for (int c = first; c < first + per_round; ++c) {
        d2[c] = NearestSquared(tree, samples, candidates[c]);
      }
      FarthestFirst(d2, first, per_round, order);
      for (int i = first; i < first + per_round && !stop.ShouldStop(); ++i) {
        const int c = order[i];
        verdict[c] = checker.IsFree(candidates[c]) ? 1 : 0;
        if (verdict[c] == 1) break;
      }
    });
    const size_t before_batch = samples.qs.size();
    for (int round = 0; round < rounds && !done; ++round) {
      // Every round: in a nearly blocked space the count stalls.
      if (stop.ShouldStop() || out.collision_checks >= budget) {
        done = true;
        break;
      }
      const int first = round * per_round;
      for (int c = first; c < first + per_round; ++c) {
        for (size_t k = before_batch; k < samples.qs.size(); ++k) {
          d2[c] = std::min(d2[c], SquaredDistance(candidates[c], samples.qs[k]));
        }
      }
      FarthestFirst(d2, first, per_round, order);
      int taken = -1;
      for (int i = first; i < first + per_round && taken < 0 && out.collision_checks < budget;
           ++i) {
        ++out.collision_checks;
        const int c = order[i];
        if (verdict[c] < 0) verdict[c] = checker.IsFree(candidates[c]) ? 1 : 0;
        if (verdict[c] == 1) taken = c;
      }
      if (taken < 0) continue;
      if (options.min_spacing > 0.0 && d2[taken] < options.min_spacing * options.min_spacing) {
        done = ++too_close >= kSaturation;
        continue;
      }
      too_close = 0;
      samples.qs.push_back(candidates[taken]);
      tree.addPoints(samples.qs.size() - 1, samples.qs.size() - 1);
    }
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

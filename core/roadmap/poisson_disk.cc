#include "core/roadmap/poisson_disk.h"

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

// The seed's stream of uniform candidates, checked in batches side by side. Which candidates
// the sampler takes depends only on their verdicts, so its samples do not depend on threads.
class CandidateStream {
 public:
  CandidateStream(const kinematics::JointSpace& space,
                  const collision::ConfigurationChecker& checker, uint64_t seed, int num_threads)
      : lo_(space.lower()),
        hi_(space.upper()),
        checker_(checker),
        rng_(seed),
        num_threads_(num_threads) {}

  // The next candidate, and whether it is free.
  bool Next(Eigen::VectorXd& q) {
    if (next_ == batch_.size()) Refill();
    q = batch_[next_];
    return free_[next_++] != 0;
  }

 private:
  static constexpr int kBatch = 256;

  void Refill() {
    batch_.resize(kBatch);
    free_.assign(kBatch, 0);
    for (Eigen::VectorXd& q : batch_) {
      q.resize(lo_.size());
      for (Eigen::Index d = 0; d < lo_.size(); ++d) q[d] = rng_.Uniform(lo_[d], hi_[d]);
    }
    common::ParallelFor(kBatch, num_threads_, [&](int i, int /*worker*/) {
      free_[i] = checker_.IsFree(batch_[i]) ? 1 : 0;
    });
    next_ = 0;
  }

  const Eigen::VectorXd lo_;
  const Eigen::VectorXd hi_;
  const collision::ConfigurationChecker& checker_;
  common::Rng rng_;
  const int num_threads_;
  std::vector<Eigen::VectorXd> batch_;
  std::vector<char> free_;
  size_t next_ = 0;
};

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
  CandidateStream candidates(space, checker, options.seed, options.num_threads);
  Samples samples;
  DynamicTree tree(dof, samples, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  PoissonDiskSamples out;
  const long budget = static_cast<long>(options.max_checks_per_sample) * options.target_count;
  Eigen::VectorXd best(dof);
  Eigen::VectorXd q(dof);
  constexpr int kSaturation = 20;
  int too_close = 0;
  while (static_cast<int>(samples.qs.size()) < options.target_count &&
         out.collision_checks < budget) {
    if ((samples.qs.size() & 63) == 0 && stop.ShouldStop()) break;
    double best_d2 = -1.0;
    int found = 0;
    while (found < options.candidates && out.collision_checks < budget) {
      ++out.collision_checks;
      if (!candidates.Next(q)) continue;
      ++found;
      double d2 = std::numeric_limits<double>::infinity();
      if (!samples.qs.empty()) {
        size_t index = 0;
        nanoflann::KNNResultSet<double, size_t> result(1);
        result.init(&index, &d2);
        tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
      }
      if (d2 > best_d2) {
        best_d2 = d2;
        best = q;
      }
      if (samples.qs.empty()) break;  // the first sample needs no comparison
    }
    if (found == 0) break;
    if (options.min_spacing > 0.0 && best_d2 < options.min_spacing * options.min_spacing) {
      if (++too_close >= kSaturation) break;
      continue;
    }
    too_close = 0;
    samples.qs.push_back(best);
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

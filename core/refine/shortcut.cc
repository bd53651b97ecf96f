#include "core/refine/shortcut.h"

#include <algorithm>

#include "core/common/random.h"

namespace taskseq::refine {

namespace {

// Arc-length positions of the waypoints.
std::vector<double> Stations(const std::vector<Eigen::VectorXd>& path,
                             const kinematics::JointSpace& space) {
  std::vector<double> s{0.0};
  for (size_t i = 1; i < path.size(); ++i)
    s.push_back(s.back() + space.Distance(path[i - 1], path[i]));
  return s;
}

// The point at arc length t, and the index of the segment it lies on.
Eigen::VectorXd PointAt(const std::vector<Eigen::VectorXd>& path, const std::vector<double>& s,
                        const kinematics::JointSpace& space, double t, size_t& segment) {
  segment = std::upper_bound(s.begin(), s.end(), t) - s.begin();
  segment = std::clamp<size_t>(segment, 1, path.size() - 1) - 1;
  const double span = s[segment + 1] - s[segment];
  const double f = span > 0 ? (t - s[segment]) / span : 0.0;
  return space.Interpolate(path[segment], path[segment + 1], std::clamp(f, 0.0, 1.0));
}

}  // namespace

std::vector<Eigen::VectorXd> ShortenPath(const std::vector<Eigen::VectorXd>& path,
                                         const collision::MotionChecker& motion,
                                         const ShortcutOptions& options,
                                         const common::Termination& stop) {
  if (path.size() <= 2) return path;
  const kinematics::JointSpace& space = motion.space();
  // Greedy: from each kept waypoint, the farthest later waypoint in sight.
  std::vector<Eigen::VectorXd> out{path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = i + 1;
    for (size_t k = path.size() - 1; k > i + 1; --k) {
      if (motion.IsInteriorFree(path[i], path[k])) {
        j = k;
        break;
      }
    }
    out.push_back(path[j]);
    i = j;
  }
  // Random: cut a corner between two points on different segments.
  common::Rng rng(options.seed);
  for (int attempt = 0; attempt < options.random_attempts && out.size() > 2; ++attempt) {
    if ((attempt & 15) == 0 && stop.ShouldStop()) break;
    const std::vector<double> s = Stations(out, space);
    double a = rng.Uniform(0, s.back());
    double b = rng.Uniform(0, s.back());
    if (a > b) std::swap(a, b);
    size_t seg_a = 0;
    size_t seg_b = 0;
    const Eigen::VectorXd qa = PointAt(out, s, space, a, seg_a);
    const Eigen::VectorXd qb = PointAt(out, s, space, b, seg_b);
    if (seg_a == seg_b) continue;
    const double old_length = (s[seg_a + 1] - a) + (s[seg_b] - s[seg_a + 1]) + (b - s[seg_b]);
    if (space.Distance(qa, qb) >= old_length - 1e-9) continue;
    // The cut pieces of the old segments are re-checked too: validity at a resolution is
    // a property of the sampled points, and a sub-segment is sampled elsewhere.
    if (!motion.IsFree(qa, qb) || !motion.IsFree(out[seg_a], qa) ||
        !motion.IsFree(qb, out[seg_b + 1])) {
      continue;
    }
    std::vector<Eigen::VectorXd> next(out.begin(), out.begin() + static_cast<long>(seg_a) + 1);
    next.push_back(qa);
    next.push_back(qb);
    next.insert(next.end(), out.begin() + static_cast<long>(seg_b) + 1, out.end());
    // Drop zero-length steps (a point that landed on a waypoint).
    std::vector<Eigen::VectorXd> clean{next.front()};
    for (size_t k = 1; k < next.size(); ++k) {
      if (space.Distance(clean.back(), next[k]) > 1e-12) clean.push_back(next[k]);
    }
    out = std::move(clean);
  }
  return out;
}

}  // namespace taskseq::refine

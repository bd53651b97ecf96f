#include "core/refine/path_validation.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace taskseq::refine {

std::string WhyOutsideLimits(const std::vector<Eigen::VectorXd>& path,
                             const kinematics::JointSpace& space) {
  for (size_t i = 0; i < path.size(); ++i) {
    const std::string why = space.WhyOutside(path[i]);
    if (!why.empty()) return absl::StrCat("waypoint ", i, ": ", why);
  }
  return "";
}

std::string WhyPathInvalid(const std::vector<Eigen::VectorXd>& path,
                           const collision::MotionChecker& fine) {
  if (path.empty()) return "the path is empty";
  if (std::string why = WhyOutsideLimits(path, fine.space()); !why.empty()) return why;
  if (!fine.checker().IsFree(path.front())) return "waypoint 0: in collision";
  for (size_t i = 1; i < path.size(); ++i) {
    if (!fine.IsFree(path[i - 1], path[i]))
      return absl::StrCat("segment ", i - 1, ": in collision");
  }
  return "";
}

std::vector<Eigen::VectorXd> Densify(const std::vector<Eigen::VectorXd>& path,
                                     const kinematics::JointSpace& space, double max_step) {
  if (path.size() < 2) return path;
  std::vector<Eigen::VectorXd> out{path.front()};
  for (size_t i = 1; i < path.size(); ++i) {
    const double length = space.Distance(path[i - 1], path[i]);
    // A power of two of equal pieces: a motion check bisects a segment into a power of two
    // of samples, so checked at the same resolution the pieces sample the configurations the
    // segment's check did (the grids nest), and what was validated is what is output.
    const double needed = std::ceil(length / max_step);
    int steps = 1;
    while (steps < needed && steps < (1 << 30)) steps <<= 1;
    for (int s = 1; s <= steps; ++s) {
      out.push_back(s == steps
                        ? path[i]
                        : space.Interpolate(path[i - 1], path[i], static_cast<double>(s) / steps));
    }
  }
  return out;
}

}  // namespace taskseq::refine

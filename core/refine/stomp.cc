#include "core/refine/stomp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/common/random.h"
#include "core/refine/path_validation.h"

namespace taskseq::refine {

namespace {

// Evenly spaced by arc length, n points, end points kept.
std::vector<Eigen::VectorXd> Resample(const std::vector<Eigen::VectorXd>& path,
                                      const kinematics::JointSpace& space, int n) {
  std::vector<double> s{0.0};
  for (size_t i = 1; i < path.size(); ++i)
    s.push_back(s.back() + space.Distance(path[i - 1], path[i]));
  std::vector<Eigen::VectorXd> out;
  size_t seg = 0;
  for (int k = 0; k < n; ++k) {
    const double t = s.back() * k / (n - 1);
    while (seg + 2 < s.size() && s[seg + 1] < t) ++seg;
    const double span = s[seg + 1] - s[seg];
    const double f = span > 0 ? std::clamp((t - s[seg]) / span, 0.0, 1.0) : 0.0;
    out.push_back(space.Interpolate(path[seg], path[seg + 1], f));
  }
  out.front() = path.front();
  out.back() = path.back();
  return out;
}

}  // namespace

StompResult SmoothPath(const std::vector<Eigen::VectorXd>& path,
                       const collision::MotionChecker& search, const collision::MotionChecker& fine,
                       const StompOptions& options, const common::Termination& stop) {
  const kinematics::JointSpace& space = fine.space();
  StompResult result;
  result.path = path;
  result.length = space.PathLength(path);
  if (path.size() < 2 || options.waypoints < 4) return result;
  const int n = options.waypoints;
  const int interior = n - 2;
  const int dof = space.dof();
  std::vector<Eigen::VectorXd> theta = Resample(path, space, n);

  // Smoothness metric over the interior: R = A^T A with A the second-difference matrix
  // (end points fixed, so they enter only the constant term).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(interior + 2, interior);
  for (int i = 0; i < interior + 2; ++i) {
    for (int d = -1; d <= 1; ++d) {
      const int col = i - 1 + d;
      if (col >= 0 && col < interior) A(i, col) = d == 0 ? -2.0 : 1.0;
    }
  }
  const Eigen::MatrixXd R = A.transpose() * A;
  const Eigen::MatrixXd R_inv = R.inverse();
  // The update's smoothing matrix, scaled as in the paper so no column exceeds 1/N.
  Eigen::MatrixXd M = R_inv;
  for (int c = 0; c < interior; ++c) M.col(c) /= (interior * M.col(c).maxCoeff());
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(R_inv).matrixL();
  const double scale = options.noise_stddev / std::sqrt(R_inv.diagonal().maxCoeff());

  const collision::ConfigurationChecker& checker = fine.checker();
  // Per-waypoint cost: the segment arriving at it plus the collision penalty.
  const auto waypoint_costs = [&](const std::vector<Eigen::VectorXd>& traj, Eigen::VectorXd& q) {
    q.resize(n);
    q[0] = 0.0;
    for (int i = 1; i < n; ++i) {
      q[i] = space.Distance(traj[i - 1], traj[i]);
      if (i < n - 1 && (!space.Contains(traj[i]) || !checker.IsFree(traj[i])))
        q[i] += options.collision_cost;
    }
  };
  const auto total_cost = [&](const std::vector<Eigen::VectorXd>& traj) {
    Eigen::VectorXd q;
    waypoint_costs(traj, q);
    double smooth = 0.0;
    for (int d = 0; d < dof; ++d) {
      Eigen::VectorXd x(interior + 2);
      for (int i = 0; i < n; ++i) x[i] = traj[i][d];
      for (int i = 1; i + 1 < n; ++i) {
        const double acc = x[i - 1] - 2 * x[i] + x[i + 1];
        smooth += acc * acc;
      }
    }
    return q.sum() + options.smoothness_weight * smooth;
  };

  common::Rng rng(options.seed);
  double best_cost = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::VectorXd> start = theta;
  // Each cheaper than the one before and free at the search resolution: a whole trajectory
  // checked at the fine one costs ten times the checks, so only the winner pays that.
  std::vector<std::vector<Eigen::VectorXd>> improving;
  if (IsPathValid(start, search)) {
    best_cost = total_cost(start);
    improving.push_back(start);
  }
  const double input_length = result.length;
  std::vector<std::vector<Eigen::VectorXd>> rollout(options.rollouts, theta);
  std::vector<Eigen::MatrixXd> noise(options.rollouts, Eigen::MatrixXd(interior, dof));
  Eigen::MatrixXd S(options.rollouts, n);
  Eigen::VectorXd q;
  int last_gain = 0;
  for (int it = 0; it < options.iterations; ++it) {
    if (stop.ShouldStop() || it - last_gain >= options.stall_iterations) break;
    for (int k = 0; k < options.rollouts; ++k) {
      for (int d = 0; d < dof; ++d) {
        Eigen::VectorXd z(interior);
        for (int i = 0; i < interior; ++i) z[i] = rng.Normal();
        noise[k].col(d) = scale * (L * z);
      }
      for (int i = 0; i < interior; ++i)
        rollout[k][i + 1] = theta[i + 1] + noise[k].row(i).transpose();
      waypoint_costs(rollout[k], q);
      // Cost-to-go from each waypoint.
      double acc = 0.0;
      for (int i = n - 1; i >= 0; --i) {
        acc += q[i];
        S(k, i) = acc;
      }
    }
    // Probabilities per waypoint, then the weighted, smoothed update.
    Eigen::MatrixXd delta(interior, dof);
    delta.setZero();
    for (int i = 0; i < interior; ++i) {
      const double lo = S.col(i + 1).minCoeff();
      const double hi = S.col(i + 1).maxCoeff();
      Eigen::VectorXd p(options.rollouts);
      for (int k = 0; k < options.rollouts; ++k) {
        p[k] = hi > lo ? std::exp(-options.sensitivity * (S(k, i + 1) - lo) / (hi - lo)) : 1.0;
      }
      p /= p.sum();
      for (int k = 0; k < options.rollouts; ++k) delta.row(i) += p[k] * noise[k].row(i);
    }
    delta = M * delta;
    for (int i = 0; i < interior; ++i) theta[i + 1] += delta.row(i).transpose();
    const double cost = total_cost(theta);
    if (cost < best_cost && IsPathValid(theta, search)) {
      last_gain = it;
      best_cost = cost;
      improving.push_back(theta);
    }
  }
  // The cheapest candidate that the fine resolution passes (the search's can step over a
  // thin obstacle).
  for (auto candidate = improving.rbegin(); candidate != improving.rend(); ++candidate) {
    if (!IsPathValid(*candidate, fine)) continue;
    result.path = *candidate;
    result.length = space.PathLength(result.path);
    result.improved = result.length < input_length - 1e-12 && result.path != start;
    break;
  }
  return result;
}

}  // namespace taskseq::refine

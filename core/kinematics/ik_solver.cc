#include "core/kinematics/ik_solver.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace taskseq::kinematics {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// A closed form: `solve(arm, X_BT, out)` fills up to 8 six-vectors.
template <typename Arm, void (*solve)(const Arm&, const Eigen::Isometry3d&, Ik6Solutions&)>
class ClosedFormSolver final : public IkSolver {
 public:
  ClosedFormSolver(Arm arm, std::string name) : arm_(std::move(arm)), name_(std::move(name)) {}
  std::string description() const override { return name_; }
  void Solve(const Eigen::Isometry3d& X_BT, bool /*position_only*/,
             std::vector<Eigen::VectorXd>& out) const override {
    thread_local Ik6Solutions solutions;  // Reused: no allocation per call but the output.
    solve(arm_, X_BT, solutions);
    out.reserve(out.size() + solutions.size());
    for (const Vector6d& q : solutions) out.emplace_back(q);
  }

 private:
  Arm arm_;
  std::string name_;
};

std::unique_ptr<IkSolver> MakeOpwSolver(OpwArm arm) {
  return std::make_unique<ClosedFormSolver<OpwArm, SolveOpwIk>>(std::move(arm), "OPW closed form");
}

std::unique_ptr<IkSolver> MakeUrSolver(UrArm arm) {
  return std::make_unique<ClosedFormSolver<UrArm, SolveUrIk>>(std::move(arm), "UR closed form");
}

class NumericSolver final : public IkSolver {
 public:
  NumericSolver(const SerialChain& chain, const NumericIkOptions& options) : ik_(chain, options) {}
  std::string description() const override {
    return absl::StrCat("numeric (damped least squares, ", ik_.options().starts, " starts)");
  }
  void Solve(const Eigen::Isometry3d& X_BT, bool position_only,
             std::vector<Eigen::VectorXd>& out) const override {
    ik_.Solve(X_BT, position_only, out);
  }

 private:
  NumericIk ik_;
};

// One joint held at each of a set of values; the other joints solved by `inner`.
class FreeJointSolver final : public IkSolver {
 public:
  struct Slice {
    double value;
    std::unique_ptr<IkSolver> inner;
  };
  FreeJointSolver(int joint, std::string name, double step, std::vector<Slice> slices)
      : joint_(joint), name_(std::move(name)), step_(step), slices_(std::move(slices)) {}
  std::string description() const override {
    return absl::StrFormat("%s every %g rad (%d values), %s", name_, step_,
                           static_cast<int>(slices_.size()), slices_.front().inner->description());
  }
  void Solve(const Eigen::Isometry3d& X_BT, bool position_only,
             std::vector<Eigen::VectorXd>& out) const override {
    std::vector<Eigen::VectorXd> sub;
    for (const Slice& s : slices_) {
      sub.clear();
      s.inner->Solve(X_BT, position_only, sub);
      for (const Eigen::VectorXd& q6 : sub) {
        Eigen::VectorXd q(q6.size() + 1);
        q << q6.head(joint_), WrapToPi(s.value), q6.tail(q6.size() - joint_);
        out.push_back(std::move(q));
      }
    }
  }

 private:
  int joint_;
  std::string name_;
  double step_;
  std::vector<Slice> slices_;
};

// The chain with joint `index` fixed at `value`.
absl::StatusOr<SerialChain> LockJoint(const SerialChain& chain, int index, double value) {
  std::vector<ChainJoint> joints = chain.joints();
  const Eigen::Isometry3d X_PL = joints[index].X_PJ * joints[index].CalcMotion(value);
  joints.erase(joints.begin() + index);
  Eigen::Isometry3d X_LT = chain.X_LT();
  if (index < static_cast<int>(joints.size())) {
    joints[index].X_PJ = X_PL * joints[index].X_PJ;
  } else {
    X_LT = X_PL * X_LT;
  }
  return SerialChain::Create(std::move(joints), X_LT);
}

absl::StatusOr<std::unique_ptr<IkSolver>> MakeSixDofSolver(const SerialChain& chain,
                                                           const IkChoice& choice) {
  switch (choice.family) {
    case IkFamily::kOpw: {
      if (choice.opw) {
        auto status = CheckOpwMatchesChain(*choice.opw, chain);
        if (!status.ok()) return status;
        return MakeOpwSolver(*choice.opw);
      }
      auto arm = FitOpwArm(chain);
      if (!arm.ok()) return arm.status();
      return MakeOpwSolver(*std::move(arm));
    }
    case IkFamily::kUr: {
      if (choice.ur) {
        auto status = CheckUrMatchesChain(*choice.ur, chain);
        if (!status.ok()) return status;
        return MakeUrSolver(*choice.ur);
      }
      auto arm = FitUrArm(chain);
      if (!arm.ok()) return arm.status();
      return MakeUrSolver(*std::move(arm));
    }
    case IkFamily::kNumeric:
      return std::make_unique<NumericSolver>(chain, choice.numeric);
    case IkFamily::kAuto:
      break;
  }
  if (chain.dof() == 6) {
    if (auto opw = FitOpwArm(chain); opw.ok()) return MakeOpwSolver(*opw);
    if (auto ur = FitUrArm(chain); ur.ok()) return MakeUrSolver(*ur);
  }
  return std::make_unique<NumericSolver>(chain, choice.numeric);
}

}  // namespace

absl::StatusOr<std::unique_ptr<IkSolver>> MakeIkSolver(const SerialChain& chain,
                                                       const IkChoice& choice) {
  const auto prefixed = [](const absl::Status& s) {
    return absl::Status(s.code(), absl::StrCat("ik: ", s.message()));
  };
  if (chain.dof() <= 6 || choice.family == IkFamily::kNumeric) {
    auto solver = MakeSixDofSolver(chain, choice);
    if (!solver.ok()) return prefixed(solver.status());
    return solver;
  }
  if (chain.dof() > 7) {
    return absl::InvalidArgumentError(absl::StrCat(
        "ik: ", chain.dof(), " joints: only one free joint is supported; use the numeric solver"));
  }
  int index = chain.dof() - 1;
  if (!choice.free_joint.empty()) {
    index = -1;
    for (int i = 0; i < chain.dof(); ++i) {
      if (chain.joints()[i].name == choice.free_joint) index = i;
    }
    if (index < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("ik.free_joint: '", choice.free_joint, "' is not a joint of the chain"));
    }
  }
  if (!(choice.free_joint_step >= 1e-3) || !std::isfinite(choice.free_joint_step)) {
    return absl::InvalidArgumentError("ik.free_joint_step: must be at least 0.001 rad");
  }
  const ChainJoint& free = chain.joints()[index];
  double lo = free.lower;
  double hi = free.upper;
  if (free.type == JointType::kContinuous) {
    lo = -std::numbers::pi;
    hi = std::numbers::pi - choice.free_joint_step;
  }
  const int count = static_cast<int>(std::floor((hi - lo) / choice.free_joint_step)) + 1;
  if (count > 10000) {
    return absl::InvalidArgumentError(
        "ik.free_joint_step: more than 10000 values of the free joint");
  }
  // Centre the values inside the limits.
  const double start = lo + 0.5 * ((hi - lo) - (count - 1) * choice.free_joint_step);
  std::vector<FreeJointSolver::Slice> slices;
  for (int k = 0; k < count; ++k) {
    const double value = start + k * choice.free_joint_step;
    auto sub = LockJoint(chain, index, value);
    if (!sub.ok()) return prefixed(sub.status());
    auto inner = MakeSixDofSolver(*sub, choice);
    if (!inner.ok()) return prefixed(inner.status());
    slices.push_back({value, *std::move(inner)});
  }
  return std::make_unique<FreeJointSolver>(index, free.name, choice.free_joint_step,
                                           std::move(slices));
}

}  // namespace taskseq::kinematics

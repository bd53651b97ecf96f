#include "client/model_command.h"

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "core/kinematics/axis_geometry.h"
#include "core/kinematics/ik_solver.h"
#include "core/model/urdf_model.h"

namespace taskseq::client {

namespace {

struct ModelArgs {
  std::string urdf;
  std::string srdf;
  std::string base;
  std::string tip;
};

int RunModel(const ModelArgs& args) {
  model::UrdfOptions options{args.base, args.tip, ""};
  if (!args.srdf.empty()) {
    std::ifstream in(args.srdf);
    if (!in) {
      std::fprintf(stderr, "taskseq model: --srdf %s: cannot open the file\n", args.srdf.c_str());
      return 2;
    }
    std::stringstream text;
    text << in.rdbuf();
    options.srdf_xml = text.str();
  }
  auto model = model::LoadUrdfFile(args.urdf, options);
  if (!model.ok()) {
    std::fprintf(stderr, "taskseq model: %s: %s\n", args.urdf.c_str(),
                 std::string(model.status().message()).c_str());
    return 2;
  }
  std::printf("robot '%s': %d joints from '%s' to '%s'\n", model->name.c_str(), model->chain.dof(),
              model->link_names.front().c_str(), args.tip.empty() ? "tool0" : args.tip.c_str());
  const std::vector<kinematics::JointAxis> axes = kinematics::JointAxesAtZero(model->chain);
  for (int i = 0; i < model->chain.dof(); ++i) {
    const auto& j = model->chain.joints()[i];
    const Eigen::Vector3d u = model->X_WB.linear() * axes[i].direction_B;
    std::printf("  %-24s [%8.4f, %8.4f]  axis at q = 0 (%6.3f, %6.3f, %6.3f)  moves %s\n",
                j.name.c_str(), j.lower, j.upper, u.x(), u.y(), u.z(),
                model->link_names[i + 1].c_str());
  }
  auto ik = kinematics::MakeIkSolver(model->chain, {});
  std::printf("IK: %s\n",
              ik.ok() ? (*ik)->description().c_str() : std::string(ik.status().message()).c_str());
  std::printf("collision: %zu geometries, %d mesh files, %d triangles, %zu disabled link pairs\n",
              model->geometry.size(), model->num_meshes, model->num_triangles,
              model->disabled_pairs.size());
  const Eigen::Isometry3d X_WT =
      model->X_WB * model->chain.CalcToolPose(Eigen::VectorXd::Zero(model->chain.dof()));
  const Eigen::Quaterniond q(X_WT.linear());
  std::printf(
      "tool at q = 0, in the root frame: position (%.4f, %.4f, %.4f), "
      "quaternion xyzw (%.4f, %.4f, %.4f, %.4f), z axis (%.3f, %.3f, %.3f)\n",
      X_WT.translation().x(), X_WT.translation().y(), X_WT.translation().z(), q.x(), q.y(), q.z(),
      q.w(), X_WT.linear()(0, 2), X_WT.linear()(1, 2), X_WT.linear()(2, 2));
  for (const std::string& w : model->warnings) std::printf("warning: %s\n", w.c_str());
  return 0;
}

}  // namespace

void AddModelCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ModelArgs>();
  CLI::App* cmd = app.add_subcommand("model", "Show what taskseq makes of a URDF");
  cmd->add_option("urdf", args->urdf, "URDF file (meshes resolve inside its folder)")->required();
  cmd->add_option("--srdf", args->srdf, "SRDF file with disabled collision pairs");
  cmd->add_option("--base", args->base, "Base link (default: the root link)");
  cmd->add_option("--tip", args->tip, "Tip link (default: tool0)");
  cmd->callback([args, &exit_code] { exit_code = RunModel(*args); });
}

}  // namespace taskseq::client

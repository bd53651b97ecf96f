#include "api/workspace_spec.h"

namespace taskseq::api {

v1::CreateWorkspaceRequest WorkspaceSpecOf(const v1::SolveJob& job) {
  v1::CreateWorkspaceRequest spec;
  *spec.mutable_robot() = job.robot();
  *spec.mutable_obstacles() = job.obstacles();
  *spec.mutable_joint_limits() = job.joint_limits();
  *spec.mutable_roadmap() = job.options().roadmap();
  spec.set_seed(job.options().seed());
  spec.set_scene_yaml(job.scene_yaml());
  return spec;
}

}  // namespace taskseq::api

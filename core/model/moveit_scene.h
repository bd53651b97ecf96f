#pragma once

/// @file
/// MoveIt planning scenes and motion-plan requests in their YAML form (as MoveIt and
/// MotionBenchMaker write them): collision objects as obstacles, and the start and goal
/// joint values of a request.

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

#include "core/collision/shape.h"

namespace taskseq::model {

/// The box, sphere and cylinder primitives of `world.collision_objects`, posed in the
/// scene's frame (the URDF's root). An object's `pose`, when present, is applied to its
/// primitive poses. InvalidArgument names the field ("world.collision_objects[2].
/// primitives[0].dimensions: a box needs 3 values").
absl::StatusOr<std::vector<collision::Obstacle>> ParseMoveItScene(absl::string_view yaml);

/// A motion-plan request's start state and the goal's joint constraints, by joint name.
struct MoveItRequest {
  std::map<std::string, double> start;
  std::map<std::string, double> goal;
};
absl::StatusOr<MoveItRequest> ParseMoveItRequest(absl::string_view yaml);

}  // namespace taskseq::model

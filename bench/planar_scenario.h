#pragma once

// The seed paper's planar scenario (bench/data/planar_rr_seed.json, a copy of
// ../shared/scenarios/planar_rr_seed.json) as configurations: every IK solution of every
// task, its 2pi copies within the limits, the collision-free ones.

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/collision/planar_scene.h"
#include "core/kinematics/planar_arm.h"
#include "core/kinematics/torus_copies.h"

namespace taskseq::bench {

struct PlanarScenario {
  std::vector<double> link_lengths;
  std::vector<collision::PlanarBox> boxes;
  std::vector<Eigen::Vector2d> task_positions;
  std::vector<Eigen::VectorXd> configs;          // collision-free configurations
  std::vector<int> task_of;                      // task index of each configuration
  std::vector<std::pair<int, int>> cross_pairs;  // unordered pairs of different tasks
};

inline PlanarScenario LoadPlanarScenario(double joint_limit) {
  std::ifstream in(std::string(TASKSEQ_SOURCE_DIR) + "/bench/data/planar_rr_seed.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  PlanarScenario s;
  s.link_lengths = j["robot"]["link_lengths"].get<std::vector<double>>();
  for (const auto& o : j["obstacles"]) {
    s.boxes.push_back(
        {Eigen::Vector2d(o["min"][0], o["min"][1]), Eigen::Vector2d(o["max"][0], o["max"][1])});
  }
  const collision::PlanarSegmentWorld exact(s.link_lengths, s.boxes);
  const auto arm = kinematics::PlanarArm::Create(s.link_lengths);
  const auto space = kinematics::JointSpace::Symmetric(2, joint_limit);
  for (const auto& t : j["tasks"]) {
    const Eigen::Vector2d p(t["position"][0], t["position"][1]);
    const int task = static_cast<int>(s.task_positions.size());
    s.task_positions.push_back(p);
    for (const auto& q : arm->SolvePosition(p).solutions) {
      for (const auto& copy : kinematics::TorusCopies(space, q)) {
        if (!exact.IsFree(copy)) continue;
        s.configs.push_back(copy);
        s.task_of.push_back(task);
      }
    }
  }
  for (int a = 0; a < static_cast<int>(s.configs.size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(s.configs.size()); ++b) {
      if (s.task_of[a] != s.task_of[b]) s.cross_pairs.emplace_back(a, b);
    }
  }
  return s;
}

}  // namespace taskseq::bench

#pragma once

// The seed paper's planar scenario as a Problem, for pipeline tests (read from
// bench/data/planar_rr_seed.json, a copy of ../shared/scenarios/planar_rr_seed.json).

#include <fstream>
#include <memory>
#include <numbers>

#include <nlohmann/json.hpp>

#include "core/sequencing/planar_cell.h"

namespace taskseq::sequencing::testing {

struct PlanarFixture {
  std::unique_ptr<PlanarCell> cell;
  Problem problem;
  std::vector<std::string> expected_unreachable;
};

inline PlanarFixture LoadPlanar(double limit, bool with_home) {
  std::ifstream in(std::string(TASKSEQ_SOURCE_DIR) + "/bench/data/planar_rr_seed.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<collision::PlanarBox> boxes;
  for (const auto& o : j["obstacles"]) {
    boxes.push_back(
        {Eigen::Vector2d(o["min"][0], o["min"][1]), Eigen::Vector2d(o["max"][0], o["max"][1])});
  }
  PlanarFixture f;
  f.cell = *PlanarCell::Create(j["robot"]["link_lengths"].get<std::vector<double>>(),
                               kinematics::JointSpace::Symmetric(2, limit), boxes);
  f.problem.cell = f.cell.get();
  for (const auto& t : j["tasks"]) {
    f.problem.tasks.push_back(
        {std::to_string(t["id"].get<int>()),
         geometry::Pose::FromTranslation(Eigen::Vector3d(t["position"][0], t["position"][1], 0)),
         true});
  }
  if (with_home) f.problem.q_home = Eigen::Vector2d(j["home"][0], j["home"][1]);
  f.expected_unreachable = {"1", "3", "12", "15", "17", "19", "21", "25", "26"};
  return f;
}

}  // namespace taskseq::sequencing::testing

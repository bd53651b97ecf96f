#include "core/model/moveit_scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace taskseq::model {
namespace {

using ::testing::HasSubstr;

TEST(MoveItSceneTest, ReadsPrimitivesAndPoses) {
  const char* yaml = R"(
world:
  collision_objects:
    - id: table
      primitives:
        - type: box
          dimensions: [1.0, 0.5, 0.1]
      primitive_poses:
        - position: [0.5, 0, 0.4]
          orientation: [0, 0, 0, 1]
    - id: can
      pose: {position: {x: 1, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
      primitives:
        - {type: cylinder, dimensions: [0.2, 0.05]}
        - {type: sphere, dimensions: [0.1]}
      primitive_poses:
        - position: [0, 0, 0.1]
          orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]
        - {position: [0, 0, 0.3]}
)";
  auto scene = ParseMoveItScene(yaml);
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->size(), 3u);
  EXPECT_EQ((*scene)[0].name, "table");
  EXPECT_EQ((*scene)[0].shape.kind, collision::ShapeKind::kBox);
  EXPECT_DOUBLE_EQ((*scene)[0].shape.box_size.x(), 1.0);
  EXPECT_EQ((*scene)[1].name, "can/0");
  EXPECT_DOUBLE_EQ((*scene)[1].shape.radius, 0.05);
  EXPECT_DOUBLE_EQ((*scene)[1].shape.length, 0.2);
  EXPECT_NEAR((*scene)[1].X_WG.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR((*scene)[2].X_WG.translation().z(), 0.3, 1e-12);
}

TEST(MoveItSceneTest, ErrorsNameTheField) {
  auto wrong_dims = ParseMoveItScene(R"(
world:
  collision_objects:
    - id: a
      primitives: [{type: box, dimensions: [1, 2]}]
      primitive_poses: [{position: [0, 0, 0]}]
)");
  ASSERT_FALSE(wrong_dims.ok());
  EXPECT_THAT(wrong_dims.status().message(),
              HasSubstr("world.collision_objects[0].primitives[0].dimensions: a box needs 3"));
  auto cone = ParseMoveItScene(R"(
world:
  collision_objects:
    - primitives: [{type: cone, dimensions: [1, 2]}]
      primitive_poses: [{position: [0, 0, 0]}]
)");
  ASSERT_FALSE(cone.ok());
  EXPECT_THAT(cone.status().message(), HasSubstr("'cone' is not box, sphere or cylinder"));
  auto bad_quaternion = ParseMoveItScene(R"(
world:
  collision_objects:
    - primitives: [{type: sphere, dimensions: [1]}]
      primitive_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 2]}]
)");
  ASSERT_FALSE(bad_quaternion.ok());
  EXPECT_THAT(bad_quaternion.status().message(),
              HasSubstr("world.collision_objects[0].primitive_poses[0].orientation"));
  auto not_yaml = ParseMoveItScene("world: [unclosed");
  ASSERT_FALSE(not_yaml.ok());
  EXPECT_THAT(not_yaml.status().message(), HasSubstr("scene: line"));
}

}  // namespace
}  // namespace taskseq::model

// libFuzzer target: a robot as UploadRobot receives it and the disk cache keeps it
// (server::LoadRobot): URDF, SRDF, IK choice and the collision meshes as bytes, which reach
// assimp's importers. The first byte chooses what the rest is. Even: a RobotUpload in
// protobuf's wire format. Odd: one mesh file, its format named by the byte's next bits, in a
// two-link URDF whose arm link collides through it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "server/robot_loading.h"

namespace {

constexpr char kUrdf[] = R"(<robot name="two">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0 0 0.1"/><geometry><mesh filename="package://two/meshes/arm.EXT" scale="1 1 2"/></geometry></collision></link>
  <link name="tool0"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="tool0"/><origin xyz="0.3 0 0"/></joint>
</robot>)";

// What URDFs use (shared robots: STL, COLLADA, OBJ) and a few more assimp reads.
constexpr std::array<const char*, 8> kExtensions = {"stl", "dae", "obj", "ply",
                                                    "off", "3ds", "glb", "STL"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  taskseq::v1::RobotUpload upload;
  if ((data[0] & 1) == 0) {
    if (!upload.ParseFromString(rest)) return 0;
  } else {
    const std::string ext = kExtensions[(data[0] >> 1) % kExtensions.size()];
    std::string urdf = kUrdf;
    urdf.replace(urdf.find("EXT"), 3, ext);
    upload.set_urdf_xml(urdf);
    (*upload.mutable_meshes())["meshes/arm." + ext] = rest;
  }
  // As a server started with --read-collada reads it, so that COLLADA is fuzzed too.
  (void)taskseq::server::LoadRobot(upload, /*read_collada=*/true, "robot.upload");
  return 0;
}

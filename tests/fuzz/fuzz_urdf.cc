// libFuzzer target: URDF loading (urdfdom's parse, our tree checks, chain extraction, IK
// family detection), with one small mesh available to the collision elements that name it.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "core/model/mesh_source.h"
#include "core/model/urdf_model.h"

namespace {

constexpr char kMesh[] =
    "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 0.1 0 0\n"
    "   vertex 0 0.1 0\n  endloop\n endfacet\nendsolid t\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  static const taskseq::model::InMemoryMeshSource meshes({{"mesh.stl", kMesh}});
  (void)taskseq::model::CollisionMeshUris(xml);
  (void)taskseq::model::LoadUrdf(xml, meshes, {});
  return 0;
}

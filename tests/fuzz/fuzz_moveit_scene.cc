// libFuzzer target: MoveIt planning-scene and motion-request YAML.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/model/moveit_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  (void)taskseq::model::ParseMoveItScene(yaml);
  (void)taskseq::model::ParseMoveItRequest(yaml);
  return 0;
}

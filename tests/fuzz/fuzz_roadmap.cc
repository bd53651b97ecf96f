// libFuzzer target: reading a roadmap back from the cache (Roadmap::Deserialize), the file
// an attacker who can write a shared cache folder controls. Each input is tried as a whole
// file, and as edits to a real roadmap's file (4 bytes of offset, then bytes to write there)
// with its checksum made to match again, so that the fuzzer reaches past the checksum.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/collision/checkers.h"
#include "core/kinematics/joint_space.h"
#include "core/roadmap/roadmap.h"

namespace {

class FreeSpace final : public taskseq::collision::ConfigurationChecker {
 public:
  bool IsFree(const Eigen::VectorXd& /*q*/) const override {
    CountCheck();
    return true;
  }
};

const taskseq::kinematics::JointSpace& Space() {
  static const auto* space = new auto(taskseq::kinematics::JointSpace::Symmetric(2, 3.0));
  return *space;
}

const std::string& RealFile() {
  static const std::string* bytes = [] {
    taskseq::roadmap::RoadmapOptions options;
    options.sampling.target_count = 40;
    options.sampling.num_threads = 1;
    const FreeSpace free;
    return new std::string(taskseq::roadmap::Roadmap::Build(Space(), free, options)->Serialize());
  }();
  return *bytes;
}

// The checksum the file format ends with (FNV-1a over the rest), as anyone can compute it.
void Reseal(std::string& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i + sizeof(uint64_t) < bytes.size(); ++i) {
    h ^= static_cast<unsigned char>(bytes[i]);
    h *= 1099511628211ull;
  }
  std::memcpy(bytes.data() + bytes.size() - sizeof(h), &h, sizeof(h));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  (void)taskseq::roadmap::Roadmap::Deserialize(input, Space());
  if (size < 4) return 0;
  std::string edited = RealFile();
  uint32_t offset = 0;
  std::memcpy(&offset, data, sizeof(offset));
  offset %= static_cast<uint32_t>(edited.size() - sizeof(uint64_t));
  const size_t count = std::min(size - 4, edited.size() - sizeof(uint64_t) - offset);
  std::memcpy(edited.data() + offset, data + 4, count);
  Reseal(edited);
  (void)taskseq::roadmap::Roadmap::Deserialize(edited, Space());
  return 0;
}

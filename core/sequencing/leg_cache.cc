#include "core/sequencing/leg_cache.h"

namespace taskseq::sequencing {

namespace {

size_t PathBytes(const std::vector<Eigen::VectorXd>& path) {
  size_t bytes = 64;
  for (const auto& q : path) bytes += 32 + sizeof(double) * static_cast<size_t>(q.size());
  return bytes;
}

}  // namespace

std::string LegCache::Key(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                          const std::string& tag) {
  std::string key(reinterpret_cast<const char*>(a.data()), sizeof(double) * a.size());
  key.append(reinterpret_cast<const char*>(b.data()), sizeof(double) * b.size());
  key += tag;
  return key;
}

void LegCache::MakeRoomLocked(size_t bytes) {
  if (bytes_ + bytes <= max_bytes_) return;
  estimates_.clear();
  refined_.clear();
  bytes_ = 0;
}

template <typename Value>
std::optional<Value> LegCache::FindLocked(const std::map<std::string, Value>& map,
                                          const std::string& key) const {
  const auto it = map.find(key);
  if (it == map.end()) {
    ++misses_;
    return std::nullopt;
  }
  ++hits_;
  return it->second;
}

std::optional<roadmap::CostEstimate> LegCache::FindEstimate(const Eigen::VectorXd& a,
                                                            const Eigen::VectorXd& b,
                                                            const std::string& tag) const {
  const std::string key = Key(a, b, tag);
  const std::lock_guard<std::mutex> lock(mutex_);
  return FindLocked(estimates_, key);
}

void LegCache::PutEstimate(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                           const std::string& tag, const roadmap::CostEstimate& estimate) {
  std::string key = Key(a, b, tag);
  const size_t bytes = key.size() + PathBytes(estimate.path) + estimate.reason.size();
  const std::lock_guard<std::mutex> lock(mutex_);
  MakeRoomLocked(bytes);
  if (estimates_.emplace(std::move(key), estimate).second) bytes_ += bytes;
}

std::optional<RefinedLeg> LegCache::FindRefined(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                                const std::string& tag) const {
  const std::string key = Key(a, b, tag);
  const std::lock_guard<std::mutex> lock(mutex_);
  return FindLocked(refined_, key);
}

void LegCache::PutRefined(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                          const std::string& tag, const RefinedLeg& leg) {
  std::string key = Key(a, b, tag);
  const size_t bytes = key.size() + PathBytes(leg.path);
  const std::lock_guard<std::mutex> lock(mutex_);
  MakeRoomLocked(bytes);
  if (refined_.emplace(std::move(key), leg).second) bytes_ += bytes;
}

size_t LegCache::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return estimates_.size() + refined_.size();
}

size_t LegCache::memory_bytes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

long LegCache::hits() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

long LegCache::misses() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}

}  // namespace taskseq::sequencing

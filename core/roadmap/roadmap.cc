#include "core/roadmap/roadmap.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/point_index.h"
#include "core/common/status_macros.h"

namespace taskseq::roadmap {

namespace {

// Near scans every node instead of querying the 3^c images of a point on c continuous joints
// while there are at most this many nodes an image.
constexpr int kScanNodesPerImage = 200;

// Near's order: (node, distance) pairs by distance, ties by node.
bool NearestFirst(const std::pair<int, double>& a, const std::pair<int, double>& b) {
  return a.second < b.second || (a.second == b.second && a.first < b.first);
}

constexpr char kMagic[4] = {'T', 'S', 'R', 'M'};
constexpr uint32_t kVersion = 1;

// FNV-1a, 64 bit: cheap and good enough to catch truncation and bit rot.
uint64_t Fnv1a(const char* data, size_t size) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (size_t i = 0; i < size; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The joint space's types and limits, hashed: a roadmap only fits the space it was built in.
uint64_t Fingerprint(const kinematics::JointSpace& space) {
  std::string bytes;
  for (const auto& j : space.joints()) {
    bytes.append(reinterpret_cast<const char*>(&j.type), sizeof(j.type));
    bytes.append(reinterpret_cast<const char*>(&j.lower), sizeof(j.lower));
    bytes.append(reinterpret_cast<const char*>(&j.upper), sizeof(j.upper));
  }
  return Fnv1a(bytes.data(), bytes.size());
}

template <class T>
void Put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  bool Get(T& value) {
    if (pos_ + sizeof(T) > bytes_.size()) return false;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  size_t pos() const { return pos_; }

 private:
  const std::string& bytes_;
  size_t pos_ = 0;
};

}  // namespace

struct Roadmap::Index {
  explicit Index(const Eigen::MatrixXd& points) : tree(points) {}
  common::PointIndex tree;
};

void Roadmap::StateArray::Reset(size_t n) {
  data = std::make_unique<std::atomic<uint8_t>[]>(n);
  count = n;
  for (size_t i = 0; i < n; ++i) data[i].store(0, std::memory_order_relaxed);
}

Roadmap::Roadmap(kinematics::JointSpace space) : space_(std::move(space)) {}
Roadmap::Roadmap(Roadmap&&) noexcept = default;
Roadmap& Roadmap::operator=(Roadmap&&) noexcept = default;
Roadmap::~Roadmap() = default;

void Roadmap::BuildIndex() {
  Eigen::MatrixXd points(space_.dof(), num_nodes());
  for (int i = 0; i < num_nodes(); ++i) points.col(i) = nodes_[i];
  if (ScansForNear()) {
    node_matrix_ = points.transpose().array();
    for (int d = 0; d < space_.dof(); ++d) {
      if (space_.joints()[d].type != kinematics::JointType::kContinuous) continue;
      node_matrix_.col(d) = node_matrix_.col(d).unaryExpr(&kinematics::WrapToPi);
    }
  }
  index_ = std::make_unique<Index>(points);
}

int Roadmap::NearImages() const {
  int images = 1;
  for (const kinematics::JointLimit& j : space_.joints()) {
    if (j.type == kinematics::JointType::kContinuous) images *= 3;
  }
  return images;
}

bool Roadmap::ScansForNear() const {
  const int images = NearImages();
  return images > 3 && num_nodes() <= kScanNodesPerImage * images;
}

std::vector<std::pair<int, double>> Roadmap::NearByScan(const Eigen::VectorXd& q_normal,
                                                        double radius, int max_count) const {
  // Squared distances the short way round (nodes lie in [-pi, pi): one turn at most), for
  // every node at once.
  thread_local Eigen::ArrayXd delta;
  thread_local Eigen::ArrayXd distance2;
  constexpr double kPi = std::numbers::pi;
  distance2.setZero(num_nodes());
  for (int d = 0; d < space_.dof(); ++d) {
    delta = (node_matrix_.col(d) - q_normal[d]).abs();
    if (space_.joints()[d].type == kinematics::JointType::kContinuous) {
      delta = delta.min(2.0 * kPi - delta);  // |delta| < 2pi: both lie in [-pi, pi)
    }
    distance2 += delta.square();
  }
  std::vector<std::pair<double, int>> within;
  const double radius2 = radius * radius * (1.0 + 1e-12);
  for (int i = 0; i < num_nodes(); ++i) {
    if (distance2[i] <= radius2) within.emplace_back(distance2[i], i);
  }
  const auto keep = std::min(within.size(), static_cast<size_t>(std::max(0, max_count)));
  std::partial_sort(within.begin(), within.begin() + static_cast<long>(keep), within.end());
  std::vector<std::pair<int, double>> out;
  for (size_t k = 0; k < keep; ++k) {
    const double dist = space_.Distance(q_normal, nodes_[within[k].second]);
    if (dist <= radius) out.emplace_back(within[k].second, dist);
  }
  std::sort(out.begin(), out.end(), NearestFirst);
  return out;
}

std::vector<std::pair<int, double>> Roadmap::Near(const Eigen::VectorXd& q, double radius,
                                                  int max_count) const {
  std::vector<std::pair<int, double>> out;
  if (num_nodes() == 0) return out;
  // Continuous joints wrap: query the 3^c shifted images of q, keep true distances. A node's
  // distance is that of its nearest image, so the images' nearest hold the true nearest.
  std::vector<int> wrapped;
  for (int d = 0; d < space_.dof(); ++d) {
    if (space_.joints()[d].type == kinematics::JointType::kContinuous) wrapped.push_back(d);
  }
  const Eigen::VectorXd q_normal = space_.Normalize(q);
  // Up to a few hundred nodes an image, one pass over all nodes costs less than the queries.
  if (node_matrix_.size() > 0) return NearByScan(q_normal, radius, max_count);
  const int images = NearImages();
  // Images nearest first by the least distance any node (inside [-pi, pi)) can have from
  // them: past the radius, or past the max_count-th nearest found, the rest hold none nearer.
  std::vector<std::pair<double, int>> by_bound;
  by_bound.reserve(static_cast<size_t>(images));
  for (int image = 0; image < images; ++image) {
    double bound2 = 0.0;
    int code = image;
    for (int d : wrapped) {
      const int shift = code % 3 - 1;
      const double gap =
          shift > 0 ? q_normal[d] + std::numbers::pi : std::numbers::pi - q_normal[d];
      if (shift != 0) bound2 += gap * gap;
      code /= 3;
    }
    by_bound.emplace_back(std::sqrt(bound2), image);
  }
  std::sort(by_bound.begin(), by_bound.end());
  for (const auto& [bound, image] : by_bound) {
    if (bound > radius) break;
    if (static_cast<int>(out.size()) >= max_count && bound >= out.back().second) break;
    Eigen::VectorXd shifted = q_normal;
    int code = image;
    for (int d : wrapped) {
      shifted[d] += (code % 3 - 1) * 2.0 * std::numbers::pi;
      code /= 3;
    }
    for (const auto& nb : index_->tree.NearestWithin(shifted, max_count, radius)) {
      const double dist = space_.Distance(q, nodes_[nb.index]);
      if (dist <= radius) out.emplace_back(nb.index, dist);
    }
    std::sort(out.begin(), out.end(), NearestFirst);
    out.erase(std::unique(out.begin(), out.end()), out.end());
    if (static_cast<int>(out.size()) > max_count) out.resize(max_count);
  }
  return out;
}

bool Roadmap::Connect(int max_neighbours, const common::Termination& stop) {
  const int n = num_nodes();
  // Each node's nearest within the radius; the edge set is their symmetric union.
  std::vector<std::vector<std::pair<int, double>>> adjacency(n);
  for (int i = 0; i < n; ++i) {
    if ((i & 255) == 0 && stop.ShouldStop()) return false;
    for (const auto& [j, d] : Near(nodes_[i], connection_radius_, max_neighbours + 1)) {
      if (j == i) continue;
      adjacency[i].emplace_back(j, d);
      adjacency[j].emplace_back(i, d);
    }
  }
  row_start_.assign(n + 1, 0);
  col_.clear();
  length_.clear();
  edge_id_.clear();
  int edges = 0;
  for (int i = 0; i < n; ++i) {
    auto& list = adjacency[i];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end(),
                           [](const auto& a, const auto& b) { return a.first == b.first; }),
               list.end());
    for (const auto& [j, d] : list) {
      col_.push_back(j);
      length_.push_back(d);
      edge_id_.push_back(-1);
    }
    row_start_[i + 1] = col_.size();
  }
  // Number each undirected edge once: the entry (i, j), i < j, owns the id.
  for (int i = 0; i < n; ++i) {
    for (size_t k = row_start_[i]; k < row_start_[i + 1]; ++k) {
      const int j = col_[k];
      if (i < j) {
        edge_id_[k] = edges++;
      } else {
        const auto begin = col_.begin() + static_cast<long>(row_start_[j]);
        const auto end = col_.begin() + static_cast<long>(row_start_[j + 1]);
        edge_id_[k] = edge_id_[static_cast<size_t>(std::lower_bound(begin, end, i) - col_.begin())];
      }
    }
  }
  edge_state_.Reset(edges);
  return true;
}

namespace {

absl::Status CheckOptions(const RoadmapOptions& options) {
  if (options.max_neighbours <= 0 || options.max_neighbours > RoadmapOptions::kMaxNeighbours ||
      !(options.connection_factor > 0.0) || !std::isfinite(options.connection_factor) ||
      !(options.connection_radius >= 0.0) || !std::isfinite(options.connection_radius)) {
    return absl::InvalidArgumentError(
        absl::StrCat("roadmap: max_neighbours must be in 1..", RoadmapOptions::kMaxNeighbours,
                     ", connection_factor > 0 and connection_radius >= 0, both finite"));
  }
  return absl::OkStatus();
}

// `build()`'s roadmap, with what building it needs at its peak charged to `memory` first and
// what the roadmap does not keep released after.
template <typename BuildFn>
absl::StatusOr<Roadmap> Charged(common::MemoryBudget* memory, int dof,
                                const RoadmapOptions& options, long nodes, BuildFn build) {
  if (memory == nullptr) return build();
  const double build_bytes = Roadmap::EstimateBuildBytes(dof, options);
  TASKSEQ_RETURN_IF_ERROR(
      memory->Charge(build_bytes, absl::StrCat("the roadmap (", nodes, " nodes)")));
  absl::StatusOr<Roadmap> built = build();
  memory->Release(build_bytes - (built.ok() ? static_cast<double>(built->memory_bytes()) : 0.0));
  return built;
}

absl::Status Stopped(const common::Termination& stop) {
  return stop.Check() == common::StopReason::kCancelled
             ? absl::CancelledError("roadmap: cancelled")
             : absl::DeadlineExceededError("roadmap: the deadline passed");
}

}  // namespace

absl::StatusOr<Roadmap> Roadmap::Build(const kinematics::JointSpace& space,
                                       const collision::ConfigurationChecker& checker,
                                       const RoadmapOptions& options,
                                       const common::Termination& stop,
                                       const common::ProgressSink& progress,
                                       common::MemoryBudget* memory) {
  TASKSEQ_RETURN_IF_ERROR(CheckOptions(options));
  return Charged(memory, space.dof(), options, options.sampling.target_count,
                 [&] { return SampleAndConnect(space, checker, options, stop, progress); });
}

absl::StatusOr<Roadmap> Roadmap::FromFreeNodes(const kinematics::JointSpace& space,
                                               std::vector<Eigen::VectorXd> nodes,
                                               const RoadmapOptions& options,
                                               const common::Termination& stop,
                                               const common::ProgressSink& progress,
                                               common::MemoryBudget* memory) {
  TASKSEQ_RETURN_IF_ERROR(CheckOptions(options));
  for (Eigen::VectorXd& q : nodes) {
    if (q.size() != space.dof()) {
      return absl::InvalidArgumentError("roadmap: a node has the wrong number of joints");
    }
    space.NormalizeInPlace(q);
  }
  RoadmapOptions sized = options;
  sized.sampling.target_count = static_cast<int>(nodes.size());
  return Charged(memory, space.dof(), sized, static_cast<long>(nodes.size()),
                 [&] { return ConnectNodes(space, std::move(nodes), options, stop, progress); });
}

absl::StatusOr<Roadmap> Roadmap::SampleAndConnect(const kinematics::JointSpace& space,
                                                  const collision::ConfigurationChecker& checker,
                                                  const RoadmapOptions& options,
                                                  const common::Termination& stop,
                                                  const common::ProgressSink& progress) {
  common::Report(progress, {"roadmap", 0.0, 1.0, std::numeric_limits<double>::infinity(),
                            "sampling the free joint space"});
  auto samples = SamplePoissonDisk(space, checker, options.sampling, stop);
  if (!samples.ok()) return samples.status();
  if (stop.ShouldStop()) return Stopped(stop);
  return ConnectNodes(space, std::move(samples->qs), options, stop, progress);
}

absl::StatusOr<Roadmap> Roadmap::ConnectNodes(const kinematics::JointSpace& space,
                                              std::vector<Eigen::VectorXd> nodes,
                                              const RoadmapOptions& options,
                                              const common::Termination& stop,
                                              const common::ProgressSink& progress) {
  if (nodes.empty()) {
    return absl::FailedPreconditionError(
        "roadmap: no collision-free configuration found inside the joint limits");
  }
  Roadmap roadmap(space);
  roadmap.nodes_ = std::move(nodes);
  // Mean spacing of n well-spread points in a box of volume V: (V / n)^(1/d).
  double volume = 1.0;
  const Eigen::VectorXd extent = space.upper() - space.lower();
  for (int d = 0; d < space.dof(); ++d) volume *= std::max(extent[d], 1e-9);
  const double spacing =
      std::pow(volume / roadmap.num_nodes(), 1.0 / static_cast<double>(space.dof()));
  roadmap.connection_radius_ = options.connection_radius > 0.0
                                   ? options.connection_radius
                                   : options.connection_factor * spacing;
  common::Report(progress, {"roadmap", 0.5, 1.0, std::numeric_limits<double>::infinity(),
                            absl::StrCat(roadmap.num_nodes(), " nodes; connecting")});
  roadmap.BuildIndex();
  if (!roadmap.Connect(options.max_neighbours, stop)) return Stopped(stop);
  common::Report(progress,
                 {"roadmap", 1.0, 1.0, std::numeric_limits<double>::infinity(),
                  absl::StrCat(roadmap.num_nodes(), " nodes, ", roadmap.num_edges(), " edges")});
  return roadmap;
}

bool Roadmap::EnsureValid(int edge, int a, int b, const collision::MotionChecker& motion) const {
  const auto s = static_cast<EdgeState>(edge_state_[edge].load(std::memory_order_relaxed));
  if (s != EdgeState::kUnknown) return s == EdgeState::kValid;
  // Both end nodes are free by construction: only the interior needs checking.
  const bool valid = motion.IsInteriorFree(nodes_[a], nodes_[b]);
  edge_state_[edge].store(static_cast<uint8_t>(valid ? EdgeState::kValid : EdgeState::kInvalid),
                          std::memory_order_relaxed);
  return valid;
}

int Roadmap::CountEdges(EdgeState s) const {
  int count = 0;
  for (size_t e = 0; e < edge_state_.size(); ++e) count += state(static_cast<int>(e)) == s;
  return count;
}

double Roadmap::EstimateBuildBytes(int dof, const RoadmapOptions& options) {
  // Per node: the configuration (heap-allocated vector), its copy in the k-d tree, and its
  // neighbour entries twice over, once while connecting (pairs in growing vectors, both
  // directions) and once in the final lists (column, length, edge id, verdict).
  const double entries = 2.0 * (std::max(0.0, static_cast<double>(options.max_neighbours)) + 1.0);
  const double node = sizeof(Eigen::VectorXd) + 16.0 + 2.0 * dof * sizeof(double) + 32.0;
  const double connecting = 24.0 + 1.5 * entries * sizeof(std::pair<int, double>);
  const double lists = sizeof(size_t) + entries * (sizeof(int) + sizeof(double) + sizeof(int) + 1);
  return static_cast<double>(std::max(0, options.sampling.target_count)) *
         (node + connecting + lists);
}

size_t Roadmap::memory_bytes() const {
  return nodes_.size() * (sizeof(Eigen::VectorXd) + space_.dof() * sizeof(double)) +
         static_cast<size_t>(node_matrix_.size()) * sizeof(double) +
         row_start_.capacity() * sizeof(size_t) + col_.capacity() * sizeof(int) +
         length_.capacity() * sizeof(double) + edge_id_.capacity() * sizeof(int) +
         edge_state_.size();
}

std::string Roadmap::Serialize() const {
  std::string out(kMagic, 4);
  Put(out, kVersion);
  Put(out, Fingerprint(space_));
  Put(out, static_cast<uint32_t>(space_.dof()));
  Put(out, static_cast<uint64_t>(nodes_.size()));
  Put(out, connection_radius_);
  for (const auto& q : nodes_)
    out.append(reinterpret_cast<const char*>(q.data()), q.size() * sizeof(double));
  Put(out, static_cast<uint64_t>(col_.size()));
  for (size_t r : row_start_) Put(out, static_cast<uint64_t>(r));
  for (size_t k = 0; k < col_.size(); ++k) {
    Put(out, col_[k]);
    Put(out, length_[k]);
    Put(out, edge_id_[k]);
  }
  Put(out, static_cast<uint64_t>(edge_state_.size()));
  for (size_t e = 0; e < edge_state_.size(); ++e) Put(out, edge_state_[e].load());
  Put(out, Fnv1a(out.data(), out.size()));
  return out;
}

absl::StatusOr<Roadmap> Roadmap::Deserialize(const std::string& bytes,
                                             const kinematics::JointSpace& space) {
  const auto corrupt = [](const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat("roadmap bytes: ", why));
  };
  if (bytes.size() < 4 + sizeof(uint64_t) || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    return corrupt("not a taskseq roadmap (bad magic)");
  }
  uint64_t stored_sum = 0;
  std::memcpy(&stored_sum, bytes.data() + bytes.size() - sizeof(uint64_t), sizeof(uint64_t));
  if (Fnv1a(bytes.data(), bytes.size() - sizeof(uint64_t)) != stored_sum) {
    return corrupt("checksum mismatch (truncated or corrupt)");
  }
  Reader in(bytes);
  char magic[4];
  uint32_t version = 0;
  uint64_t fingerprint = 0;
  uint32_t dof = 0;
  uint64_t n = 0;
  Roadmap roadmap(space);
  for (char& c : magic) in.Get(c);
  if (!in.Get(version) || version != kVersion) return corrupt("unsupported version");
  if (!in.Get(fingerprint) || fingerprint != Fingerprint(space)) {
    return corrupt("built for other joint limits");
  }
  if (!in.Get(dof) || static_cast<int>(dof) != space.dof()) return corrupt("dof mismatch");
  const size_t payload = bytes.size() - sizeof(uint64_t);
  if (!in.Get(n) || n > payload / (dof * sizeof(double) + 1)) return corrupt("bad node count");
  if (!in.Get(roadmap.connection_radius_)) return corrupt("truncated");
  if (!(roadmap.connection_radius_ >= 0.0) || !std::isfinite(roadmap.connection_radius_)) {
    return corrupt("bad connection radius");
  }
  roadmap.nodes_.resize(n, Eigen::VectorXd(dof));
  for (auto& q : roadmap.nodes_) {
    for (uint32_t d = 0; d < dof; ++d) {
      if (!in.Get(q[d])) return corrupt("truncated nodes");
    }
    // Contains is false for NaN too.
    if (!space.Contains(q)) return corrupt("a node outside the joint limits");
  }
  uint64_t entries = 0;
  if (!in.Get(entries) || entries > payload) return corrupt("bad neighbour count");
  roadmap.row_start_.resize(n + 1);
  uint64_t previous = 0;
  for (auto& r : roadmap.row_start_) {
    uint64_t v = 0;
    if (!in.Get(v) || v > entries || v < previous) return corrupt("bad neighbour lists");
    r = v;
    previous = v;
  }
  if (roadmap.row_start_.front() != 0 || roadmap.row_start_.back() != entries) {
    return corrupt("bad neighbour lists");
  }
  roadmap.col_.resize(entries);
  roadmap.length_.resize(entries);
  roadmap.edge_id_.resize(entries);
  for (size_t k = 0; k < entries; ++k) {
    if (!in.Get(roadmap.col_[k]) || !in.Get(roadmap.length_[k]) || !in.Get(roadmap.edge_id_[k])) {
      return corrupt("truncated edges");
    }
    if (roadmap.col_[k] < 0 || static_cast<uint64_t>(roadmap.col_[k]) >= n) {
      return corrupt("edge names an unknown node");
    }
  }
  // Each length is what the nodes give: a crafted file cannot make a detour look short.
  for (uint64_t row = 0; row < n; ++row) {
    for (auto k = roadmap.row_start_[row]; k < roadmap.row_start_[row + 1]; ++k) {
      const double length = space.Distance(roadmap.nodes_[row], roadmap.nodes_[roadmap.col_[k]]);
      if (!(std::abs(roadmap.length_[k] - length) <= 1e-9 * (1.0 + length))) {
        return corrupt("an edge length that its nodes do not give");
      }
    }
  }
  uint64_t edges = 0;
  if (!in.Get(edges) || edges > entries) return corrupt("bad edge count");
  for (int id : roadmap.edge_id_) {
    if (id < 0 || static_cast<uint64_t>(id) >= edges) return corrupt("bad edge id");
  }
  roadmap.edge_state_.Reset(edges);
  for (size_t e = 0; e < edges; ++e) {
    uint8_t s = 0;
    if (!in.Get(s) || s > 2) return corrupt("bad edge state");
    roadmap.edge_state_[e].store(s);
  }
  if (in.pos() != payload) return corrupt("trailing bytes");
  roadmap.BuildIndex();
  return roadmap;
}

}  // namespace taskseq::roadmap

#include "core/collision/convex_hull.h"

#include <cstdio>
#include <memory>

#include <Eigen/Geometry>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace taskseq::collision {

namespace {

// Relative growth of the hull about its centre: a conservative bound must hold every vertex,
// and qhull's facets may cut one by a rounding error.
constexpr double kGrowth = 1e-7;

// qhull writes its complaints to a stream; a hull that fails is reported as none instead.
struct NullStream {
  NullStream() : file(std::fopen("/dev/null", "w")) {}
  ~NullStream() {
    if (file != nullptr) std::fclose(file);
  }
  NullStream(const NullStream&) = delete;
  NullStream& operator=(const NullStream&) = delete;
  FILE* file;
};

}  // namespace

std::optional<ConvexHull> HullOf(const TriangleMesh& mesh) {
  if (mesh.vertices.size() < 4) return std::nullopt;
  std::vector<double> coordinates;
  coordinates.reserve(3 * mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) return std::nullopt;
    coordinates.insert(coordinates.end(), {v.x(), v.y(), v.z()});
  }
  const NullStream sink;
  if (sink.file == nullptr) return std::nullopt;
  qhT state;
  qhT* qh = &state;
  qh_zero(qh, sink.file);
  // "Qt": triangulated facets. No joggle: the hull's vertices are the mesh's own.
  char flags[] = "qhull Qt";
  const int code = qh_new_qhull(qh, 3, static_cast<int>(mesh.vertices.size()), coordinates.data(),
                                False, flags, nullptr, sink.file);
  std::optional<ConvexHull> hull;
  if (code == 0) {
    hull.emplace();
    std::vector<int> index_of(mesh.vertices.size(), -1);
    facetT* facet = nullptr;
    FORALLfacets {
      std::array<int, 3> triangle{};
      int k = 0;
      vertexT* vertex = nullptr;
      vertexT** vertexp = nullptr;
      FOREACHvertex_(facet->vertices) {
        if (k == 3) break;
        const int id = qh_pointid(qh, vertex->point);
        if (index_of[id] < 0) {
          index_of[id] = static_cast<int>(hull->vertices.size());
          hull->vertices.push_back(mesh.vertices[id]);
        }
        triangle[k++] = index_of[id];
      }
      if (k != 3) continue;
      const Eigen::Vector3d normal(facet->normal[0], facet->normal[1], facet->normal[2]);
      const Eigen::Vector3d& a = hull->vertices[triangle[0]];
      const Eigen::Vector3d& b = hull->vertices[triangle[1]];
      const Eigen::Vector3d& c = hull->vertices[triangle[2]];
      if ((b - a).cross(c - a).dot(normal) < 0.0) std::swap(triangle[1], triangle[2]);
      hull->triangles.push_back(triangle);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int short_memory = 0;
  int long_memory = 0;
  qh_memfreeshort(qh, &short_memory, &long_memory);
  if (!hull || hull->triangles.size() < 4) return std::nullopt;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : hull->vertices) centre += v;
  centre /= static_cast<double>(hull->vertices.size());
  for (Eigen::Vector3d& v : hull->vertices) v = centre + (1.0 + kGrowth) * (v - centre);
  return hull;
}

}  // namespace taskseq::collision

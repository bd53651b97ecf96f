#include "client/svg_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/drawing_text.h"
#include "core/kinematics/torus_copies.h"
#include "server/job.h"

namespace taskseq::client {

namespace {

// Maps a [lo, hi]^2 box onto a square panel at (x0, y0) of size `size` (y up).
struct Panel {
  double x0, y0, size, lo, hi;
  double X(double x) const { return x0 + (x - lo) / (hi - lo) * size; }
  double Y(double y) const { return y0 + size - (y - lo) / (hi - lo) * size; }
  double L(double l) const { return l / (hi - lo) * size; }
};

std::string Line(const Panel& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 const char* style) {
  return absl::StrFormat("<line x1='%.2f' y1='%.2f' x2='%.2f' y2='%.2f' %s/>\n", p.X(a.x()),
                         p.Y(a.y()), p.X(b.x()), p.Y(b.y()), style);
}

// The parts of a result a plot draws. Joint vectors whose size is not the robot's are left
// out, so a malformed result draws what it can.
sequencing::SequencingResult FromProto(const v1::SolveResult& r, int dof) {
  sequencing::SequencingResult out;
  out.cost = r.cost();
  for (const auto& s : r.stops()) {
    if (s.q().values_size() == dof) out.stops.push_back({s.task_id(), -1, ToVector(s.q())});
  }
  for (const auto& leg : r.legs()) {
    sequencing::Leg l;
    l.from = leg.from();
    l.to = leg.to();
    l.cost = leg.cost();
    for (const auto& q : leg.path()) {
      if (q.values_size() == dof) l.path.push_back(ToVector(q));
    }
    out.legs.push_back(std::move(l));
  }
  for (const auto& u : r.unreachable()) out.unreachable.push_back({u.task_id(), u.reason()});
  return out;
}

// The document's start: its size, and a title line that says what was solved.
std::string Header(const server::LoadedJob& job, const sequencing::SequencingResult& result,
                   int width, int height) {
  const auto reached = std::count_if(result.stops.begin(), result.stops.end(),
                                     [](const auto& stop) { return stop.task_id != "home"; });
  return absl::StrFormat(
      "<svg xmlns='http://www.w3.org/2000/svg' width='%d' height='%d' font-family='sans-serif' "
      "font-size='14'>\n<rect width='%d' height='%d' fill='white'/>\n"
      "<text x='40' y='30' font-size='18'>%s: %s, cost %.3f rad, %d tasks reached, %zu "
      "unreachable</text>\n",
      width, height, width, height, XmlEscaped(job.name),
      job.options.method == sequencing::Method::kRoboTsp ? "RoboTSP" : "taskseq", result.cost,
      reached, result.unreachable.size());
}

std::string Dot(const Panel& p, const Eigen::Vector2d& c, double r, const char* style) {
  return absl::StrFormat("<circle cx='%.2f' cy='%.2f' r='%.1f' %s/>\n", p.X(c.x()), p.Y(c.y()), r,
                         style);
}

std::string PlanarSvg(const server::LoadedJob& job, const sequencing::SequencingResult& result) {
  const auto& cell = *job.planar;
  const double reach = cell.arm().reach() * 1.1;
  const Panel task{40, 60, 520, -reach, reach};
  const kinematics::JointSpace& space = cell.joint_space();
  const double q_lo = space.lower().minCoeff();
  const double q_hi = space.upper().maxCoeff();
  const Panel joint{620, 60, 520, q_lo, q_hi};
  std::string svg = Header(job, result, 1180, 640);
  svg +=
      "<text x='40' y='52'>task space [m]</text><text x='620' y='52'>joint space [rad] "
      "(C-space obstacles grey)</text>\n";
  for (const Panel* p : {&task, &joint}) {
    svg += absl::StrFormat(
        "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='none' "
        "stroke='black'/>\n",
        p->x0, p->y0, p->size, p->size);
  }
  // Task space, clipped to its panel: obstacles, tasks, the arm at each stop, the tool path.
  svg += absl::StrFormat(
      "<clipPath id='task'><rect x='%.1f' y='%.1f' width='%.1f' height='%.1f'/>"
      "</clipPath>\n<g clip-path='url(#task)'>\n",
      task.x0, task.y0, task.size, task.size);
  for (const auto& b : cell.boxes()) {
    svg += absl::StrFormat("<rect x='%.2f' y='%.2f' width='%.2f' height='%.2f' fill='#999'/>\n",
                           task.X(b.min.x()), task.Y(b.max.y()), task.L(b.max.x() - b.min.x()),
                           task.L(b.max.y() - b.min.y()));
  }
  std::set<std::string> unreachable;
  for (const auto& u : result.unreachable) unreachable.insert(u.task_id);
  for (const auto& leg : result.legs) {
    for (size_t k = 1; k < leg.path.size(); ++k) {
      svg += Line(task, cell.arm().CalcToolPose(leg.path[k - 1]).p_BT,
                  cell.arm().CalcToolPose(leg.path[k]).p_BT, "stroke='#2a7' stroke-width='1.5'");
    }
  }
  for (const auto& stop : result.stops) {
    const auto points = cell.arm().CalcJointPositions(stop.q);
    for (size_t k = 1; k < points.size(); ++k) {
      svg += Line(task, points[k - 1], points[k], "stroke='#36c' stroke-opacity='0.35'");
    }
  }
  for (const auto& t : job.problem.tasks) {
    const Eigen::Vector2d p = t.X_WK.translation().head<2>();
    svg += Dot(task, p, 4, unreachable.count(t.id) ? "fill='#d22'" : "fill='#2a2'");
    svg += absl::StrFormat("<text x='%.1f' y='%.1f' font-size='10'>%s</text>\n", task.X(p.x()) + 5,
                           task.Y(p.y()) - 4, XmlEscaped(t.id));
  }
  svg += "</g>\n";
  // Joint space: C-space obstacles (rasterised), every copy of every IK solution, the tour.
  const int cells = 160;
  const double step = (q_hi - q_lo) / cells;
  Eigen::VectorXd q(2);
  for (int i = 0; i < cells; ++i) {
    int run_start = -1;
    for (int k = 0; k <= cells; ++k) {
      bool blocked = false;
      if (k < cells) {
        q << q_lo + (i + 0.5) * step, q_lo + (k + 0.5) * step;
        blocked = !cell.checker().IsFree(q);
      }
      if (blocked && run_start < 0) run_start = k;
      if (!blocked && run_start >= 0) {
        svg += absl::StrFormat("<rect x='%.2f' y='%.2f' width='%.2f' height='%.2f' fill='#ccc'/>\n",
                               joint.X(q_lo + i * step), joint.Y(q_lo + k * step),
                               joint.L(step) + 0.3, joint.L((k - run_start) * step) + 0.3);
        run_start = -1;
      }
    }
  }
  for (const auto& t : job.problem.tasks) {
    for (const auto& sol : cell.SolveIk(t).solutions) {
      for (const auto& copy : kinematics::TorusCopies(space, sol)) {
        svg += Dot(joint, copy, 2.5, unreachable.count(t.id) ? "fill='#d22'" : "fill='#36c'");
      }
    }
  }
  for (const auto& leg : result.legs) {
    for (size_t k = 1; k < leg.path.size(); ++k) {
      svg += Line(joint, leg.path[k - 1], leg.path[k], "stroke='#2a7' stroke-width='2'");
    }
  }
  for (const auto& stop : result.stops) svg += Dot(joint, stop.q, 4, "fill='none' stroke='black'");
  svg += "</svg>\n";
  return svg;
}

// A view of the world projected onto two of its axes (0 x, 1 y, 2 z), scaled alike, in a
// square panel at (x0, y0) of size `size`, centred on `center` with half-width `half` [m].
struct View {
  const char* title;
  int u, v;
  double x0, y0, size;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double half = 1.0;
  Eigen::Vector2d Project(const Eigen::Vector3d& p) const { return {p[u], p[v]}; }
  double X(const Eigen::Vector3d& p) const {
    return x0 + size / 2 + (p[u] - center.x()) / half * size / 2;
  }
  double Y(const Eigen::Vector3d& p) const {
    return y0 + size / 2 - (p[v] - center.y()) / half * size / 2;
  }
};

// Points whose projections outline a shape posed at X_WG in any axis view: its corners, its
// vertices, or its round parts sampled.
std::vector<Eigen::Vector3d> OutlinePoints(const collision::Shape& shape,
                                           const Eigen::Isometry3d& X_WG) {
  std::vector<Eigen::Vector3d> points_G;
  constexpr int kSamples = 48;
  const auto ring = [&](double r, double z) {
    for (int k = 0; k < kSamples; ++k) {
      const double a = 2 * std::numbers::pi * k / kSamples;
      points_G.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  };
  const auto ball = [&](double r, double z) {
    for (int k = 0; k < kSamples; ++k) {
      const double a = 2 * std::numbers::pi * k / kSamples;
      const double c = r * std::cos(a);
      const double s = r * std::sin(a);
      points_G.emplace_back(c, s, z);
      points_G.emplace_back(c, 0, z + s);
      points_G.emplace_back(0, c, z + s);
    }
  };
  switch (shape.kind) {
    case collision::ShapeKind::kBox:
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d corner((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
        points_G.emplace_back(0.5 * corner.cwiseProduct(shape.box_size));
      }
      break;
    case collision::ShapeKind::kSphere:
      ball(shape.radius, 0);
      break;
    case collision::ShapeKind::kCylinder:
      ring(shape.radius, -shape.length / 2);
      ring(shape.radius, shape.length / 2);
      break;
    case collision::ShapeKind::kCapsule:
      ball(shape.radius, -shape.length / 2);
      ball(shape.radius, shape.length / 2);
      break;
    case collision::ShapeKind::kMesh:
      points_G = shape.mesh->vertices;
      break;
  }
  std::vector<Eigen::Vector3d> points_W;
  points_W.reserve(points_G.size());
  for (const Eigen::Vector3d& p : points_G) points_W.push_back(X_WG * p);
  return points_W;
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

std::string Polygon(const View& view, const std::vector<Eigen::Vector2d>& outline) {
  std::string points;
  for (const Eigen::Vector2d& p : outline) {
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    p_W[view.u] = p.x();
    p_W[view.v] = p.y();
    absl::StrAppendFormat(&points, "%.2f,%.2f ", view.X(p_W), view.Y(p_W));
  }
  return absl::StrFormat("<polygon points='%s' fill='#ccd3da' fill-opacity='0.6' stroke='#667'/>\n",
                         points);
}

std::string Segment(const View& view, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const char* style) {
  return absl::StrFormat("<line x1='%.2f' y1='%.2f' x2='%.2f' y2='%.2f' %s/>\n", view.X(a),
                         view.Y(a), view.X(b), view.Y(b), style);
}

// Robots in 3-D: the tool path in a top view (x, y) and a side view (x, z), with the
// obstacles' outlines, the tasks, and the arm's joints at each stop.
std::string RobotSvg(const server::LoadedJob& job, const sequencing::SequencingResult& result) {
  const collision::FclWorld& world = *job.world;
  std::set<std::string> unreachable;
  for (const auto& u : result.unreachable) unreachable.insert(u.task_id);
  // The tool path, leg by leg, in the world.
  std::vector<std::vector<Eigen::Vector3d>> paths;
  for (const auto& leg : result.legs) {
    paths.emplace_back();
    for (const Eigen::VectorXd& q : leg.path) {
      paths.back().push_back(job.cell->CalcToolPose(q).translation());
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> arms;  // joint origins, base to tool, per stop
  std::vector<Eigen::Isometry3d> X_WL;
  for (const auto& stop : result.stops) {
    world.chain().CalcLinkPoses(stop.q, world.X_WB(), X_WL);
    arms.emplace_back();
    for (const Eigen::Isometry3d& X : X_WL) arms.back().push_back(X.translation());
    arms.back().push_back(job.cell->CalcToolPose(stop.q).translation());
  }
  // The views frame the robot's work: base, tasks and path (obstacles beyond are clipped).
  Eigen::AlignedBox3d work(world.X_WB().translation());
  for (const auto& t : job.problem.tasks) work.extend(t.X_WK.translation());
  for (const auto& path : paths) {
    for (const Eigen::Vector3d& p : path) work.extend(p);
  }
  for (const auto& arm : arms) {
    for (const Eigen::Vector3d& p : arm) work.extend(p);
  }
  std::array<View, 2> views = {View{"top view (x right, y up) [m]", 0, 1, 40, 70, 540},
                               View{"side view (x right, z up) [m]", 0, 2, 620, 70, 540}};
  for (View& view : views) {
    view.center = view.Project(work.center());
    view.half = 0.7 * std::max(0.2, view.Project(work.sizes()).maxCoeff());
  }

  std::vector<std::vector<Eigen::Vector3d>> outlines;  // per obstacle, for both views
  for (const collision::Obstacle& o : world.obstacles()) {
    outlines.push_back(OutlinePoints(o.shape, o.X_WG));
  }

  std::string svg = Header(job, result, 1200, 650);
  for (size_t i = 0; i < views.size(); ++i) {
    const View& view = views[i];
    svg += absl::StrFormat(
        "<text x='%.1f' y='%.1f'>%s</text>\n<clipPath id='view%zu'><rect x='%.1f' y='%.1f' "
        "width='%.1f' height='%.1f'/></clipPath>\n<g clip-path='url(#view%zu)'>\n",
        view.x0, view.y0 - 8, view.title, i, view.x0, view.y0, view.size, view.size, i);
    for (const auto& outline : outlines) {
      std::vector<Eigen::Vector2d> projected;
      for (const Eigen::Vector3d& p : outline) projected.push_back(view.Project(p));
      svg += Polygon(view, ConvexHull(std::move(projected)));
    }
    for (const auto& arm : arms) {
      for (size_t k = 1; k < arm.size(); ++k) {
        svg += Segment(view, arm[k - 1], arm[k], "stroke='#36c' stroke-opacity='0.15'");
      }
    }
    for (const auto& path : paths) {
      for (size_t k = 1; k < path.size(); ++k) {
        svg += Segment(view, path[k - 1], path[k], "stroke='#2a7' stroke-width='1.5'");
      }
    }
    for (const auto& t : job.problem.tasks) {
      const Eigen::Vector3d& p = t.X_WK.translation();
      svg += absl::StrFormat("<circle cx='%.2f' cy='%.2f' r='3.5' fill='%s'/>\n", view.X(p),
                             view.Y(p), unreachable.count(t.id) ? "#d22" : "#2a2");
    }
    const Eigen::Vector3d base = world.X_WB().translation();
    svg +=
        absl::StrFormat("<path d='M%.2f %.2fh12M%.2f %.2fv12' stroke='black' stroke-width='2'/>\n",
                        view.X(base) - 6, view.Y(base), view.X(base), view.Y(base) - 6);
    svg += absl::StrFormat(
        "</g>\n<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='none' stroke='black'/>\n",
        view.x0, view.y0, view.size, view.size);
    // A scale bar: 0.1 m.
    const double bar = 0.1 / view.half * view.size / 2;
    svg += absl::StrFormat(
        "<path d='M%.1f %.1fh%.2f' stroke='black' stroke-width='2'/><text x='%.1f' y='%.1f' "
        "font-size='11'>0.1 m</text>\n",
        view.x0 + 10, view.y0 + view.size - 12, bar, view.x0 + 16 + bar, view.y0 + view.size - 8);
  }
  svg +=
      "<text x='40' y='640' font-size='12'>obstacles grey, tool path green, tasks green (reached) "
      "and red (unreachable), the arm's joints at each stop blue, the base a black cross</text>\n";
  svg += "</svg>\n";
  return svg;
}

}  // namespace

absl::StatusOr<std::string> PlotSvg(const server::LoadedJob& job, const v1::SolveResult& result) {
  const sequencing::SequencingResult tour = FromProto(result, job.cell->joint_space().dof());
  if (job.planar != nullptr) return PlanarSvg(job, tour);
  if (job.world == nullptr) {
    return absl::InternalError("plot: the job's cell has no collision world to draw");
  }
  return RobotSvg(job, tour);
}

}  // namespace taskseq::client

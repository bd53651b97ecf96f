#include "client/svg_plot.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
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

Eigen::VectorXd ToVector(const v1::JointVector& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.values().data(), v.values_size());
}

// The parts of a result a plot draws.
sequencing::SequencingResult FromProto(const v1::SolveResult& r) {
  sequencing::SequencingResult out;
  out.cost = r.cost();
  for (const auto& s : r.stops()) out.stops.push_back({s.task_id(), -1, ToVector(s.q())});
  for (const auto& leg : r.legs()) {
    sequencing::Leg l;
    l.from = leg.from();
    l.to = leg.to();
    l.cost = leg.cost();
    for (const auto& q : leg.path()) l.path.push_back(ToVector(q));
    out.legs.push_back(std::move(l));
  }
  for (const auto& u : r.unreachable()) out.unreachable.push_back({u.task_id(), u.reason()});
  return out;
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
  std::string svg = absl::StrFormat(
      "<svg xmlns='http://www.w3.org/2000/svg' width='1180' height='640' font-family='sans-serif' "
      "font-size='14'>\n<rect width='1180' height='640' fill='white'/>\n"
      "<text x='40' y='30' font-size='18'>%s: %s, cost %.3f rad, %zu tasks reached, %zu "
      "unreachable</text>\n",
      job.name, job.options.method == sequencing::Method::kRoboTsp ? "RoboTSP" : "taskseq",
      result.cost, result.stops.size() - (job.problem.q_home ? 1 : 0), result.unreachable.size());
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
                           task.Y(p.y()) - 4, t.id);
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

}  // namespace

bool CanPlot(const v1::SolveJob& job) { return job.robot().has_planar(); }

absl::StatusOr<std::string> PlotSvg(const v1::SolveJob& job, const std::filesystem::path& job_dir,
                                    const v1::SolveResult& result) {
  // Refused before the job is loaded: a robot's meshes are not read only to be dropped.
  if (!CanPlot(job)) return absl::InvalidArgumentError("plots draw planar robots only");
  TASKSEQ_ASSIGN_OR_RETURN(const server::LoadedJob loaded, server::LoadJob(job, job_dir));
  if (loaded.planar == nullptr)
    return absl::InternalError("plot: the planar job has no planar cell");
  return PlanarSvg(loaded, FromProto(result));
}

}  // namespace taskseq::client

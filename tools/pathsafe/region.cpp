// `pathsafe region`: the regions to be avoided around the robot (Fig. 3 of the paper) on a
// grid, at one or more speed scales. A grid point p is `exact_unsafe` when a point obstacle
// at p violates eq. (2) at some s of some link, i.e. p lies in the union of the balls
//   B(s) = { x : ‖x − m(s)‖ < R(s) },  m = r_s + t_b v_s / 2,  R = t_b ‖v_s‖ / 2   (eq. 2; conventions.md)
// with v = scale · J q̇_nom, and `rows_unsafe` when the paper's sufficient rows (eqs. 8–9)
// flag it. The rows are sufficient, so exact_unsafe implies rows_unsafe. A link with a capsule
// radius sees the point as a sphere of that radius (link_obstacles.hpp).

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/geometry.hpp"
#include "pathsafe/io.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/link_obstacles.hpp"

namespace pathsafe::cli {

namespace {

// The default grid is coarsened (only when --step is not given) to stay below this many
// points, so that `pathsafe region SCENARIO` is quick for any robot.
constexpr long kDefaultMaxPoints = 200000;
// No grid larger than this, whatever the options (about 1 GB of CSV per scale).
constexpr long kMaxPoints = 20000000;
// Rounding slack when counting grid points between two bounds [in steps].
constexpr double kGridSlack = 1e-9;

struct Extent {
  double lo[3];
  double hi[3];
};

struct Grid {
  Extent extent;
  double step;
  long n[3];
  long count() const { return n[0] * n[1] * n[2]; }
};

long points_along(double lo, double hi, double step) { return static_cast<long>(std::floor((hi - lo) / step + kGridSlack)) + 1; }

Grid make_grid(const Extent& e, double step) {
  Grid g{e, step, {0, 0, 0}};
  for (int k = 0; k < 3; ++k) g.n[k] = points_along(e.lo[k], e.hi[k], step);
  return g;
}

Extent parse_extent(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size() && item.find_first_not_of(' ', used) != std::string::npos) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw UsageError("--extent: '" + item + "' is not a number (expected auto or x0,x1,y0,y1,z0,z1 in m)");
    }
  }
  if (v.size() != 6) throw UsageError("--extent: expected auto or six numbers x0,x1,y0,y1,z0,z1 [m] (got '" + text + "')");
  Extent e{};
  for (int k = 0; k < 3; ++k) {
    e.lo[k] = v[2 * k];
    e.hi[k] = v[2 * k + 1];
    if (!std::isfinite(e.lo[k]) || !std::isfinite(e.hi[k]) || e.lo[k] > e.hi[k]) {
      throw UsageError("--extent: each axis needs finite bounds with lower ≤ upper (got '" + text + "')");
    }
  }
  return e;
}

/// Bounding box of the chain points, ± padding, aligned to multiples of the step.
Extent auto_extent(const Kinematics& kin, double padding, double step) {
  Extent e{};
  for (int k = 0; k < 3; ++k) {
    double lo = kin.point[0][k], hi = kin.point[0][k];
    for (int p = 1; p < kin.point_count(); ++p) {
      lo = std::min(lo, kin.point[p][k]);
      hi = std::max(hi, kin.point[p][k]);
    }
    e.lo[k] = step * std::floor((lo - padding) / step);
    e.hi[k] = step * std::ceil((hi + padding) / step);
  }
  return e;
}

/// The exact margin of a point obstacle, min over links of the library's per-link search
/// (exact_criterion_margin on a one-link chain), skipping a link when a lower bound already
/// exceeds the best margin found: μ_i(s) ≥ ‖p − r_s‖ − t_b ‖v_s‖ ≥ d_i − t_b,i max(‖v_a‖, ‖v_b‖),
/// as ‖v_s‖ ≤ max(‖v_a‖, ‖v_b‖) along the link. The result equals exact_criterion_margin over
/// the whole chain; only links that cannot lower it are not searched. Link i sees the point grown
/// by its radius r_i, which lowers the bound by r_i.
class PointMargin {
 public:
  PointMargin(const Robot& robot, const Kinematics& kin, const BrakingTimes& tb) : robot_(robot), kin_(kin), tb_(tb) {
    one_link_.dof = 1;
    one_link_.has_tool = false;
  }

  double operator()(const PointVelocities& v, const Obstacle& point) {
    const int links = kin_.link_count();
    order_.clear();
    for (int i = 1; i <= links; ++i) {
      const double d =
          closest_point_on_segment(kin_.point[i - 1], kin_.point[i], point.c0).distance - robot_.radius_of_link(i);
      const double reach = tb_.link[i] * std::max(v[i - 1].norm(), v[i].norm());
      order_.push_back({d - reach, i});
    }
    std::sort(order_.begin(), order_.end());
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [bound, i] : order_) {
      if (bound >= best) break;
      one_link_.point[0] = kin_.point[i - 1];
      one_link_.point[1] = kin_.point[i];
      one_v_[0] = v[i - 1];
      one_v_[1] = v[i];
      one_tb_.link[1] = tb_.link[i];
      const Obstacle seen = inflated(point, robot_.radius_of_link(i));
      best = std::min(best, exact_criterion_margin(one_link_, one_v_, one_tb_, &seen, 1).margin);
    }
    return best;
  }

 private:
  const Robot& robot_;
  const Kinematics& kin_;
  const BrakingTimes& tb_;
  Kinematics one_link_;
  PointVelocities one_v_{};
  BrakingTimes one_tb_;
  std::vector<std::pair<double, int>> order_;
};

std::string sidecar_links_path(const std::string& out) {
  const std::string ext = ".csv";
  if (out.size() > ext.size() && out.compare(out.size() - ext.size(), ext.size(), ext) == 0) {
    return out.substr(0, out.size() - ext.size()) + ".links.csv";
  }
  return out + ".links.csv";
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_for_writing(const std::string& path, const char* option) {
  File f(std::fopen(path.c_str(), "w"));
  if (!f) throw UsageError(std::string(option) + ": cannot write '" + path + "': " + std::strerror(errno));
  return f;
}

}  // namespace

CLI::App* add_region_command(CLI::App& app, RegionOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "region", "Grid of points around the robot marked safe/unsafe for a point obstacle (Fig. 3 of the paper).");
  cmd->add_option("SCENARIO", o.scenario, "scenario file (JSON); its own obstacles are not used")->required();
  cmd->add_option("--out", o.out, "grid CSV file (default: stdout)");
  cmd->add_option("--links", o.links, "chain-point CSV file (default with --out: FILE.links.csv beside it)");
  cmd->add_option("--step", o.step, "grid spacing [m]")->capture_default_str();
  cmd->add_option("--extent", o.extent, "auto, or x0,x1,y0,y1,z0,z1 [m] in the base frame")->capture_default_str();
  cmd->add_option("--padding", o.padding, "auto extent: bounding box of the chain points ± this [m]")
      ->capture_default_str();
  cmd->add_option("--scales", o.scales, "speed scales δ: q̇ = δ · q̇_nom (comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->footer(
      "Grid CSV (header line first; one line per point per scale; x varies fastest, then y, then z):\n"
      "  x,y,z           grid point [m], base frame\n"
      "  scale           speed scale δ of this line (q̇ = δ q̇_nom of the scenario)\n"
      "  exact_margin_m  min over links and s of ‖p − m(s)‖ − R(s) [m] (eq. 2 as balls, t_b with t_react + t_comm)\n"
      "  exact_unsafe    1 when exact_margin_m < 0: a point obstacle here violates eq. (2)\n"
      "  rows_unsafe     1 when the paper's rows (eqs. 8-9) for a point obstacle here are violated at this scale\n"
      "Links CSV: k,x,y,z = chain point P_k [m] (P_0 base, ..., P_n flange, P_{n+1} TCP with a tool); link i joins\n"
      "P_{i-1} and P_i. Without --out the grid goes to stdout and the links are written only with --links.\n"
      "Default grid: step 0.05 m (coarsened to stay under 200000 points when --step is not given).\n");
  cmd->callback([&o, cmd] { o.step_given = cmd->count("--step") > 0; });
  return cmd;
}

namespace {

void check_options(const RegionOptions& o) {
  if (!(std::isfinite(o.step) && o.step > 0.0)) throw UsageError("--step: must be a finite number > 0");
  if (!(std::isfinite(o.padding) && o.padding >= 0.0)) throw UsageError("--padding: must be a finite number ≥ 0");
  if (o.scales.empty()) throw UsageError("--scales: at least one scale is required");
  for (double s : o.scales)
    if (!(std::isfinite(s) && s >= 0.0)) throw UsageError("--scales: every scale must be a finite number ≥ 0");
}

// Every grid point against every scale: the CSV rows, and the unsafe counts per scale.
void write_grid(const Robot& robot, const Kinematics& kin, const BrakingTimes& tb, const Grid& grid, double step,
                const std::vector<double>& scales, const std::vector<PointVelocities>& v, std::FILE* out,
                std::vector<long>& exact_unsafe, std::vector<long>& rows_unsafe) {
  const size_t n_scales = scales.size();
  ConstraintSet rows(rows_needed(kin.link_count(), 1, CapsuleRule::Nearest));
  PointMargin point_margin(robot, kin, tb);
  std::vector<Obstacle> seen(static_cast<size_t>(kin.link_count()));  // the point as each link sees it
  std::fputs("x,y,z,scale,exact_margin_m,exact_unsafe,rows_unsafe\n", out);
  char line[160];
  for (long iz = 0; iz < grid.n[2]; ++iz) {
    for (long iy = 0; iy < grid.n[1]; ++iy) {
      for (long ix = 0; ix < grid.n[0]; ++ix) {
        const Vector3 p(grid.extent.lo[0] + ix * step, grid.extent.lo[1] + iy * step, grid.extent.lo[2] + iz * step);
        const Obstacle obstacle = Obstacle::point(p);
        // f and g do not depend on the speed
        assemble_rows(kin, tb, link_obstacles(robot, &obstacle, 1, seen.data()), CapsuleRule::Nearest, rows);
        for (size_t s = 0; s < n_scales; ++s) {
          const double margin = point_margin(v[s], obstacle);
          const bool exact_violated = margin < 0.0;  // ExactMargin::holds() is margin ≥ 0
          bool rows_violated = false;
          for (const ConstraintRow& row : rows) rows_violated = rows_violated || row.lhs(v[s]) > row.f;
          exact_unsafe[s] += exact_violated;
          rows_unsafe[s] += rows_violated;
          // The margin keeps its sign in print (%.9g), so exact_unsafe == (margin < 0) on reading.
          const int len = std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6g,%.9g,%d,%d\n", p.x(), p.y(), p.z(),
                                        scales[s], margin, exact_violated ? 1 : 0, rows_violated ? 1 : 0);
          std::fwrite(line, 1, static_cast<size_t>(len), out);
        }
      }
    }
  }
}

// The chain's points (k, x, y, z) for plots.
void write_links(const std::string& links_path, const Kinematics& kin) {
  File links = open_for_writing(links_path, "--links");
  std::fputs("k,x,y,z\n", links.get());
  for (int k = 0; k < kin.point_count(); ++k) {
    std::fprintf(links.get(), "%d,%.6f,%.6f,%.6f\n", k, kin.point[k].x(), kin.point[k].y(), kin.point[k].z());
  }
  if (std::fflush(links.get()) != 0 || std::ferror(links.get())) throw UsageError("--links: write failed");
}

}  // namespace

int run_region(const RegionOptions& o) {
  check_options(o);
  const Scenario sc = load_scenario(o.scenario);
  Kinematics kin;
  forward_kinematics(sc.robot, sc.q, kin);
  const BrakingTimes tb = braking_times(sc.robot, sc.t_react, sc.t_comm);
  PointVelocities v_nom;
  point_velocities(kin, sc.qdot, v_nom);

  const bool auto_ext = o.extent == "auto";
  double step = o.step;
  Grid grid = make_grid(auto_ext ? auto_extent(kin, o.padding, step) : parse_extent(o.extent), step);
  while (auto_ext && !o.step_given && grid.count() > kDefaultMaxPoints) {
    step *= 1.25;
    grid = make_grid(auto_extent(kin, o.padding, step), step);
  }
  if (grid.count() > kMaxPoints) {
    throw UsageError("grid of " + std::to_string(grid.count()) + " points is too large (limit " +
                     std::to_string(kMaxPoints) + "); use a larger --step or a smaller --extent");
  }

  const size_t n_scales = o.scales.size();
  std::vector<PointVelocities> v(n_scales);
  for (size_t s = 0; s < n_scales; ++s)
    for (int p = 0; p < kin.point_count(); ++p) v[s][p] = o.scales[s] * v_nom[p];

  File out_file;
  std::FILE* out = stdout;
  if (!o.out.empty()) {
    out_file = open_for_writing(o.out, "--out");
    out = out_file.get();
  }
  std::vector<long> exact_unsafe(n_scales, 0), rows_unsafe(n_scales, 0);
  write_grid(sc.robot, kin, tb, grid, step, o.scales, v, out, exact_unsafe, rows_unsafe);
  if (std::fflush(out) != 0 || std::ferror(out)) throw UsageError("--out: write failed");

  const std::string links_path = !o.links.empty() ? o.links : (o.out.empty() ? "" : sidecar_links_path(o.out));
  if (!links_path.empty()) write_links(links_path, kin);
  if (!o.out.empty()) {  // stdout is free: a summary
    std::printf("region of %s (robot %s)\n", o.scenario.c_str(), sc.robot.name.c_str());
    std::printf("grid      %ld x %ld x %ld = %ld points, step %.4g m, x [%.3f, %.3f] y [%.3f, %.3f] z [%.3f, %.3f] m\n",
                grid.n[0], grid.n[1], grid.n[2], grid.count(), step, grid.extent.lo[0], grid.extent.hi[0],
                grid.extent.lo[1], grid.extent.hi[1], grid.extent.lo[2], grid.extent.hi[2]);
    for (size_t s = 0; s < n_scales; ++s) {
      std::printf("scale %-6g unsafe points: exact %ld, rows %ld\n", o.scales[s], exact_unsafe[s], rows_unsafe[s]);
    }
    std::printf("wrote     %s%s%s\n", o.out.c_str(), links_path.empty() ? "" : ", ", links_path.c_str());
  }
  return kExitOk;
}

}  // namespace pathsafe::cli

// thrustlut generate LAYOUT.yaml: the table of a layout, as HDF5 and generated headers (issue 2).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "thrustlut/codegen.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

struct GenerateOptions {
  std::string layout;
  std::string output;
  std::string cpp;
  std::string c_header;
  std::string solver = "ipopt";
  std::string saturation;  // empty: the layout's
  std::string grid_kind;   // empty: the layout's
  std::string name;        // empty: the layout's
  int grid_points = 0;
  int face_points = 0;
  int jobs = 0;
  bool allow_infeasible = false;
  bool no_continuation = false;
  bool quiet = false;
};

// Progress on stderr: a bar when it is a terminal, a plain line every few seconds otherwise.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1) {}
  void operator()(long done, long total) {
    if (quiet_) return;
    const double t = std::chrono::duration<double>(Clock::now() - start_).count();
    const bool last = done == total;
    if (!tty_ && !last && t - last_print_ < 5.0) return;
    if (tty_ && !last && t - last_print_ < 0.2) return;
    last_print_ = t;
    const double rate = t > 0 ? done / t : 0.0;
    const double eta = rate > 0 ? (total - done) / rate : 0.0;
    std::ostringstream s;
    s << std::fixed << std::setprecision(0);
    if (tty_) {
      const int width = 30;
      const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
      s << "\r[" << std::string(static_cast<size_t>(filled), '#') << std::string(static_cast<size_t>(width - filled), '.')
        << "] " << done << "/" << total << " nodes  " << rate << "/s  ETA " << eta << " s  ";
      if (last) s << "\n";
    } else {
      s << "generate: " << done << "/" << total << " nodes, " << rate << " nodes/s, ETA " << eta << " s\n";
    }
    std::cerr << s.str() << std::flush;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  bool tty_;
  Clock::time_point start_ = Clock::now();
  double last_print_ = 0.0;
};

std::string AxisText(const GridAxis& a) {
  std::ostringstream s;
  s << a.points << " on [" << a.min << ", " << a.max << "]";
  return s.str();
}

void RunGenerate(const GenerateOptions& o) {
  Layout layout = LoadLayout(o.layout);
  // --name decides the C++ namespace and C prefix; a layout name spelling the same identifier
  // ("quad-azimuth" for quad_azimuth) is kept as it is.
  if (!o.name.empty() && CppIdentifier(o.name) != CppIdentifier(layout.name)) {
    layout.name = o.name;
    ValidateLayout(layout);
  }
  if (o.grid_points > 0) {
    layout.grid.X.points = layout.grid.Y.points = layout.grid.N.points = o.grid_points;
    ValidateLayout(layout);
  }
  if (!o.grid_kind.empty()) {
    layout.grid.kind = o.grid_kind == "shells" ? GridKind::kShells : GridKind::kBox;
    ValidateLayout(layout);
  }
  if (o.face_points > 0) {
    if (layout.grid.kind != GridKind::kShells) throw InputError("--face-points applies to grid kind shells only");
    layout.grid.face_points = o.face_points;
  }
  if (!o.saturation.empty()) {
    layout.saturation = o.saturation == "yaw-first" ? SaturationPolicy::kYawFirst : SaturationPolicy::kDirection;
  }
  const std::string output = o.output.empty() ? layout.name + ".h5" : o.output;
  RequireWritableFolder(output, "-o");
  if (!o.cpp.empty()) RequireWritableFolder(o.cpp, "--cpp");
  if (!o.c_header.empty()) RequireWritableFolder(o.c_header, "--c-header");

  BuildOptions options;
  options.solver = ParseSolverKind(o.solver);
  options.continuation = !o.no_continuation;
  options.jobs = o.jobs;
  options.allow_infeasible = o.allow_infeasible;
  auto progress = std::make_shared<Progress>(o.quiet);
  options.progress = [progress](long done, long total) { (*progress)(done, total); };
  BuildStats stats;
  const Table table = BuildTable(layout, options, &stats);

  // Text first, so that nothing is written unless everything can be.
  const std::string cpp = o.cpp.empty() ? "" : GenerateCppHeader(table);
  const std::string c_header = o.c_header.empty() ? "" : GenerateCHeader(table);
  WriteTable(table, output);
  if (!o.cpp.empty()) WriteFileAtomically(o.cpp, cpp);
  if (!o.c_header.empty()) WriteFileAtomically(o.c_header, c_header);

  // Even with --quiet: an extreme amplification usually means a wrong unit in the layout.
  const Amplification amp = ThrustAmplification(table);
  if (amp.max() > kAmplificationWarning) {
    std::cerr << "thrustlut generate: warning: " << layout.source << ": a thruster gives up to " << std::setprecision(3)
              << amp.max() << "x the demanded force (max |T_i| / |tau|_L: " << amp.ToText(table.layout)
              << "; above " << kAmplificationWarning
              << " no sound layout goes): is a max_swing_deg or mount_angle_deg given in radians?\n";
  }
  if (o.quiet) return;
  std::ostringstream s;
  s << "thrustlut generate: " << layout.name << " (" << table.thrusters() << " thrusters, from " << layout.source
    << ")\n";
  const Grid& grid = table.layout.grid;  // with automatic axes resolved to the attainable box
  if (table.is_shells()) {
    s << "  grid              shells: 6 faces x " << table.face_axis.size() << " x " << table.face_axis.size() << " ("
      << (grid.equiangular ? "equiangular" : "uniform") << ") x " << table.shells.size() << " shell"
      << (table.shells.size() == 1 ? " (homogeneous: every magnitude)" : "s up to cube norm ") ;
    if (table.shells.size() > 1) s << table.shells.back();
    s << ", S = (" << table.scale_axes[0] << ", " << table.scale_axes[1] << ", " << table.scale_axes[2] << ")";
  } else {
    s << "  grid              X " << AxisText(grid.X) << ", Y " << AxisText(grid.Y) << ", N " << AxisText(grid.N);
  }
  const GridAxis* given[3] = {&layout.grid.X, &layout.grid.Y, &layout.grid.N};
  bool automatic = false;
  for (const GridAxis* a : given) automatic = automatic || a->automatic;
  s << (automatic ? "\n                    (axes without min/max span the attainable set's bounding box)" : "") << "\n";
  if (table.layout.limited()) {
    s << "  thrust limits     polygon of " << table.layout.polygon_chords << " chords per turn (capacity loss <= "
      << std::setprecision(3) << 100.0 * (1.0 - std::cos(3.14159265358979323846 / table.layout.polygon_chords))
      << " %), saturation policy " << ToString(table.layout.saturation) << "\n";
    s << "  saturated         " << stats.saturated << " nodes beyond the attainable set\n";
  }
  s << "  nodes             " << stats.nodes << " (continuation " << stats.by_continuation << ", " << o.solver << " "
    << stats.by_solver << ", exact fallback " << stats.by_fallback;
  if (stats.by_boundary > 0) s << ", saturation boundary " << stats.by_boundary;
  s << ")\n";
  s << "  infeasible        " << stats.infeasible << "\n";
  s << std::setprecision(3);
  s << "  amplification     " << amp.ToText(table.layout) << " (max |T_i| / |tau|_L, L = " << amp.reference_length
    << " m)\n";
  s << "  worst violation   " << stats.worst_violation << " N (max over stored nodes of (G T~ - h)_i)\n";
  s << "  worst KKT resid.  " << stats.worst_kkt_residual << "\n";
  s << "  wall time         " << std::fixed << std::setprecision(2) << stats.wall_seconds << " s (" << stats.jobs
    << (stats.jobs == 1 ? " job" : " jobs") << ")\n";
  s << "  layout sha256     " << table.layout_sha256 << "\n";
  s << "  wrote             " << output;
  if (!o.cpp.empty()) s << ", " << o.cpp;
  if (!o.c_header.empty()) s << ", " << o.c_header;
  s << "\n";
  std::cout << s.str();
}

}  // namespace

void AddGenerateCommand(CLI::App& app, Status* /*status*/) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand("generate", "Solve the allocation QP at every grid node of a layout and write the table");
  sub->add_option("layout", o->layout, "Layout file (YAML, see docs/formats.md)")->required();
  sub->add_option("-o,--output", o->output, "HDF5 table to write (default: <name>.h5 in the current folder)");
  sub->add_option("--name", o->name,
                  "Table name, overriding the layout's unless that spells the same identifier: the C++ "
                  "namespace thrustlut::tables::<name> and C prefix (thrustlut_add_table passes its target name)");
  sub->add_option("--cpp", o->cpp, "Also write the table as a C++17 header");
  sub->add_option("--c-header", o->c_header, "Also write the table as a C99 header for the C API");
  sub->add_option("--solver", o->solver, "Solver for nodes continuation cannot certify")
      ->check(CLI::IsMember({"ipopt", "nlopt"}))
      ->capture_default_str();
  sub->add_option("--grid-points", o->grid_points, "Points per axis, overriding the layout's grid")
      ->check(CLI::Range(2, 1025));
  sub->add_option("--grid-kind", o->grid_kind,
                  "Grid kind, overriding the layout's: box (points per axis) or shells (face_points x "
                  "face_points directions per cube face, shells levels; docs/allocation.md#shell-tables)")
      ->check(CLI::IsMember({"box", "shells"}));
  sub->add_option("--face-points", o->face_points, "Shells: points per face coordinate, overriding the layout's")
      ->check(CLI::Range(2, 257));
  sub->add_option("--saturation", o->saturation, "Saturation policy, overriding the layout's (limited layouts)")
      ->check(CLI::IsMember({"direction", "yaw-first"}));
  sub->add_option("--jobs", o->jobs, "Worker processes (default: number of cores)")->check(CLI::Range(1, 256));
  sub->add_flag("--allow-infeasible", o->allow_infeasible,
                "Store infeasible nodes (status 1, least-violation c) instead of failing");
  sub->add_flag("--no-continuation", o->no_continuation, "Send every node through the solver");
  sub->add_flag("-q,--quiet", o->quiet, "No progress and no summary");
  sub->callback([o] { RunGenerate(*o); });
}

}  // namespace thrustlut::cli

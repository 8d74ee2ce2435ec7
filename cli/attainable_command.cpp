// `thrustlut attainable`: the attainable set of a table's layout, as boundary points of slices
// (docs/allocation.md#saturation). Each point is found by the same exactly decided bisection the
// generator uses for saturated nodes, so it is what the layout can give with the inscribed polygons.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

struct AttainableOptions {
  std::string table;
  TableLoadFlags load;  // --max-table-bytes, --untrusted
  std::string output;
  std::vector<double> n_slices = {0.0, 0.5};  // as fractions of the box's largest |N|
  int directions = 180;
};

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

void RunAttainable(const AttainableOptions& o) {
  const Table table = LoadTable(o.table, TableLoadOptions(o.load));
  if (!table.layout.all_limited()) {
    throw InputError(o.table + ": layout '" + table.layout.name +
                     "' has a thruster without max_thrust: its attainable set is unbounded");
  }
  if (o.directions < 8 || o.directions > 100000) {
    throw InputError("--directions = " + std::to_string(o.directions) + ": must be in [8, 100000]");
  }
  for (double f : o.n_slices) {
    if (!(std::fabs(f) <= 1.0)) throw InputError("--n-slices = " + Num(f) + ": each must be in [-1, 1]");
  }
  if (!o.output.empty()) RequireWritableFolder(o.output, "-o");
  const AllocationModel model(table.layout, table.P, table.V2);
  const Eigen::Vector3d lo = model.AttainableMin(), hi = model.AttainableMax();
  const double span[3] = {std::fmax(-lo(0), hi(0)), std::fmax(-lo(1), hi(1)), std::fmax(-lo(2), hi(2))};
  std::ostringstream csv;
  csv << "slice,value,angle,X,Y,N\n";
  // N = const slices in the X-Y plane: yaw-first keeps N and shrinks (X, Y) to the boundary.
  for (double f : o.n_slices) {
    const double n = f * span[2];
    for (int k = 0; k < o.directions; ++k) {
      const double a = 2.0 * M_PI * k / o.directions;
      const Eigen::Vector3d far(4.0 * span[0] * std::cos(a), 4.0 * span[1] * std::sin(a), n);
      const SaturationResult s = Saturate(model, far, SaturationPolicy::kYawFirst);
      if (s.target(2) != n) continue;  // this N is not attainable with X = Y = 0
      csv << "N," << Num(n) << "," << Num(a) << "," << Num(s.target(0)) << "," << Num(s.target(1)) << ","
          << Num(s.target(2)) << "\n";
    }
  }
  // The X-N slice at Y = 0: the direction policy along rays of that plane.
  for (int k = 0; k < o.directions; ++k) {
    const double a = 2.0 * M_PI * k / o.directions;
    const Eigen::Vector3d far(4.0 * span[0] * std::cos(a), 0.0, 4.0 * span[2] * std::sin(a));
    const SaturationResult s = Saturate(model, far, SaturationPolicy::kDirection);
    csv << "Y,0," << Num(a) << "," << Num(s.target(0)) << "," << Num(s.target(1)) << "," << Num(s.target(2)) << "\n";
  }
  // The table's grid box, for the plot.
  csv << "box,0,0," << Num(table.axis_x.front()) << "," << Num(table.axis_y.front()) << ","
      << Num(table.axis_n.front()) << "\n";
  csv << "box,1,0," << Num(table.axis_x.back()) << "," << Num(table.axis_y.back()) << "," << Num(table.axis_n.back())
      << "\n";
  if (o.output.empty()) {
    std::cout << csv.str();
  } else {
    WriteFileAtomically(o.output, csv.str());
  }
}

}  // namespace

void AddAttainableCommand(CLI::App& app, Status* /*status*/) {
  auto o = std::make_shared<AttainableOptions>();
  CLI::App* sub = app.add_subcommand(
      "attainable", "Boundary of the attainable set of a limited table's layout, as slices (CSV)");
  sub->add_option("table", o->table, "HDF5 table file of a layout whose every thruster has max_thrust")->required();
  AddTableLoadOptions(sub, &o->load);
  sub->add_option("-o,--output", o->output, "CSV file (slice,value,angle,X,Y,N); default: stdout");
  sub->add_option("--n-slices", o->n_slices, "N = const slices, as fractions of the largest attainable |N|")
      ->capture_default_str();
  sub->add_option("--directions", o->directions, "boundary points per slice")->capture_default_str();
  sub->callback([o] { RunAttainable(*o); });
}

}  // namespace thrustlut::cli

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
#include "thrustlut/attainability.hpp"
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
  std::string configuration;  // failure sets: the group failed ("" or "intact": none)
};

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

void CheckOptions(const AttainableOptions& o) {
  if (o.directions < 8 || o.directions > 100000) {
    throw InputError("--directions = " + std::to_string(o.directions) + ": must be in [8, 100000]");
  }
  for (double f : o.n_slices) {
    if (!(std::fabs(f) <= 1.0)) throw InputError("--n-slices = " + Num(f) + ": each must be in [-1, 1]");
  }
  if (!o.output.empty()) RequireWritableFolder(o.output, "-o");
}

void RequireLimited(const AttainableOptions& o, const Layout& layout) {
  if (!layout.all_limited()) {
    throw InputError(o.table + ": layout '" + layout.name +
                     "' has a thruster without max_thrust: its attainable set is unbounded");
  }
}

void Emit(const AttainableOptions& o, const std::string& csv) {
  if (o.output.empty()) {
    std::cout << csv;
  } else {
    WriteFileAtomically(o.output, csv);
  }
}

// A combination set or a failure set (docs/capability.md#attainability): the same slices, each
// boundary point decided by the exact attainability LP over the layout's pieces (and without a
// failure set's failed group): along a ray the boundary is tau / u(tau), u the utilisation; an
// N = const slice bisects the (X, Y) scale to 1e-12 of it.
void RunAttainableOfSet(const AttainableOptions& o, const LoadOptions& load, int version) {
  Layout layout;
  std::vector<int> failed;
  std::vector<double> box;  // the grid box of the set's first table (or the configuration's), if it has one
  auto take_box = [&box](const Table& t) {
    if (!t.axis_x.empty() && !t.axis_y.empty() && !t.axis_n.empty()) {
      box = {t.axis_x.front(), t.axis_y.front(), t.axis_n.front(), t.axis_x.back(), t.axis_y.back(), t.axis_n.back()};
    }
  };
  if (version == kTableSetFormatVersion) {
    if (!o.configuration.empty()) throw InputError("--configuration: " + o.table + " is a combination set, not a failure set");
    const TableSet set = LoadTableSet(o.table, load);
    layout = set.layout;
    take_box(set.tables.front());
  } else {
    const FailureSet set = LoadFailureSet(o.table, load);
    layout = set.layout;
    const int k = FindConfiguration(set, o.configuration, o.table);
    failed = set.configurations[static_cast<size_t>(k)].failed;
    const FailureConfiguration& c = set.configurations[static_cast<size_t>(k)];
    if (c.authority) take_box(set.pieced() ? c.set.tables.front() : c.table);
  }
  RequireLimited(o, layout);
  AttainabilityLp lp(layout, failed);
  // The extent along each axis, both ways (0 where the remaining thrusters give none).
  double span[3];
  for (int a = 0; a < 3; ++a) {
    span[a] = 0.0;
    for (const double sign : {1.0, -1.0}) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(a) = sign;
      const double u = lp.Utilisation(e);
      if (std::isfinite(u) && u > 0.0) span[a] = std::fmax(span[a], 1.0 / u);
    }
  }
  std::ostringstream csv;
  csv << "slice,value,angle,X,Y,N\n";
  for (double f : o.n_slices) {
    const double n = f * span[2];
    if (!lp.Attainable(Eigen::Vector3d(0.0, 0.0, n))) continue;  // this N is not attainable with X = Y = 0
    for (int k = 0; k < o.directions; ++k) {
      const double a = 2.0 * M_PI * k / o.directions;
      const Eigen::Vector3d d(span[0] * std::cos(a), span[1] * std::sin(a), 0.0);
      double lo = 0.0, hi = 4.0;  // the scale of d: attainable at lo, not at hi
      while (hi - lo > 1e-12 * hi) {
        const double mid = 0.5 * (lo + hi);
        (lp.Attainable(mid * d + Eigen::Vector3d(0.0, 0.0, n)) ? lo : hi) = mid;
      }
      const Eigen::Vector3d p = lo * d + Eigen::Vector3d(0.0, 0.0, n);
      csv << "N," << Num(n) << "," << Num(a) << "," << Num(p(0)) << "," << Num(p(1)) << "," << Num(p(2)) << "\n";
    }
  }
  for (int k = 0; k < o.directions; ++k) {
    const double a = 2.0 * M_PI * k / o.directions;
    const Eigen::Vector3d d(span[0] * std::cos(a), 0.0, span[2] * std::sin(a));
    const double u = lp.Utilisation(d);
    const Eigen::Vector3d p = std::isfinite(u) && u > 0.0 ? Eigen::Vector3d(d / u) : Eigen::Vector3d::Zero();
    csv << "Y,0," << Num(a) << "," << Num(p(0)) << "," << Num(p(1)) << "," << Num(p(2)) << "\n";
  }
  if (!box.empty()) {
    csv << "box,0,0," << Num(box[0]) << "," << Num(box[1]) << "," << Num(box[2]) << "\n";
    csv << "box,1,0," << Num(box[3]) << "," << Num(box[4]) << "," << Num(box[5]) << "\n";
  }
  Emit(o, csv.str());
}

void RunAttainable(const AttainableOptions& o) {
  CheckOptions(o);
  const LoadOptions load = TableLoadOptions(o.load);
  int version = 0;
  try {
    version = TableFileVersion(o.table, load);
  } catch (const InputError&) {
    // Not a thrustlut file: LoadTable below says so.
  }
  if (version == kTableSetFormatVersion || version == kFailureSetFormatVersion ||
      version == kCombinationFailureSetFormatVersion) {
    RunAttainableOfSet(o, load, version);
    return;
  }
  if (!o.configuration.empty()) throw InputError("--configuration: " + o.table + " is a table, not a failure set");
  const Table table = LoadTable(o.table, load);
  RequireLimited(o, table.layout);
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
  Emit(o, csv.str());
}

}  // namespace

void AddAttainableCommand(CLI::App& app, Status* /*status*/) {
  auto o = std::make_shared<AttainableOptions>();
  CLI::App* sub = app.add_subcommand(
      "attainable", "Boundary of the attainable set of a limited table's layout, as slices (CSV)");
  sub->add_option("table", o->table,
                  "HDF5 table, combination set or failure set of a layout whose every thruster has max_thrust")
      ->required();
  AddTableLoadOptions(sub, &o->load);
  sub->add_option("-o,--output", o->output, "CSV file (slice,value,angle,X,Y,N); default: stdout");
  sub->add_option("--n-slices", o->n_slices, "N = const slices, as fractions of the largest attainable |N|")
      ->capture_default_str();
  sub->add_option("--directions", o->directions, "boundary points per slice")->capture_default_str();
  sub->add_option("--configuration", o->configuration,
                  "A failure set's configuration: the attainable set with that redundancy group failed (default intact)");
  sub->callback([o] { RunAttainable(*o); });
}

}  // namespace thrustlut::cli

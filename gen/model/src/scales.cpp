#include "thrustlut/scales.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace thrustlut {

Scales ScalesOf(const Grid& grid, const AllocationModel& model) {
  Scales s;
  for (int a = 0; a < 3; ++a) s.force(a) = grid.Scale(a);
  double limit = 0.0;
  for (int i = 0; i < model.thrusters(); ++i) {
    if (model.limited_thruster(i)) limit = std::max(limit, model.max_thrust(i));
  }
  if (limit > 0.0) {
    s.thrust = limit;
    return s;
  }
  double largest = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d tau((corner & 1) ? grid.X.max : grid.X.min, (corner & 2) ? grid.Y.max : grid.Y.min,
                              (corner & 4) ? grid.N.max : grid.N.min);
    largest = std::max(largest, (model.P() * tau).lpNorm<Eigen::Infinity>());
  }
  s.thrust = largest > 0.0 ? largest : 1.0;
  return s;
}

Scales ScalesOf(const Table& table) {
  Grid grid = table.layout.grid;
  grid.X.min = table.axis_x.front();
  grid.X.max = table.axis_x.back();
  grid.Y.min = table.axis_y.front();
  grid.Y.max = table.axis_y.back();
  grid.N.min = table.axis_n.front();
  grid.N.max = table.axis_n.back();
  return ScalesOf(grid, AllocationModel(table.layout, table.P, table.V2));
}

double NodeThrustScale(const AllocationModel& model, const Eigen::Vector3d& tau) {
  const double demand = (model.P() * tau).lpNorm<Eigen::Infinity>();
  const double offsets = model.e().size() > 0 ? model.e().lpNorm<Eigen::Infinity>() : 0.0;
  return std::max({demand, offsets, std::numeric_limits<double>::min()});
}

}  // namespace thrustlut

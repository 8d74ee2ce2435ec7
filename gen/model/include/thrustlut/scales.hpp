// What "small" means for one table (docs/allocation.md#scales). Every tolerance of the node
// certificates, of `thrustlut check` and of `check --accuracy` is relative to one of these scales,
// so a layout and the same layout in other units (positions x 100, forces x 1e5) get the same
// verdicts and the same figures to round-off.
#pragma once

#include <Eigen/Dense>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/table.hpp"

namespace thrustlut {

struct Scales {
  /// Per axis, X and Y in force units and N in moment units: the grid's extent max(|min_a|, |max_a|)
  /// (for a limited layout with an automatic box, the attainable set's bounding box).
  Eigen::Vector3d force = Eigen::Vector3d::Ones();
  /// Thrust, in force units: the largest max_thrust of a limited thruster; without limits the largest
  /// component of the minimum-norm allocation P tau over the corners of the grid box.
  double thrust = 1.0;

  /// max_a |d_a| / force_a: a force error (or any force-and-moment vector) in units of the scales.
  double Force(const Eigen::Vector3d& d) const { return d.cwiseQuotient(force).lpNorm<Eigen::Infinity>(); }
  /// The Euclidean length of d in units of the scales, |(d_X / F_X, d_Y / F_Y, d_N / F_N)|: directions and
  /// relative errors of a 3-vector mixing force and moment are measured in these coordinates.
  double Norm(const Eigen::Vector3d& d) const { return d.cwiseQuotient(force).norm(); }
  /// d in units of the scales.
  Eigen::Vector3d Scaled(const Eigen::Vector3d& d) const { return d.cwiseQuotient(force); }
};

/// The scales of a layout's grid (its axes resolved: automatic boxes already set) and model.
Scales ScalesOf(const Grid& grid, const AllocationModel& model);

/// The scales of a stored table: its axes' extent (box nodes, or the box a shell table stores) and
/// its thrust limits, or P tau over the box's corners without limits.
Scales ScalesOf(const Table& table);

/// The thrust scale of one node problem (docs/allocation.md#scales): max(|P tau|_inf, the largest
/// offset |e_r| of a constraint row), never below the smallest normal double. The node certificates'
/// tolerances (qp::Tolerance, power::Tolerance) are relative to it: they are thrust-valued, like the
/// rows of B c <= D tau + e.
double NodeThrustScale(const AllocationModel& model, const Eigen::Vector3d& tau);

}  // namespace thrustlut

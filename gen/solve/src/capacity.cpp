#include "thrustlut/capacity.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <sstream>

#include "thrustlut/layout.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/qp.hpp"

namespace thrustlut {

namespace {

// The outer node's tau exactly as Table::TauAt forms it (rho_K = 1 times c, then S_a p_a).
Eigen::Vector3d OuterTau(const Table& t, const Eigen::Vector3d& p, double c) {
  const double s = t.shells.back() * c;
  return {s * t.scale_axes[0] * p(0), s * t.scale_axes[1] * p(1), s * t.scale_axes[2] * p(2)};
}

bool Attainable(const AllocationModel& model, const Eigen::Vector3d& tau) {
  const qp::Problem p(model, tau);
  return qp::SolveDual(p).outcome == qp::Outcome::kOptimal;
}

}  // namespace

void ComputeCapacities(const AllocationModel& model, Table* t) {
  const int m = static_cast<int>(t->face_axis.size());
  // Every attainable point has cube norm <= top (the attainable set's bounding box in units of S),
  // so the far point at 2 top is beyond capacity in every direction.
  const Eigen::Vector3d lo = model.AttainableMin(), hi = model.AttainableMax();
  double top = 0.0;
  for (int a = 0; a < 3; ++a) top = std::max(top, std::max(-lo(a), hi(a)) / t->scale_axes[a]);
  const double far = 2.0 * top;
  t->capacity.assign(static_cast<size_t>(6) * m * m, 0.0);
  std::map<std::array<double, 3>, double> seen;  // shared edges and corners: solved once
  FactorLp lp(model);  // neighbouring directions: each LP starts from the last one's basis
  for (int f = 0; f < 6; ++f) {
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        const Eigen::Vector3d p = t->FaceDirection(f, i, j);
        const std::array<double, 3> key = {p(0), p(1), p(2)};
        const auto found = seen.find(key);
        double c = 0.0;
        if (found != seen.end()) {
          c = found->second;
        } else {
          const Eigen::Vector3d tau_far(far * t->scale_axes[0] * p(0), far * t->scale_axes[1] * p(1),
                                        far * t->scale_axes[2] * p(2));
          const SaturationResult sat = Saturate(model, tau_far, SaturationPolicy::kDirection, &lp);
          c = sat.scale * far;
          if (!sat.reachable || !(c > 0.0)) {
            std::ostringstream s;
            s.precision(17);
            s << t->layout.source << ": grid.radial capacity-fraction: direction p = (" << p(0) << ", " << p(1) << ", "
              << p(2) << ") (face " << f << ", node " << i << ", " << j
              << ") has no attainable multiple (the sectors cannot produce it); capacity shells need every "
                 "direction: use a box grid, or saturation: {policy: least-squares} (the nearest attainable "
                 "force for every demand, on a box of its own; docs/allocation.md#least-squares-saturation)";
            throw InputError(s.str());
          }
          for (int step = 0; step < 64 && !Attainable(model, OuterTau(*t, p, c)); ++step) c *= 1.0 - kCapacityBackoff;
          seen.emplace(key, c);
        }
        t->capacity[static_cast<size_t>(t->FaceIndex(f, i, j))] = c;
      }
    }
  }
}

}  // namespace thrustlut

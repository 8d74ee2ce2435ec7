// Format version 1 (docs/formats.md): files that stored the null-space coefficients c per node,
// converted on loading to what version 2 stores, so that nothing after the loader knows version 1.
#include <Eigen/Dense>

#include <cstddef>
#include <string>
#include <vector>

#include "table_loader.hpp"

namespace thrustlut::table_io_internal {

void ReadV1NodeArrays(const FileReader& r, const Dims& nodes, const std::string& grid_why, Table* t) {
  const hsize_t n = static_cast<hsize_t>(t->thrusters());
  const hsize_t m = 2 * n - 3;
  const size_t count = static_cast<size_t>(t->nodes());
  Dims cdims = nodes;
  cdims.push_back(m);
  const std::vector<double> c = r.Doubles("/table/c", cdims, grid_why + " and 2n-3 = " + std::to_string(m));
  // Convert to T~ = P tau + V2 c once, here, outside the runtime's hot path. Every c reproduces
  // its tau (A~ V2 = 0), so the target is tau.
  t->T.resize(count * 2 * n);
  t->scale.assign(count, 1.0);
  t->target.resize(count * 3);
  for (size_t node = 0; node < count; ++node) {
    const Eigen::Vector3d tau = t->TauAt(static_cast<long>(node));
    const Eigen::VectorXd thrust =
        t->P * tau + t->V2 * Eigen::VectorXd::Map(c.data() + node * m, static_cast<Eigen::Index>(m));
    for (hsize_t j = 0; j < 2 * n; ++j) t->T[node * 2 * n + j] = thrust(static_cast<Eigen::Index>(j));
    for (int a = 0; a < 3; ++a) t->target[node * 3 + static_cast<size_t>(a)] = tau(a);
  }
}

void ComputeV1Objective(Table* t) {
  const size_t n2 = 2 * static_cast<size_t>(t->thrusters());
  const size_t count = static_cast<size_t>(t->nodes());
  for (size_t node = 0; node < count; ++node) {
    const Eigen::Map<const Eigen::VectorXd> thrust(t->T.data() + node * n2, static_cast<Eigen::Index>(n2));
    t->objective[node] = thrust.squaredNorm();
  }
}

}  // namespace thrustlut::table_io_internal

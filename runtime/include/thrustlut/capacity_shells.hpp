// thrustlut runtime: the lookup of capacity-shell tables (grid kind 3, docs/allocation.md#capacity-shells).
//
// Node (f, i, j, k) holds the optimum at tau = rho_k c_ij S (.) p_ij: direction p_ij on face f, c_ij
// the direction policy's capacity along it (the largest attainable cube norm), rho_k in (0, 1] the
// fraction of it, rho_K = 1 the attainable set's boundary; rho = 0 is the zero allocation.
//
// At tau: the face and its bilinear weights w_q (q the cell's 4 corners) as for every shell table;
// then the *harmonic* blend of the corners' capacities, c = 1 / sum_q (w_q / c_q), and the weights
// v_q = c w_q / c_q (>= 0, sum 1). Since sum_q w_q p_q = p (bilinear weights reproduce the face's
// affine coordinates), sum_q v_q c_q p_q = c p: the blend of one level's nodes produces exactly
// rho_k c S (.) p, a force along tau. With rho = |tau|_c / c:
//   - rho <= 1: linear in rho between the enclosing levels: the force is rho c S (.) p = tau, exact;
//   - rho > 1 (beyond the interpolated boundary): the outer level's blend, c S (.) p = tau / rho:
//     exactly tau's direction, and a convex blend of attainable nodes, so attainable (never beyond
//     capacity; its magnitude c is at most the exact capacity along p). Status saturated.
//   - yaw-first tables, rho > 1 with (0, 0, N) inside: the largest f with (f X, f Y, N) inside the
//     interpolated boundary (bisection on rho, kYawFirstSteps halvings), allocated as inside.
// Every blend is convex (weights >= 0, sum 1; the zero allocation is feasible), so sectors and
// thrust limits hold everywhere.
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <limits>

#include "thrustlut/table_view.hpp"

namespace thrustlut {
namespace capacity_shells {

/// Status codes returned by Forces (the values of AllocStatus).
inline constexpr int kOk = 0;
inline constexpr int kInvalid = 2;
inline constexpr int kSaturated = 4;
/// Halvings of the yaw-first bisection on the (X, Y) factor: the factor is within 2^-60 below the
/// interpolated boundary's.
inline constexpr int kYawFirstSteps = 60;

/// Where tau falls: its face cell, the harmonic weights and rho.
struct Cell {
  long node = 0;     ///< flat node index of corner (i, j) at level 0
  long face_node = 0;  ///< flat index of corner (i, j) in the capacity array
  double v[4] = {};  ///< weights of corners (i, j), (i, j + 1), (i + 1, j), (i + 1, j + 1)
  double rho = 0.0;  ///< |tau|_c / c; 0 for tau = 0
};

/// Locates tau (finite, cube norm s > 0 and finite). Returns false when the blend is not finite.
inline bool Locate(const TableView& view, const double tau[3], Cell* cell) noexcept {
  const TableData& d = view.data();
  double q[3];
  for (int a = 0; a < 3; ++a) q[a] = std::fabs(tau[a]) * view.inv_scale(a);
  const double s = q[0] > q[1] ? (q[0] > q[2] ? q[0] : q[2]) : (q[1] > q[2] ? q[1] : q[2]);
  const int a = q[0] >= q[1] && q[0] >= q[2] ? 0 : (q[1] >= q[2] ? 1 : 2);
  const int face = 2 * a + (tau[a] < 0.0 ? 1 : 0);
  const int b = a == 0 ? 1 : 0;
  const int c = a == 2 ? 1 : 2;
  double u = 0.0;
  double v = 0.0;
  if (s > 1e-300) {  // 1 / s overflows for a subnormal s: divide then (rare), multiply otherwise
    const double inv_s = 1.0 / s;
    u = tau[b] * view.inv_scale(b) * inv_s;
    v = tau[c] * view.inv_scale(c) * inv_s;
  } else if (s > 0.0) {
    u = (tau[b] * view.inv_scale(b)) / s;
    v = (tau[c] * view.inv_scale(c)) / s;
  }
  u = u > 1.0 ? 1.0 : (u < -1.0 ? -1.0 : u);
  v = v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v);
  int i, j;
  double fu, fv;
  view.Locate(0, u, &i, &fu);
  view.Locate(0, v, &j, &fv);
  const long m = d.face_points;
  cell->face_node = (static_cast<long>(face) * m + i) * m + j;
  cell->node = cell->face_node * d.shell_count;
  const double w[4] = {(1.0 - fu) * (1.0 - fv), (1.0 - fu) * fv, fu * (1.0 - fv), fu * fv};
  const long at[4] = {cell->face_node, cell->face_node + 1, cell->face_node + m, cell->face_node + m + 1};
  double inv_c = 0.0;
  double r[4];
  for (int k = 0; k < 4; ++k) {
    r[k] = w[k] / d.capacity[at[k]];
    inv_c += r[k];
  }
  // inv_c >= min_q 1 / c_q > 0 (weights sum to 1), finite (validated capacities in (1e-300, 1e300)).
  const double cap = 1.0 / inv_c;
  for (int k = 0; k < 4; ++k) cell->v[k] = r[k] * cap;
  cell->rho = s * inv_c;
  return std::isfinite(cell->rho);
}

/// t = the blend at rho (rho <= 1: between levels; rho > 1: the outer level).
template <int N>
void Blend(const TableView& view, const Cell& cell, double* t) noexcept {
  constexpr long kM = 2 * N;
  const TableData& d = view.data();
  const int K = d.shell_count;
  const long m = d.face_points;
  int hi = 0;
  double fs = 1.0;
  if (cell.rho >= 1.0) {
    hi = K - 1;
  } else if (d.shells[0] > 0.0 && cell.rho <= d.shells[0]) {
    fs = cell.rho / d.shells[0];
  } else {  // (a stored level rho = 0 is always below: rho >= 0 = shells[0])
    int lo = 0;
    hi = K - 1;  // shells[lo] < rho <= shells[hi]
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      if (d.shells[mid] < cell.rho) lo = mid; else hi = mid;
    }
    fs = (cell.rho - d.shells[lo]) / (d.shells[hi] - d.shells[lo]);
    fs = fs > 1.0 ? 1.0 : (fs < 0.0 ? 0.0 : fs);
  }
  // Below the first level: the zero allocation when rho = 0 is not stored (lower absent).
  const bool lower = hi > 0 && fs < 1.0;
  const double gs = 1.0 - fs;
  const long corner[4] = {0, 1, m, m + 1};
  for (long jj = 0; jj < kM; ++jj) t[jj] = 0.0;
  for (int q = 0; q < 4; ++q) {
    if (cell.v[q] == 0.0) continue;
    const double* up = d.T + (cell.node + corner[q] * K + hi) * kM;
    const double wu = cell.v[q] * fs;
    for (long jj = 0; jj < kM; ++jj) t[jj] += wu * up[jj];
    if (lower) {
      const double* down = up - kM;
      const double wd = cell.v[q] * gs;
      for (long jj = 0; jj < kM; ++jj) t[jj] += wd * down[jj];
    }
  }
}

/// The status Forces returns for tau (finite), without the blend: kOk for tau = 0 or rho <= 1,
/// kSaturated for rho > 1 (the yaw-first policy saturates there too), kInvalid when the cube norm
/// or rho is not finite. *rho receives rho (0 for tau = 0; unset when kInvalid). One face search:
/// what the consequence analysis needs per configuration. Never throws, does not allocate.
inline int Status(const TableView& view, const double tau[3], double* rho) noexcept {
  double s = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double q = std::fabs(tau[a]) * view.inv_scale(a);
    s = q > s ? q : s;
  }
  if (s == 0.0) {
    *rho = 0.0;
    return kOk;
  }
  Cell cell;
  if (!(s <= std::numeric_limits<double>::max()) || !Locate(view, tau, &cell)) return kInvalid;
  *rho = cell.rho;
  return cell.rho <= 1.0 ? kOk : kSaturated;
}

/// The mounting-frame forces for tau (finite). Returns kOk, kSaturated or kInvalid (the codes of
/// AllocStatus). Never throws, does not allocate.
template <int N>
int Forces(const TableView& view, const double tau[3], double* t) noexcept {
  constexpr long kM = 2 * N;
  double s = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double q = std::fabs(tau[a]) * view.inv_scale(a);
    s = q > s ? q : s;
  }
  if (s == 0.0 || !(s <= std::numeric_limits<double>::max())) {
    // Zero, or a finite tau whose cube norm tau_a / S_a overflows double: no direction to look up.
    // At tau = 0 a stored level rho = 0 (a biased objective) holds the same node in every direction.
    const TableData& d = view.data();
    const bool stored = s == 0.0 && d.shells[0] == 0.0;
    for (long j = 0; j < kM; ++j) t[j] = stored ? d.T[j] : 0.0;
    return s == 0.0 ? kOk : kInvalid;
  }
  Cell cell;
  if (!Locate(view, tau, &cell)) {
    for (long j = 0; j < kM; ++j) t[j] = 0.0;
    return kInvalid;
  }
  if (cell.rho <= 1.0) {
    Blend<N>(view, cell, t);
    return kOk;
  }
  if (view.saturation() == Saturation::kYawFirst && (tau[0] != 0.0 || tau[1] != 0.0)) {
    Cell yaw;
    const double alone[3] = {0.0, 0.0, tau[2]};
    const bool n_inside = tau[2] == 0.0 || (Locate(view, alone, &yaw) && yaw.rho <= 1.0);
    if (n_inside) {
      // Largest f in [0, 1] with (f X, f Y, N) inside: lo is always inside, hi outside.
      double lo = 0.0;
      double hi = 1.0;
      for (int step = 0; step < kYawFirstSteps; ++step) {
        const double mid = 0.5 * (lo + hi);
        const double at[3] = {mid * tau[0], mid * tau[1], tau[2]};
        Cell probe;
        if (Locate(view, at, &probe) && probe.rho <= 1.0) lo = mid; else hi = mid;
      }
      const double in[3] = {lo * tau[0], lo * tau[1], tau[2]};
      double sin = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double q = std::fabs(in[a]) * view.inv_scale(a);
        sin = q > sin ? q : sin;
      }
      if (sin == 0.0) {
        for (long j = 0; j < kM; ++j) t[j] = 0.0;
      } else if (Locate(view, in, &yaw)) {
        Blend<N>(view, yaw, t);
      } else {
        for (long j = 0; j < kM; ++j) t[j] = 0.0;
        return kInvalid;
      }
      return kSaturated;
    }
  }
  Blend<N>(view, cell, t);  // rho > 1: the outer level along tau's direction
  return kSaturated;
}

}  // namespace capacity_shells
}  // namespace thrustlut

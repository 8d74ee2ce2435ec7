// Internal to thrustlut_sim: what the paper's DP loop (dp.cpp, dp_allocators.cpp) and the vessel loop
// (vessel_dp.cpp, vessel_allocators.cpp) share.
#pragma once

#include <Eigen/Dense>

#include "thrustlut/allocator.hpp"
#include "thrustlut/node_solver.hpp"

namespace thrustlut::sim::detail {

/// One classical Runge-Kutta step of h on the first m entries of state->v: derivative(x, &dx).
template <typename State, typename Derivative>
void Rk4Step(State* s, int m, double h, const Derivative& derivative) {
  State k1, k2, k3, k4, tmp;
  derivative(*s, &k1);
  for (int j = 0; j < m; ++j) tmp.v[j] = s->v[j] + 0.5 * h * k1.v[j];
  derivative(tmp, &k2);
  for (int j = 0; j < m; ++j) tmp.v[j] = s->v[j] + 0.5 * h * k2.v[j];
  derivative(tmp, &k3);
  for (int j = 0; j < m; ++j) tmp.v[j] = s->v[j] + h * k3.v[j];
  derivative(tmp, &k4);
  for (int j = 0; j < m; ++j) s->v[j] += h / 6.0 * (k1.v[j] + 2.0 * k2.v[j] + 2.0 * k3.v[j] + k4.v[j]);
}

/// A 3x3 row-major array as an Eigen matrix, and back.
inline Eigen::Matrix3d ToEigen(const double m[3][3]) {
  Eigen::Matrix3d e;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e(i, j) = m[i][j];
  return e;
}
inline void FromEigen(const Eigen::Matrix3d& e, double m[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = e(i, j);
}

/// The allocation status of an online node solution.
inline AllocStatus ToAllocStatus(NodeStatus s) {
  switch (s) {
    case NodeStatus::kOptimal: return AllocStatus::kOk;
    case NodeStatus::kSaturated: return AllocStatus::kSaturated;
    case NodeStatus::kInfeasible: break;
  }
  return AllocStatus::kInfeasible;
}

}  // namespace thrustlut::sim::detail

// The box cell that holds a demand, and whether one of its corners is beyond an attainable set:
// what the consequence tests call "a cell at the attainable boundary" (docs/capability.md).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <functional>
#include <vector>

#include "thrustlut/table.hpp"

namespace thrustlut::test {

/// The lower corner's indices of the cell of `t` that holds tau (clamped to the last cell on each
/// axis), and the cell's flat index (that of its lower corner).
inline long CellOf(const Table& t, const double tau[3], int i[3]) {
  const std::vector<double>* axes[3] = {&t.axis_x, &t.axis_y, &t.axis_n};
  for (int ax = 0; ax < 3; ++ax) {
    const std::vector<double>& v = *axes[ax];
    i[ax] = std::clamp(static_cast<int>(std::upper_bound(v.begin(), v.end(), tau[ax]) - v.begin()) - 1, 0,
                       static_cast<int>(v.size()) - 2);
  }
  return t.Index(i[0], i[1], i[2]);
}

/// Whether `beyond` holds at one of the 8 corners of the cell at lower indices i.
inline bool SomeCorner(const Table& t, const int i[3], const std::function<bool(const Eigen::Vector3d&)>& beyond) {
  for (int m = 0; m < 8; ++m) {
    const Eigen::Vector3d corner(t.axis_x[static_cast<size_t>(i[0] + (m & 1))], t.axis_y[static_cast<size_t>(i[1] + ((m >> 1) & 1))],
                                 t.axis_n[static_cast<size_t>(i[2] + ((m >> 2) & 1))]);
    if (beyond(corner)) return true;
  }
  return false;
}

}  // namespace thrustlut::test

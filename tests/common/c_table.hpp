// The C API's table description of a C++ TableData (the same arrays), for tests that compare the
// C API with the C++ runtime.
#pragma once

#include "thrustlut/runtime.h"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/table_view.hpp"

#include <vector>

namespace thrustlut::test {

inline thrustlut_table ToCTable(const TableData& d) {
  thrustlut_table t{};
  t.thrusters = d.thrusters;
  t.size_x = d.size_x;
  t.size_y = d.size_y;
  t.size_n = d.size_n;
  t.axis_x = d.axis_x;
  t.axis_x_length = d.axis_x_length;
  t.axis_y = d.axis_y;
  t.axis_y_length = d.axis_y_length;
  t.axis_n = d.axis_n;
  t.axis_n_length = d.axis_n_length;
  t.T = d.T;
  t.T_length = d.T_length;
  t.status = reinterpret_cast<const signed char*>(d.status);
  t.status_length = d.status_length;
  t.A = d.A;
  t.A_length = d.A_length;
  t.P = d.P;
  t.P_length = d.P_length;
  t.mount_angle = d.mount_angle;
  t.mount_angle_length = d.mount_angle_length;
  t.max_swing = d.max_swing;
  t.max_swing_length = d.max_swing_length;
  t.thrust_coefficient = d.thrust_coefficient;
  t.thrust_coefficient_length = d.thrust_coefficient_length;
  t.max_thrust = d.max_thrust;
  t.max_thrust_length = d.max_thrust_length;
  t.idle_thrust = d.idle_thrust;
  t.idle_thrust_length = d.idle_thrust_length;
  t.saturation = d.saturation;
  t.grid_kind = d.grid_kind;
  t.face_points = d.face_points;
  t.face_axis = d.face_axis;
  t.face_axis_length = d.face_axis_length;
  t.shell_count = d.shell_count;
  t.shells = d.shells;
  t.shells_length = d.shells_length;
  t.scale = d.scale;
  t.scale_length = d.scale_length;
  t.bias_reference = d.bias_reference;
  t.bias_level = d.bias_level;
  t.type = reinterpret_cast<const signed char*>(d.type);
  t.type_length = d.type_length;
  t.max_reverse_thrust = d.max_reverse_thrust;
  t.max_reverse_thrust_length = d.max_reverse_thrust_length;
  t.reverse_efficiency = d.reverse_efficiency;
  t.reverse_efficiency_length = d.reverse_efficiency_length;
  t.capacity = d.capacity;
  t.capacity_length = d.capacity_length;
  return t;
}

/// The C API's description of a combination failure set's runtime arrays (the same arrays): `set`
/// points into `tables` and `sets`, so the object must outlive its use and not be copied.
struct CCombinationFailureSet {
  std::vector<std::vector<thrustlut_table>> tables;
  std::vector<thrustlut_table_set> sets;
  thrustlut_combination_failure_set set{};

  template <typename Runtime>  // FailureSetRuntime (gen/model; kept generic: this header is runtime-only)
  explicit CCombinationFailureSet(const Runtime& rt) : tables(rt.sets.size()), sets(rt.sets.size()) {
    for (size_t k = 0; k < rt.sets.size(); ++k) {
      const auto& d = rt.sets[k];
      for (int j = 0; j < d.count; ++j) tables[k].push_back(ToCTable(d.tables[j]));
      sets[k] = thrustlut_table_set{d.count, tables[k].data(), d.thrusters, d.mount_angle,
                                    reinterpret_cast<const signed char*>(d.combination), d.weight, d.swing_weight};
    }
    set = thrustlut_combination_failure_set{rt.set_data.count, sets.data(), rt.set_data.thrusters,
                                            reinterpret_cast<const signed char*>(rt.set_data.active),
                                            reinterpret_cast<const signed char*>(rt.set_data.authority),
                                            rt.set_data.utilisation, rt.set_data.utilisation_length};
  }
  CCombinationFailureSet(const CCombinationFailureSet&) = delete;
  CCombinationFailureSet& operator=(const CCombinationFailureSet&) = delete;
};

}  // namespace thrustlut::test

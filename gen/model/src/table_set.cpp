#include "thrustlut/table_set.hpp"

namespace thrustlut {

std::unique_ptr<TableSetRuntime> TableSet::Runtime() const {
  auto r = std::make_unique<TableSetRuntime>();
  const int n = thrusters();
  for (const Table& t : tables) r->tables.push_back(t.Data());
  for (const std::vector<int>& c : combinations) {
    for (int p : c) r->combination.push_back(static_cast<std::int8_t>(p));
  }
  for (const Thruster& t : layout.thrusters) {
    r->mount_angle.push_back(t.mount_angle);
    r->weight.push_back(t.weight);
    r->swing_weight.push_back(t.swing_weight);
  }
  TableSetData& d = r->data;
  d.count = static_cast<int>(tables.size());
  d.tables = r->tables.data();
  d.tables_length = r->tables.size();
  d.thrusters = n;
  d.mount_angle = r->mount_angle.data();
  d.mount_angle_length = r->mount_angle.size();
  d.combination = r->combination.data();
  d.combination_length = r->combination.size();
  if (layout.weighted()) {
    d.weight = r->weight.data();
    d.weight_length = r->weight.size();
    d.swing_weight = r->swing_weight.data();
    d.swing_weight_length = r->swing_weight.size();
  }
  return r;
}

}  // namespace thrustlut

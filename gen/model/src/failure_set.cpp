#include "thrustlut/failure_set.hpp"

#include <algorithm>

namespace thrustlut {

int FailureSet::Find(const std::string& name) const {
  for (size_t k = 0; k < configurations.size(); ++k) {
    if (configurations[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

int FailureSet::working(size_t k) const {
  const FailureConfiguration& c = configurations[k];
  return pieced() ? c.set.thrusters() : c.table.thrusters();
}

std::unique_ptr<FailureSetRuntime> FailureSet::Runtime() const {
  auto r = std::make_unique<FailureSetRuntime>();
  const int n = thrusters();
  r->tables.resize(configurations.size());
  r->sets.resize(configurations.size());
  for (size_t k = 0; k < configurations.size(); ++k) {
    const FailureConfiguration& c = configurations[k];
    if (c.authority && !pieced()) r->tables[k] = c.table.Data();
    if (c.authority && pieced()) {
      r->set_runtimes.push_back(c.set.Runtime());
      r->sets[k] = r->set_runtimes.back()->data;
    }
    r->utilisation.insert(r->utilisation.end(), c.utilisation.begin(), c.utilisation.end());
    r->authority.push_back(c.authority ? 1 : 0);
    for (int i = 0; i < n; ++i) {
      r->active.push_back(std::find(c.failed.begin(), c.failed.end(), i) == c.failed.end() ? 1 : 0);
    }
  }
  ConfigurationData& d = r->data;
  d.count = static_cast<int>(configurations.size());
  d.tables = r->tables.data();
  d.tables_length = r->tables.size();
  d.thrusters = n;
  d.active = r->active.data();
  d.active_length = r->active.size();
  d.authority = r->authority.data();
  d.authority_length = r->authority.size();
  d.utilisation = r->utilisation.empty() ? nullptr : r->utilisation.data();
  d.utilisation_length = r->utilisation.size();
  CombinationConfigurationData& e = r->set_data;
  e.count = d.count;
  e.sets = r->sets.data();
  e.sets_length = r->sets.size();
  e.thrusters = n;
  e.active = d.active;
  e.active_length = d.active_length;
  e.authority = d.authority;
  e.authority_length = d.authority_length;
  e.utilisation = d.utilisation;
  e.utilisation_length = d.utilisation_length;
  return r;
}

Layout RemainingLayout(const Layout& layout, const std::vector<int>& failed) {
  Layout rest = layout;
  rest.thrusters.clear();
  rest.redundancy_groups.clear();
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    if (std::find(failed.begin(), failed.end(), static_cast<int>(i)) == failed.end()) {
      rest.thrusters.push_back(layout.thrusters[i]);
    }
  }
  return rest;
}

}  // namespace thrustlut

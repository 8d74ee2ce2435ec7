#include "thrustlut/utilisation_check.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "thrustlut/attainability.hpp"
#include "thrustlut/pieces.hpp"

namespace thrustlut {
namespace {

// One box table whose utilisation is stored at `u` (its nodes' count of values), and the layout
// whose attainable set it is the gauge of.
struct StoredTable {
  const Table* table;
  const double* u;
  Layout layout;
};

std::vector<StoredTable> StoredTables(const FailureSet& set, const FailureConfiguration& c) {
  std::vector<StoredTable> out;
  if (c.utilisation.empty()) return out;
  const Layout rest = RemainingLayout(set.layout, c.failed);
  const double* u = c.utilisation.data();
  if (!set.pieced()) {
    out.push_back({&c.table, u, rest});
    return out;
  }
  for (size_t j = 0; j < c.set.tables.size(); ++j) {
    const Table& t = c.set.tables[j];
    if (t.is_shells()) continue;
    out.push_back({&t, u, CombinationLayout(rest, c.set.combinations[j])});
    u += t.nodes();
  }
  return out;
}

}  // namespace

std::vector<CheckItem> CheckStoredUtilisation(const FailureSet& set, size_t k, long samples, std::uint64_t seed) {
  const FailureConfiguration& c = set.configurations[k];
  const std::vector<StoredTable> tables = StoredTables(set, c);
  if (tables.empty()) return {};
  CheckItem status{"utilisation agrees with node status", true, 0.0, kUtilisationStatusTolerance, ""};
  CheckItem resolved{"utilisation re-solved by the attainability LP", true, 0.0, kUtilisationResolveTolerance, ""};
  long total = 0, checked = 0;
  for (const StoredTable& s : tables) total += s.table->nodes();
  const double keep = samples >= total ? 1.0 : static_cast<double>(samples) / static_cast<double>(total);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> draw(0.0, 1.0);
  for (size_t j = 0; j < tables.size(); ++j) {
    const Table& t = *tables[j].table;
    std::unique_ptr<AttainabilityLp> lp;
    for (long node = 0; node < t.nodes(); ++node) {
      const double u = tables[j].u[node];
      const bool saturated = t.status[static_cast<size_t>(node)] == static_cast<std::int8_t>(NodeStatus::kSaturated);
      // How far u is on the wrong side of 1 for its status (NaN: as far as can be).
      const double wrong = std::isnan(u) ? HUGE_VAL : (saturated ? (1.0 - u) : (u - 1.0));
      if (wrong > status.value) {
        status.value = wrong;
        std::ostringstream d;
        d << "table " << j << " node " << node << ": u = " << u << ", status " << (saturated ? "saturated" : "not saturated");
        status.detail = d.str();
      }
      if (keep < 1.0 && draw(rng) >= keep) continue;
      if (!lp) lp = std::make_unique<AttainabilityLp>(tables[j].layout);
      const double exact = lp->Utilisation(t.TauAt(node));
      double error = 0.0;
      if (std::isinf(exact) || std::isinf(u)) {
        error = exact == u ? 0.0 : HUGE_VAL;
      } else {
        error = std::fabs(u - exact) / std::max(1.0, std::fabs(exact));
      }
      if (std::isnan(error)) error = HUGE_VAL;
      ++checked;
      if (error > resolved.value) {
        resolved.value = error;
        std::ostringstream d;
        d << "table " << j << " node " << node << ": stored " << u << ", LP " << exact;
        resolved.detail = d.str();
      }
    }
  }
  status.pass = status.value <= status.limit;
  resolved.pass = resolved.value <= resolved.limit;
  std::ostringstream n;
  n << checked << " of " << total << " nodes";
  resolved.detail = resolved.detail.empty() ? n.str() : n.str() + "; worst " + resolved.detail;
  std::ostringstream m;
  m << total << " nodes";
  status.detail = status.detail.empty() || status.pass ? m.str() : m.str() + "; worst " + status.detail;
  return {status, resolved};
}

}  // namespace thrustlut

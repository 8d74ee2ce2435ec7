#include "thrustlut/failure_set_builder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "thrustlut/attainability.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/table.hpp"
#include "thrustlut/table_set_builder.hpp"

namespace thrustlut {
namespace {

void Add(const BuildStats& s, BuildStats* total) {
  total->nodes += s.nodes;
  total->infeasible += s.infeasible;
  total->saturated += s.saturated;
  total->by_continuation += s.by_continuation;
  total->by_solver += s.by_solver;
  total->by_fallback += s.by_fallback;
  total->by_boundary += s.by_boundary;
  total->by_exact += s.by_exact;
  total->worst_violation = std::max(total->worst_violation, s.worst_violation);
  total->worst_kkt_residual = std::max(total->worst_kkt_residual, s.worst_kkt_residual);
  total->jobs = s.jobs;
}

// The exact utilisation of each node of a box table (T's order, N fastest), for the consequence
// analysis' convex bound (docs/capability.md#consequence-analysis).
std::vector<double> NodeUtilisation(const Table& table, AttainabilityLp* lp) {
  std::vector<double> u;
  u.reserve(static_cast<size_t>(table.nodes()));
  for (double x : table.axis_x) {
    for (double y : table.axis_y) {
      for (double n : table.axis_n) u.push_back(lp->Utilisation(Eigen::Vector3d(x, y, n)));
    }
  }
  return u;
}

// The remaining thrusters' attainable set holds a neighbourhood of tau = 0 exactly when its cone is
// all of R^3, i.e. when every corner direction (+-1, +-1, +-L) of a box has a finite utilisation
// (the eight rays span every direction by convex combination; any box would do).
bool SurroundsOrigin(const Layout& rest, AttainabilityLp* lp) {
  double lever = 1.0;
  for (const Thruster& t : rest.thrusters) lever = std::max({lever, std::fabs(t.x), std::fabs(t.y)});
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 4) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 1) ? lever : -lever);
    if (!std::isfinite(lp->Utilisation(corner))) return false;
  }
  return true;
}

}  // namespace

std::string ConfigurationLabel(const Layout& layout, const RedundancyGroup& group) {
  std::string failed;
  for (int i : group.thrusters) failed += (failed.empty() ? "" : ", ") + layout.thrusters[static_cast<size_t>(i)].name;
  return "configuration '" + group.name + "'" + (failed.empty() ? "" : " (" + failed + " failed)");
}

FailureSet BuildFailureSet(const Layout& layout, const BuildOptions& options, FailureBuildStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  FailureBuildStats st;
  FailureSet set;
  set.layout = layout;
  set.layout_sha256 = LayoutSha256(layout);
  set.generator = std::string("thrustlut ") + Version();
  std::vector<RedundancyGroup> groups = layout.FailureGroups();
  groups.insert(groups.begin(), RedundancyGroup{"intact", {}});
  for (const RedundancyGroup& g : groups) {
    FailureConfiguration c;
    c.name = g.name;
    c.failed = g.thrusters;
    const Layout rest = RemainingLayout(layout, g.thrusters);
    const bool limited = layout.all_limited();
    int rank = 3;
    std::unique_ptr<AttainabilityLp> lp;
    if (limited) {
      lp = std::make_unique<AttainabilityLp>(layout, g.thrusters);
      rank = lp->rank();
      c.lost = lp->LostAuthority();
    }
    if (rest.thrusters.size() < static_cast<size_t>(kMinLayoutThrusters) || rank < 3) {
      if (g.thrusters.empty()) throw InputError(layout.source + ": the intact layout has no authority in " + c.lost);
      c.authority = false;
      if (c.lost.empty()) c.lost = "some degree of freedom (fewer than 2 thrusters left)";
      ++st.without_authority;
    } else {
      // A failure that leaves a one-sided attainable set (no neighbourhood of tau = 0: some
      // direction cannot be pushed at all) is what the analysis exists for: its table saturates by
      // least squares (docs/allocation.md#least-squares-saturation), so no node is infeasible.
      const bool one_sided = lp != nullptr && !g.thrusters.empty() && !SurroundsOrigin(rest, lp.get());
      const Layout use = one_sided && layout.saturation != SaturationPolicy::kLeastSquares
                             ? WithLeastSquaresSaturation(rest)
                             : rest;
      if (one_sided) ++st.least_squares;
      BuildOptions o = options;
      o.configuration = ConfigurationLabel(layout, g);
      if (options.begin_configuration) options.begin_configuration(o.configuration);
      BuildStats s;
      try {
        if (layout.pieced()) {
          SetBuildStats ss;
          c.set = BuildTableSet(use, o, &ss);
          s = ss.total;
          if (g.thrusters.empty()) {
            // The intact set may have taken the default box (a combination that cannot push every
            // way): the file's layout is the grid it was built on, as a combination set's is.
            set.layout.grid = c.set.layout.grid;
            set.layout_sha256 = LayoutSha256(set.layout);
          }
        } else {
          c.table = BuildTable(use, o, &s);
        }
      } catch (const InfeasibleLayoutError&) {
        throw;  // names the configuration already
      } catch (const InputError& e) {
        // An unlimited layout's rank is known only here (AllocationModel refuses rank < 3).
        if (g.thrusters.empty() || std::string(e.what()).find("rank") == std::string::npos) {
          throw InputError(o.configuration + ": " + e.what());
        }
        c.authority = false;
        c.lost = e.what();
        ++st.without_authority;
      } catch (const std::exception& e) {
        // A solver failure: which configuration's table it was (docs/capability.md#failure-tables).
        throw std::runtime_error(o.configuration + ": " + e.what());
      }
      Add(s, &st.total);
      if (c.authority && lp != nullptr && !layout.pieced() && !c.table.is_shells()) {
        c.utilisation = NodeUtilisation(c.table, lp.get());
      }
      // A combination set: each box table's u is its own combination's (a convex set).
      for (size_t j = 0; c.authority && lp != nullptr && layout.pieced() && j < c.set.tables.size(); ++j) {
        if (c.set.tables[j].is_shells()) continue;
        AttainabilityLp piece_lp(CombinationLayout(rest, c.set.combinations[j]));
        const std::vector<double> u = NodeUtilisation(c.set.tables[j], &piece_lp);
        c.utilisation.insert(c.utilisation.end(), u.begin(), u.end());
      }
    }
    set.configurations.push_back(std::move(c));
  }
  st.total.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats != nullptr) *stats = st;
  return set;
}

}  // namespace thrustlut

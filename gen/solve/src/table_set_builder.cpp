#include "thrustlut/table_set_builder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/pieces.hpp"

namespace thrustlut {

std::vector<Layout> CombinationLayouts(const Layout& layout, std::vector<std::vector<int>>* combinations) {
  *combinations = EnumerateCombinations(layout);
  std::vector<Layout> out;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  for (const std::vector<int>& c : *combinations) {
    out.push_back(CombinationLayout(layout, c));
    if (layout.all_limited()) {
      const AllocationModel model(out.back());
      lo = lo.cwiseMin(model.AttainableMin());
      hi = hi.cwiseMax(model.AttainableMax());
    }
  }
  // The least-squares policy answers every demand (docs/allocation.md#least-squares-saturation): a
  // box symmetric about 0 that holds the union, as for a single table.
  const bool symmetric = layout.saturation == SaturationPolicy::kLeastSquares;
  for (Layout& l : out) {
    GridAxis* axes[3] = {&l.grid.X, &l.grid.Y, &l.grid.N};
    for (int a = 0; a < 3; ++a) {
      if (!axes[a]->automatic) continue;
      const double extent = std::max(std::fabs(lo(a)), std::fabs(hi(a)));
      axes[a]->min = symmetric ? -extent : lo(a);
      axes[a]->max = symmetric ? extent : hi(a);
      axes[a]->automatic = false;
    }
  }
  return out;
}

std::vector<bool> BestSomewhere(const Layout& layout, const std::vector<Table>& tables,
                                const std::vector<std::vector<int>>& combinations, const std::vector<double>& demands,
                                std::vector<std::vector<long>>* piece_nodes, std::vector<double>* infeasible) {
  const int n = static_cast<int>(layout.thrusters.size());
  std::vector<TableData> data;
  for (const Table& t : tables) data.push_back(t.Data());
  std::vector<TableView> views;
  std::vector<Allocator> allocators;
  for (const TableData& d : data) {
    TableCheck check;
    views.push_back(TableView::Create(d, &check));
    if (!views.back().valid()) throw std::runtime_error(std::string("combination table invalid: ") + ToString(check.error));
  }
  for (const TableView& v : views) allocators.emplace_back(v);
  std::vector<double> w, s;
  for (const Thruster& t : layout.thrusters) {
    w.push_back(t.weight);
    s.push_back(t.swing_weight);
  }
  const double inv[3] = {views[0].inv_scale(0), views[0].inv_scale(1), views[0].inv_scale(2)};
  std::vector<bool> best_somewhere(tables.size(), false);
  std::vector<double> t(2 * static_cast<size_t>(n));
  for (size_t q = 0; q + 2 < demands.size(); q += 3) {
    const double* tau = &demands[q];
    int best = -1;
    int best_rank = 0;
    double best_score = 0.0;
    for (size_t k = 0; k < tables.size(); ++k) {
      const AllocStatus st = allocators[k].Forces(tau, t.data());
      if (st == AllocStatus::kInvalid) continue;
      const int rank = AnswerRank(st);
      const double score = rank == 0 ? SetObjective(t.data(), n, w.data(), s.data()) : SetMiss(data[k].A, t.data(), n, tau, inv);
      if (best < 0 || BetterAnswer(rank, score, best_rank, best_score)) {
        best = static_cast<int>(k);
        best_rank = rank;
        best_score = score;
      }
    }
    if (best < 0) continue;
    if (best_rank == 2 && infeasible != nullptr && infeasible->empty()) infeasible->assign(tau, tau + 3);
    best_somewhere[static_cast<size_t>(best)] = true;
    if (piece_nodes != nullptr) {
      for (int i = 0; i < n; ++i) {
        const int p = combinations[static_cast<size_t>(best)][static_cast<size_t>(i)];
        auto& row = (*piece_nodes)[static_cast<size_t>(i)];
        if (static_cast<size_t>(p) < row.size()) ++row[static_cast<size_t>(p)];
      }
    }
  }
  return best_somewhere;
}

struct ExactEnumeration::Impl {
  const Layout layout;
  std::vector<std::unique_ptr<AllocationModel>> models;
  std::vector<std::unique_ptr<NodeSolver>> solvers;
  std::vector<qp::ActiveSet> active;
  std::vector<double> w, s;
  double inv[3];
};

ExactEnumeration::ExactEnumeration(const Layout& layout, const double inv_scale[3])
    : impl_(std::make_unique<Impl>(Impl{layout, {}, {}, {}, {}, {}, {inv_scale[0], inv_scale[1], inv_scale[2]}})) {
  combinations_ = EnumerateCombinations(layout);
  for (const std::vector<int>& c : combinations_) {
    impl_->models.push_back(std::make_unique<AllocationModel>(CombinationLayout(layout, c)));
    impl_->solvers.push_back(std::make_unique<NodeSolver>(*impl_->models.back(), SolverKind::kActiveSet, layout.saturation));
  }
  impl_->active.resize(combinations_.size());
  for (const Thruster& t : layout.thrusters) {
    impl_->w.push_back(t.weight);
    impl_->s.push_back(t.swing_weight);
  }
}

ExactEnumeration::~ExactEnumeration() = default;

ExactEnumeration::Answer ExactEnumeration::Solve(const double tau[3]) {
  Impl& m = *impl_;
  const int n = static_cast<int>(m.layout.thrusters.size());
  Answer best;
  int best_rank = 0;
  double best_score = 0.0;
  Eigen::VectorXd best_t;
  for (size_t k = 0; k < m.solvers.size(); ++k) {
    const NodeSolution s = m.solvers[k]->SolveWarm(Eigen::Vector3d(tau[0], tau[1], tau[2]), &m.active[k], 1);
    m.active[k] = s.active;
    if (s.status == NodeStatus::kInfeasible) continue;
    const Eigen::VectorXd t = m.models[k]->Thrust(s.target, Eigen::VectorXd(s.c));
    const int rank = s.status == NodeStatus::kOptimal ? 0 : 1;
    const double j = SetObjective(t.data(), n, m.w.data(), m.s.data());
    const double score = rank == 0 ? j : SetMiss(m.models[k]->A().data(), t.data(), n, tau, m.inv);
    if (best.combination < 0 || BetterAnswer(rank, score, best_rank, best_score)) {
      best.combination = static_cast<int>(k);
      best.exact = rank == 0;
      best.objective = j;
      best_rank = rank;
      best_score = score;
      best_t = t;
    }
  }
  if (best.combination < 0) return best;
  // Into the thrusters' own frames: each pieced unit's piece mount minus its own.
  const Layout piece = CombinationLayout(m.layout, combinations_[static_cast<size_t>(best.combination)]);
  best.own.resize(2 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double d = piece.thrusters[static_cast<size_t>(i)].mount_angle - m.layout.thrusters[static_cast<size_t>(i)].mount_angle;
    best.own[2 * static_cast<size_t>(i)] = std::cos(d) * best_t(2 * i) - std::sin(d) * best_t(2 * i + 1);
    best.own[2 * static_cast<size_t>(i) + 1] = std::sin(d) * best_t(2 * i) + std::cos(d) * best_t(2 * i + 1);
  }
  return best;
}

TableSet BuildTableSet(const Layout& layout_in, const BuildOptions& options, SetBuildStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  SetBuildStats st;
  std::vector<std::vector<int>> combinations;
  Layout layout = layout_in;
  std::vector<Layout> layouts = CombinationLayouts(layout, &combinations);
  st.enumerated = static_cast<long>(layouts.size());
  std::vector<Table> tables;
  for (size_t k = 0; k < layouts.size(); ++k) {
    BuildOptions o = options;
    // A combination may be unable to produce some directions at all (its pieces all face one way):
    // those nodes are stored as infeasible, and the set is infeasible only where every one is.
    o.allow_infeasible = true;
    if (options.progress) {
      const long before = static_cast<long>(k);
      const long count = static_cast<long>(layouts.size());
      o.progress = [&options, before, count](long done, long total) {
        options.progress(before * total + done, count * total);
      };
    }
    BuildStats b;
    try {
      tables.push_back(BuildTable(layouts[k], o, &b));
    } catch (const InputError& e) {
      // The default capacity shells need every combination to reach every direction; one whose
      // pieces all face one way cannot (SIMosv's +-60-deg units, both pushing forward, cannot push
      // astern). Then every table takes the default box instead (the grids must agree).
      const bool capacity_default = layout.grid.defaulted && layout.grid.radial == Radial::kCapacityFraction;
      if (!capacity_default || std::string(e.what()).find("has no attainable multiple") == std::string::npos) throw;
      layout = WithDefaultBox(layout, kDefaultSetBoxPoints);
      layouts = CombinationLayouts(layout, &combinations);
      tables.clear();
      st = SetBuildStats{};
      st.enumerated = static_cast<long>(layouts.size());
      st.box_fallback = true;
      k = static_cast<size_t>(-1);  // start over
      continue;
    }
    BuildStats& t = st.total;
    t.nodes += b.nodes;
    t.infeasible += b.infeasible;
    t.saturated += b.saturated;
    t.by_continuation += b.by_continuation;
    t.by_solver += b.by_solver;
    t.by_fallback += b.by_fallback;
    t.by_boundary += b.by_boundary;
    t.by_exact += b.by_exact;
    t.worst_violation = std::max(t.worst_violation, b.worst_violation);
    t.worst_kkt_residual = std::max(t.worst_kkt_residual, b.worst_kkt_residual);
    t.jobs = b.jobs;
  }
  // The demands compared: every table's nodes (box tables share theirs: one table's suffice).
  bool shared = true;
  for (const Table& t : tables) {
    shared = shared && !t.is_shells() && t.axis_x == tables[0].axis_x && t.axis_y == tables[0].axis_y &&
             t.axis_n == tables[0].axis_n;
  }
  std::vector<double> demands;
  for (size_t k = 0; k < (shared ? 1 : tables.size()); ++k) {
    for (long q = 0; q < tables[k].nodes(); ++q) {
      const Eigen::Vector3d tau = tables[k].TauAt(q);
      demands.insert(demands.end(), {tau(0), tau(1), tau(2)});
    }
  }
  st.compared_nodes = static_cast<long>(demands.size() / 3);
  st.piece_nodes.resize(layout.thrusters.size());
  for (size_t i = 0; i < layout.thrusters.size(); ++i) st.piece_nodes[i].assign(Pieces(layout.thrusters[i]).size(), 0);
  std::vector<double> infeasible;
  const std::vector<bool> keep = BestSomewhere(layout, tables, combinations, demands, &st.piece_nodes, &infeasible);
  if (!infeasible.empty() && !options.allow_infeasible) {
    std::ostringstream s;
    s.precision(17);
    s << layout.source << ": ";
    if (!options.configuration.empty()) s << options.configuration << ": ";
    s << "no combination of pieces produces the grid node (X, Y, N) = (" << infeasible[0] << ", "
      << infeasible[1] << ", " << infeasible[2]
      << ") (every table stores it infeasible): widen a sector, narrow a zone, shrink the grid, or pass "
         "--allow-infeasible to store such nodes";
    throw InfeasibleLayoutError(s.str());
  }

  TableSet set;
  set.layout = layout_in;
  set.layout_sha256 = LayoutSha256(layout);
  set.generator = std::string("thrustlut ") + Version();
  set.enumerated = st.enumerated;
  for (size_t k = 0; k < tables.size(); ++k) {
    if (!keep[k]) continue;
    set.tables.push_back(std::move(tables[k]));
    set.combinations.push_back(combinations[k]);
  }
  st.retained = static_cast<long>(set.tables.size());
  if (st.retained > kMaxCombinationTables) {
    throw InputError(layout.source + ": " + std::to_string(st.retained) + " of " + std::to_string(st.enumerated) +
                     " combinations of pieces are the best answer somewhere, more than the runtime's " +
                     std::to_string(kMaxCombinationTables) + ": fewer forbidden zones or narrower sectors");
  }
  st.total.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats != nullptr) *stats = st;
  return set;
}

}  // namespace thrustlut

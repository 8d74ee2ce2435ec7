#include "thrustlut/attainability.hpp"

#include <ClpSimplex.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/pieces.hpp"

namespace thrustlut {
namespace {

// Clp's primal and dual tolerances on the scaled rows (thrusts divided by the largest limit).
constexpr double kLpTolerance = 1e-10;
// A row multiplier above this (scaled units) marks its thruster as limiting.
constexpr double kBindingMultiplier = 1e-9;
// A row may exceed its bounds by this much (scaled units, 10 x Clp's tolerance) in an answer taken
// as feasible.
constexpr double kRowCheck = 1e-9;

// One convex piece combination's LP, in the variables T~' = T~ / s (the free components of the
// remaining thrusters) and u:
//     minimise u   subject to   A' T~' = tau',   G_r T~' <= 0 (sector edges),
//                               G_r T~' - (h_r / s) u <= 0 (limits: chords, tunnel segment ends),
// with A's yaw row divided by the lever scale L and tau' = (X / s, Y / s, N / (s L)).
struct ConvexLp {
  ClpSimplex lp;
  std::vector<int> row_thruster;  // thruster of each inequality row (after the three equalities)
  std::vector<bool> row_limit;    // the row scales with u (a thrust limit, not a sector edge)
  std::vector<int> col_component;  // component of T~ (2 i + 0 along the mount, + 1 across) of each column but u
};

// The solution Clp returned satisfies every row within kRowCheck.
bool RowsHold(const ClpSimplex& lp) {
  const double* activity = lp.getRowActivity();
  const double* lower = lp.getRowLower();
  const double* upper = lp.getRowUpper();
  for (int r = 0; r < lp.getNumRows(); ++r) {
    if (activity[r] < lower[r] - kRowCheck || activity[r] > upper[r] + kRowCheck) return false;
  }
  return true;
}

void BuildLp(const Layout& layout, const std::vector<bool>& failed, double reserve, double s, double lever,
             ConvexLp* out) {
  const AllocationModel model(layout);
  const RowMatrix& A = model.A();
  const RowMatrix& G = model.G();
  const Eigen::VectorXd& h = model.h();
  std::vector<int> cols;  // components of T~ that are variables here
  for (int c : model.free_components()) {
    if (!failed[static_cast<size_t>(c / 2)]) cols.push_back(c);
  }
  const int nv = static_cast<int>(cols.size());
  out->col_component = cols;
  std::vector<int> rows;  // rows of G kept: remaining thrusters, not all zero
  for (int r = 0; r < G.rows(); ++r) {
    if (failed[static_cast<size_t>(model.thruster_of_g_row(r))]) continue;
    bool nonzero = false;
    for (int c : cols) nonzero = nonzero || G(r, c) != 0.0;
    if (nonzero) rows.push_back(r);
  }
  const int nr = 3 + static_cast<int>(rows.size());
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value;
  const double row_scale[3] = {1.0, 1.0, 1.0 / lever};
  for (int j = 0; j < nv; ++j) {
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    const int c = cols[static_cast<size_t>(j)];
    for (int a = 0; a < 3; ++a) {
      if (A(a, c) != 0.0) {
        index.push_back(a);
        value.push_back(A(a, c) * row_scale[a]);
      }
    }
    for (size_t k = 0; k < rows.size(); ++k) {
      if (G(rows[k], c) != 0.0) {
        index.push_back(3 + static_cast<int>(k));
        value.push_back(G(rows[k], c));
      }
    }
  }
  start.push_back(static_cast<CoinBigIndex>(index.size()));  // u
  out->row_thruster.clear();
  out->row_limit.clear();
  for (size_t k = 0; k < rows.size(); ++k) {
    const double hr = h(rows[k]) * (1.0 - reserve) / s;
    out->row_thruster.push_back(model.thruster_of_g_row(rows[k]));
    out->row_limit.push_back(hr != 0.0);
    if (hr != 0.0) {
      index.push_back(3 + static_cast<int>(k));
      value.push_back(-hr);
    }
  }
  start.push_back(static_cast<CoinBigIndex>(index.size()));
  const size_t u = static_cast<size_t>(nv);  // u's column
  std::vector<double> col_lower(u + 1, -COIN_DBL_MAX), col_upper(u + 1, COIN_DBL_MAX), cost(u + 1, 0.0);
  col_lower[u] = 0.0;
  cost[u] = 1.0;
  std::vector<double> row_lower(static_cast<size_t>(nr), -COIN_DBL_MAX), row_upper(static_cast<size_t>(nr), 0.0);
  row_lower[0] = row_lower[1] = row_lower[2] = 0.0;
  out->lp.setLogLevel(0);
  out->lp.loadProblem(nv + 1, nr, start.data(), index.data(), value.data(), col_lower.data(), col_upper.data(),
                      cost.data(), row_lower.data(), row_upper.data());
  out->lp.setPrimalTolerance(kLpTolerance);
  out->lp.setDualTolerance(kLpTolerance);
  out->lp.scaling(0);  // scaled already
}

}  // namespace

struct AttainabilityLp::Impl {
  std::vector<ConvexLp> lps;
  double s = 1.0, lever = 1.0;
  int rank = 0;
  std::string lost;
  std::vector<int> limiting;
  std::vector<double> rating, reverse_rating;  // per thruster: max_thrust; a tunnel's max_reverse_thrust (else 0)
  std::vector<double> fraction;                // per thruster at the last finite optimum (ThrustFractions)
};

AttainabilityLp::AttainabilityLp(const Layout& layout, const std::vector<int>& failed, double thrust_reserve)
    : impl_(std::make_unique<Impl>()) {
  if (!layout.all_limited()) {
    for (const Thruster& t : layout.thrusters) {
      if (!t.limited()) {
        throw InputError(layout.source + ": thruster '" + t.name +
                         "' has no max_thrust: attainability needs every thrust limited (the set is unbounded)");
      }
    }
  }
  if (!(thrust_reserve >= 0.0 && thrust_reserve < 1.0)) {
    throw InputError("thrust_reserve = " + std::to_string(thrust_reserve) + ": must be in [0, 1)");
  }
  const size_t n = layout.thrusters.size();
  std::vector<bool> out(n, false);
  for (int i : failed) {
    if (i < 0 || static_cast<size_t>(i) >= n) throw InputError("failed thruster index out of range");
    out[static_cast<size_t>(i)] = true;
  }
  Impl& m = *impl_;
  m.s = 0.0;
  m.lever = 0.0;
  for (const Thruster& t : layout.thrusters) {
    m.s = std::max({m.s, t.max_thrust, t.max_reverse_thrust});
    m.lever = std::max({m.lever, std::fabs(t.x), std::fabs(t.y)});
  }
  if (!(m.lever > 0.0)) m.lever = 1.0;
  for (const Thruster& t : layout.thrusters) {
    m.rating.push_back(t.max_thrust);
    m.reverse_rating.push_back(t.fixed_axis() ? t.max_reverse_thrust : 0.0);
  }
  // The remaining thrusters' authority: the rank of their force columns (yaw row scaled by L).
  Eigen::MatrixXd cols(3, 2 * static_cast<int>(n));
  int k = 0;
  for (size_t i = 0; i < n; ++i) {
    if (out[i]) continue;
    const Thruster& t = layout.thrusters[i];
    const double dirs[2][2] = {{std::cos(t.mount_angle), std::sin(t.mount_angle)},
                               {-std::sin(t.mount_angle), std::cos(t.mount_angle)}};
    for (int c = 0; c < (t.fixed_axis() ? 1 : 2); ++c) {
      const double fx = dirs[c][0], fy = dirs[c][1];
      cols.col(k++) = Eigen::Vector3d(fx, fy, (t.x * fy - t.y * fx) / m.lever);
    }
  }
  if (k == 0) {
    m.rank = 0;
    m.lost = "surge, sway and yaw";
  } else {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(cols.leftCols(k), Eigen::ComputeFullU);
    const Eigen::VectorXd sv = svd.singularValues();
    m.rank = 0;
    for (int j = 0; j < sv.size(); ++j) m.rank += sv(j) > AllocationModel::kRankTolerance * sv(0) ? 1 : 0;
    m.lost = LostDegreesOfFreedom(svd.matrixU(), m.rank);
  }
  if (layout.pieced()) {
    const std::vector<std::vector<int>> combos = EnumerateCombinations(layout);
    m.lps.resize(combos.size());
    for (size_t c = 0; c < combos.size(); ++c) {
      BuildLp(CombinationLayout(layout, combos[c]), out, thrust_reserve, m.s, m.lever, &m.lps[c]);
    }
  } else {
    m.lps.resize(1);
    BuildLp(layout, out, thrust_reserve, m.s, m.lever, &m.lps[0]);
  }
}

AttainabilityLp::~AttainabilityLp() = default;
AttainabilityLp::AttainabilityLp(AttainabilityLp&&) noexcept = default;
AttainabilityLp& AttainabilityLp::operator=(AttainabilityLp&&) noexcept = default;

double AttainabilityLp::Utilisation(const Eigen::Vector3d& tau) {
  Impl& m = *impl_;
  const double t[3] = {tau(0) / m.s, tau(1) / m.s, tau(2) / (m.s * m.lever)};
  double best = std::numeric_limits<double>::infinity();
  m.limiting.clear();
  m.fraction.clear();
  for (ConvexLp& c : m.lps) {
    for (int a = 0; a < 3; ++a) {
      c.lp.setRowLower(a, t[a]);
      c.lp.setRowUpper(a, t[a]);
    }
    c.lp.dual(0);
    // The warm-started dual simplex has reported "optimal" at a point that breaks a sector edge by
    // 1e-4 (scaled), far beyond its tolerance (a small demand a failure cannot produce, issue 32):
    // every answer is checked against the rows themselves, and one that breaks them is re-solved.
    if (c.lp.status() != 0 || !RowsHold(c.lp)) {
      // Infeasibility is confirmed (and a stalled or stale basis recovered) by the primal simplex
      // from the slack basis: the dual simplex alone has reported false infeasibility here.
      c.lp.allSlackBasis(true);
      c.lp.primal(0);
    }
    if (c.lp.status() != 0 || !RowsHold(c.lp)) continue;  // primal infeasible: no u serves this combination
    const double u = std::max(0.0, c.lp.objectiveValue());
    if (!(u < best)) continue;
    best = u;
    std::set<int> binding;
    const double* dual = c.lp.dualRowSolution();
    for (size_t r = 0; r < c.row_thruster.size(); ++r) {
      if (c.row_limit[r] && std::fabs(dual[3 + r]) > kBindingMultiplier) binding.insert(c.row_thruster[r]);
    }
    m.limiting.assign(binding.begin(), binding.end());
    // Each thruster's thrust at this optimum over its own rating in the direction it pushes.
    std::vector<double> along(m.rating.size(), 0.0), across(m.rating.size(), 0.0);
    const double* x = c.lp.primalColumnSolution();
    for (size_t j = 0; j < c.col_component.size(); ++j) {
      const int comp = c.col_component[j];
      (comp % 2 == 0 ? along : across)[static_cast<size_t>(comp / 2)] = x[j] * m.s;
    }
    m.fraction.assign(m.rating.size(), 0.0);
    for (size_t i = 0; i < m.rating.size(); ++i) {
      const double rating = along[i] < 0.0 && m.reverse_rating[i] > 0.0 ? m.reverse_rating[i] : m.rating[i];
      m.fraction[i] = std::hypot(along[i], across[i]) / rating;
    }
  }
  return best;
}

const std::vector<int>& AttainabilityLp::Limiting() const { return impl_->limiting; }
const std::vector<double>& AttainabilityLp::ThrustFractions() const { return impl_->fraction; }
int AttainabilityLp::rank() const { return impl_->rank; }
std::string AttainabilityLp::LostAuthority() const { return impl_->lost; }

}  // namespace thrustlut

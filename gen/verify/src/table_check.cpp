#include "thrustlut/table_check.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "thrustlut/accuracy.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/objective.hpp"
#include "thrustlut/power.hpp"
#include "thrustlut/least_squares.hpp"
#include "thrustlut/scales.hpp"

namespace thrustlut {
namespace {

CheckItem Item(const std::string& name, double value, double limit, const std::string& detail = "") {
  CheckItem it;
  it.name = name;
  it.value = value;
  it.limit = limit;
  it.pass = std::isfinite(value) && value <= limit;
  it.detail = detail;
  return it;
}

}  // namespace

bool CheckReport::pass() const {
  return std::all_of(items.begin(), items.end(), [](const CheckItem& i) { return i.pass; });
}

std::string CheckReport::ToText() const {
  std::ostringstream s;
  s.precision(3);
  for (const CheckItem& i : items) {
    s << (i.pass ? "  PASS  " : "  FAIL  ") << i.name << ": " << i.value << " (limit " << i.limit << ")";
    if (!i.detail.empty()) s << "  " << i.detail;
    s << "\n";
  }
  s << (pass() ? "table OK\n" : "table FAILED the check\n");
  return s.str();
}

std::string CheckReport::ToJson() const {
  nlohmann::ordered_json j;
  j["pass"] = pass();
  j["items"] = nlohmann::ordered_json::array();
  for (const CheckItem& i : items) {
    j["items"].push_back({{"name", i.name}, {"pass", i.pass}, {"value", i.value}, {"limit", i.limit}, {"detail", i.detail}});
  }
  return j.dump(2);
}

double Amplification::max() const {
  double m = 0.0;
  for (double a : per_thruster) m = std::max(m, a);
  return m;
}

std::string Amplification::ToText(const Layout& layout) const {
  std::ostringstream s;
  s.precision(3);
  for (size_t i = 0; i < per_thruster.size(); ++i) {
    s << (i > 0 ? ", " : "") << layout.thrusters[i].name << " " << per_thruster[i];
  }
  return s.str();
}

Amplification Amplification::For(const Table& header) {
  Amplification a;
  const Layout& layout = header.layout;
  for (const Thruster& th : layout.thrusters) a.reference_length = std::max(a.reference_length, std::hypot(th.x, th.y));
  a.per_thruster.assign(layout.thrusters.size(), 0.0);
  if (!header.bias_pattern.empty()) a.header_ = &header;
  return a;
}

void Amplification::Add(const double* T, const std::int8_t* status, const double* target, long nodes, long first) {
  const double length = reference_length > 0.0 ? reference_length : 1.0;
  const long n = static_cast<long>(per_thruster.size());
  for (long k = 0; k < nodes; ++k) {
    if (status[k] == static_cast<std::int8_t>(NodeStatus::kInfeasible)) continue;
    const double* tk = target + 3 * k;
    const double norm = std::sqrt(tk[0] * tk[0] + tk[1] * tk[1] + (tk[2] / length) * (tk[2] / length));
    if (!(norm > 0.0)) continue;
    const double b = header_ != nullptr ? header_->BiasAt(first + k) : 0.0;
    for (long i = 0; i < n; ++i) {
      const double* ti = T + k * 2 * n + 2 * i;
      const double bx = b != 0.0 ? b * header_->bias_pattern[static_cast<size_t>(2 * i)] : 0.0;
      const double by = b != 0.0 ? b * header_->bias_pattern[static_cast<size_t>(2 * i + 1)] : 0.0;
      double& worst = per_thruster[static_cast<size_t>(i)];
      worst = std::max(worst, std::hypot(ti[0] - bx, ti[1] - by) / norm);
    }
  }
}

std::string ObjectiveText(const Table& t) {
  std::ostringstream s;
  s.precision(4);
  s << ToString(t.layout.objective.kind);
  if (t.layout.weighted()) {
    s << ", weights";
    for (const Thruster& th : t.layout.thrusters) s << " " << th.name << " " << th.weight;
  }
  if (t.layout.swing_weighted()) {
    s << ", swing weights";
    for (const Thruster& th : t.layout.thrusters) s << " " << th.name << " " << th.swing_weight;
  }
  if (t.layout.objective.kind == ObjectiveKind::kBiased) {
    s << ", bias " << t.layout.objective.bias << " (force units), B (" << (t.layout.objective.pattern.empty() ? "computed" : "given")
      << ") =";
    for (int i = 0; i < t.thrusters(); ++i) {
      const double bx = t.bias_pattern[static_cast<size_t>(2 * i)], by = t.bias_pattern[static_cast<size_t>(2 * i + 1)];
      s << (i ? ", " : " ") << t.layout.thrusters[static_cast<size_t>(i)].name << " " << std::hypot(bx, by) << " at "
        << std::atan2(by, bx) * 180.0 / 3.14159265358979323846 << " deg";
    }
    if (t.is_bias_shells()) {
      s << "; bias-shell table: every run-time level (b_ref " << t.bias_reference << ", force units)";
    } else {
      s << "; fixed level (thrust limits)";
    }
  }
  return s.str();
}

Amplification ThrustAmplification(const Table& t) {
  Amplification a = Amplification::For(t);
  a.Add(t.T.data(), t.status.data(), t.target.data(), t.nodes());
  return a;
}

namespace {
// max over rows r of |delta_r|_inf / |reference_r|_inf (a zero reference row: |delta_r|_inf itself).
double RowRelative(const Eigen::MatrixXd& delta, const Eigen::MatrixXd& reference) {
  double worst = 0.0;
  if (delta.cols() == 0 || reference.cols() == 0) return worst;  // an empty V2 (null space {0})
  for (Eigen::Index r = 0; r < delta.rows(); ++r) {
    const double size = reference.row(r).cwiseAbs().maxCoeff();
    const double d = delta.row(r).cwiseAbs().maxCoeff();
    worst = std::max(worst, size > 0.0 ? d / size : d);
  }
  return worst;
}
// Capacity shells (docs/allocation.md#capacity-shells): every direction's outer node is its own
// attainable target (certified with the other nodes), and a capacity kMaximalityMargin larger is
// proved unattainable by the exact dual method, as for a saturated node's factor.
CheckItem CapacityItem(const Table& t, const AllocationModel& model) {
  const long K = static_cast<long>(t.shells.size());
  const long faces = static_cast<long>(t.capacity.size());
  long not_maximal = 0;
  long first = -1;
  for (long q = 0; q < faces; ++q) {
    const long k = q * K + (K - 1);
    const Eigen::Vector3d tau = t.TauAt(k);
    const Eigen::Vector3d target = Eigen::Vector3d::Map(t.target.data() + 3 * k);
    const bool own = target == tau && t.status[static_cast<size_t>(k)] == static_cast<std::int8_t>(NodeStatus::kOptimal);
    const qp::Problem beyond(model, (1.0 + kMaximalityMargin) * tau);
    const bool proved = qp::SolveDual(beyond).outcome == qp::Outcome::kInfeasible;
    if (!own || !proved) {
      ++not_maximal;
      if (first < 0) first = q;
    }
  }
  std::ostringstream d;
  d << faces << " face directions";
  if (first >= 0) d << "; face node " << first << " fails";
  return Item("capacity shells: outer nodes attainable, capacity x (1 + 1e-9) proved unattainable",
              static_cast<double>(not_maximal), 0.0, d.str());
}

}  // namespace

namespace {
// Tunnels (docs/allocation.md#thruster-types): T~y is exactly 0 in P, V2 and at every stored node,
// and T~x lies in [-max_reverse_thrust, max_thrust] at every node that is not infeasible, the
// excess measured on the node's thrust scale (docs/allocation.md#scales) as the generator's
// certificate measures it: a reverse rating far below the forward one (1e-9 of it) is then held to
// the same round-off as any other row, not to round-off relative to its own tiny rating.
void AddTunnelItems(const Table& t, const AllocationModel& model, CheckReport* rep) {
  const int w = 2 * t.thrusters();
  double across = 0.0;
  double excess = -INFINITY;
  int tunnels = 0;
  for (int i = 0; i < t.thrusters(); ++i) {
    const Thruster& th = t.layout.thrusters[static_cast<size_t>(i)];
    if (!th.fixed_axis()) continue;
    ++tunnels;
    const double v2 = t.V2.cols() > 0 ? t.V2.row(2 * i + 1).cwiseAbs().maxCoeff() : 0.0;  // empty: null space {0}
    across = std::max({across, t.P.row(2 * i + 1).cwiseAbs().maxCoeff(), v2});
    for (long k = 0; k < t.nodes(); ++k) {
      const double tx = t.T[static_cast<size_t>(k * w + 2 * i)];
      across = std::max(across, std::fabs(t.T[static_cast<size_t>(k * w + 2 * i + 1)]));
      // An infeasible node stores the least violation (docs/allocation.md): not held to the limits,
      // as the feasibility item skips it too.
      if (t.status[static_cast<size_t>(k)] == static_cast<std::int8_t>(NodeStatus::kInfeasible)) continue;
      const double scale = NodeThrustScale(model, Eigen::Vector3d::Map(t.target.data() + 3 * k));
      excess = std::max(excess, (tx >= 0.0 ? tx - th.max_thrust : -tx - th.max_reverse_thrust) / scale);
    }
  }
  rep->items.push_back(Item("tunnels: T~y exactly 0 in P, V2 and every stored node (max |T~y|)", across, 0.0,
                            std::to_string(tunnels) + " tunnels"));
  rep->items.push_back(Item("tunnels: stored T~x within [-max_reverse_thrust, max_thrust] (excess / node thrust scale)", excess,
                            qp::Tolerance::kPrimal, "infeasible nodes (least violation) excluded"));
}
}  // namespace

CheckReport CheckTable(const Table& t, long samples, std::uint64_t seed) {
  CheckReport rep;
  const AllocationModel fresh(t.layout);  // A~, P = pinv(A~), G, h recomputed from the stored layout
  const int m = t.null_dim();
  const int w = 2 * t.thrusters();
  const Scales scales = ScalesOf(t);
  // Matrices compare relative to their own entries' size: a row of A~ (and a column of P) carries
  // the units of its axis, metres for N (docs/allocation.md#scales).
  rep.items.push_back(Item("A~ equals the formula of the stored layout (per row, relative)",
                           RowRelative(t.A - fresh.A(), fresh.A()), kMatrixTolerance));
  rep.items.push_back(Item(t.layout.weighted() ? "P is the weighted pseudoinverse W^-1/2 (A~ W^-1/2)^+ (per column, relative)"
                                               : "P is the pseudoinverse of A~ (per column, relative)",
                           RowRelative((t.P - fresh.P()).transpose(), fresh.P().transpose()), kMatrixTolerance));
  const bool same_rows = t.G.rows() == fresh.G().rows() && t.h.size() == fresh.h().size();
  rep.items.push_back(Item("G, h equal the sector and polygon half-planes of the stored layout",
                           same_rows ? std::max((t.G - fresh.G()).cwiseAbs().maxCoeff(),
                                                (t.h - fresh.h()).cwiseAbs().maxCoeff() / scales.thrust)
                                     : INFINITY,
                           kMatrixTolerance, same_rows ? "" : "row counts differ"));
  rep.items.push_back(Item("A~ V2 = 0 (per row of A~, relative)", RowRelative(t.A * t.V2, t.A), kMatrixTolerance));
  rep.items.push_back(Item(t.layout.weighted() ? "V2^T W V2 = I" : "V2^T V2 = I",
                           m == 0 ? 0.0
                                  : (t.V2.transpose() * fresh.weights().asDiagonal() * t.V2 - Eigen::MatrixXd::Identity(m, m))
                                        .cwiseAbs()
                                        .maxCoeff(),
                           kMatrixTolerance));
  if (!t.bias_pattern.empty()) {
    // The stored bias allocation is the layout's, produces nothing and stays inside the sectors.
    const BiasAllocation b = ComputeBiasAllocation(t.layout);
    const Eigen::Map<const Eigen::VectorXd> stored(t.bias_pattern.data(), w);
    rep.items.push_back(Item("bias allocation B is the layout's (|B - B(layout)|)", (stored - b.B).cwiseAbs().maxCoeff(),
                             kMatrixTolerance));
    rep.items.push_back(Item("bias allocation produces no force (|A~ B| per row of A~, relative)",
                             RowRelative(t.A * stored, t.A), kBiasForceTolerance));
  }

  // Every stored node: force, feasibility and KKT certificate, with the stored P and V2 (and each
  // node's bias level).
  const std::vector<AllocationModel> models = BiasLevelModels(t, AllocationModel(t.layout, t.P, t.V2));
  double worst_primal = 0.0;
  double worst_stationarity = 0.0;
  double worst_force = 0.0;
  double worst_excess = -INFINITY;
  long failed = 0;
  long first_failed = -1;
  long infeasible = 0;
  long saturated = 0;
  long not_maximal = 0;
  double worst_ls_excess = 0.0;
  for (long k = 0; k < t.nodes(); ++k) {
    const std::int8_t status = t.status[static_cast<size_t>(k)];
    if (status == static_cast<std::int8_t>(NodeStatus::kInfeasible)) {
      ++infeasible;
      continue;
    }
    const Eigen::Vector3d tau = t.TauAt(k);
    const AllocationModel& model = models[BiasLevelOf(t, k)];
    const Eigen::Vector3d target = Eigen::Vector3d::Map(t.target.data() + 3 * k);
    const Eigen::Map<const Eigen::VectorXd> thrust(t.T.data() + k * w, w);
    worst_force = std::max(worst_force, scales.Force(t.A * thrust - target));
    for (int i = 0; i < t.thrusters(); ++i) {
      const Thruster& th = t.layout.thrusters[static_cast<size_t>(i)];
      if (!th.limited() || th.fixed_axis()) continue;  // a tunnel's two ratings: AddTunnelItems
      const double limit = t.max_thrust[static_cast<size_t>(i)];
      worst_excess = std::max(worst_excess, (thrust.segment<2>(2 * i).norm() - limit) / limit);
    }
    if (status == static_cast<std::int8_t>(NodeStatus::kSaturated) &&
        t.layout.saturation == SaturationPolicy::kLeastSquares) {
      ++saturated;
      // Stage one of the two-stage problem (docs/allocation.md#least-squares-saturation): the
      // target's miss is certified nearest by the exact support function, whatever found it (stage
      // two, the objective's optimum at the target, is the KKT item below).
      const double excess = LeastSquaresExcess(model, tau, target);
      worst_ls_excess = std::max(worst_ls_excess, excess);
      if (!(excess <= kLeastSquaresExcess)) ++not_maximal;
    } else if (status == static_cast<std::int8_t>(NodeStatus::kSaturated)) {
      ++saturated;
      // Maximal: a factor kMaximalityMargin larger is proved unattainable by the exact method.
      const double f = t.scale[static_cast<size_t>(k)];
      const bool yaw_kept = t.layout.saturation == SaturationPolicy::kYawFirst && target(2) == tau(2) && f < 1.0 &&
                            (tau(0) != 0.0 || tau(1) != 0.0);
      const Eigen::Vector3d shrunk = yaw_kept ? Eigen::Vector3d(tau(0), tau(1), 0.0) : tau;
      const Eigen::Vector3d fixed = yaw_kept ? Eigen::Vector3d(0.0, 0.0, tau(2)) : Eigen::Vector3d::Zero();
      const bool consistent = scales.Force(fixed + f * shrunk - target) <= kNodeForceTolerance;
      // (Also when f is within the margin of 1: tau itself then lies within round-off of the
      // boundary, and the proof is about the point beyond it.)
      const qp::Problem beyond(model, fixed + (f + kMaximalityMargin) * shrunk);
      const bool proved = qp::SolveDual(beyond).outcome == qp::Outcome::kInfeasible;
      if (!consistent || !proved) ++not_maximal;
    } else if (target != tau) {
      ++not_maximal;
    }
    const qp::Problem p(model, target);
    const qp::VarVector c = qp::VarVector::Map(t.c.data() + k * m, m);
    if (model.objective() == ObjectiveKind::kPower) {
      // The power problem's own KKT conditions (docs/allocation.md#power-objective), on the rows that
      // touch; where more rows touch than are independent, the polish from the stored point must
      // certify and stay on it.
      const power::Problem pp(model, target);
      const qp::ActiveSet touching = qp::ActiveSetOf(p, c, nullptr);
      power::Certificate pc = power::Certify(pp, c, touching);
      if (!pc.ok) {
        const power::Result r = power::Polish(pp, c, touching);
        if (r.outcome == qp::Outcome::kOptimal && (r.c - c).lpNorm<Eigen::Infinity>() <= kResolveTolerance * p.scale) {
          pc = r.certificate;
        }
      }
      worst_primal = std::max(worst_primal, pc.max_violation / p.scale);
      worst_stationarity = std::max(worst_stationarity, pc.stationarity);
      if (!pc.ok) {
        ++failed;
        if (first_failed < 0) first_failed = k;
      }
      continue;
    }
    qp::Certificate cert = qp::Certify(p, c, qp::ActiveSetOf(p, c, nullptr));
    if (!cert.ok) {
      // More rows touch than are independent (e.g. tau = 0, where c = 0 and every half-plane is
      // tight): certify with the active set of the exact solution instead.
      const qp::Result exact = qp::SolveDual(p);
      if (exact.outcome == qp::Outcome::kOptimal) cert = qp::Certify(p, c, exact.active);
    }
    if (!cert.ok) {
      // On a thin sector's boundary the rows that touch are nearly parallel: the exact active set
      // is not unique: non-negative least-squares multipliers over every touching row certify it.
      const qp::Certificate degenerate = qp::CertifyDegenerate(p, c);
      if (degenerate.ok) cert = degenerate;
    }
    worst_primal = std::max(worst_primal, cert.max_violation / p.scale);
    worst_stationarity = std::max(worst_stationarity, cert.kkt_residual() / p.scale);
    if (!cert.ok) {
      ++failed;
      if (first_failed < 0) first_failed = k;
    }
  }
  std::ostringstream detail;
  detail << t.nodes() - infeasible - saturated << " optimal nodes, " << saturated << " saturated, " << infeasible
         << " infeasible";
  if (failed > 0) {
    const Eigen::Vector3d tau = t.TauAt(first_failed);
    detail << "; " << failed << " fail the KKT certificate, e.g. tau = (" << tau(0) << ", " << tau(1) << ", " << tau(2) << ")";
  }
  rep.items.push_back(Item("stored nodes produce their target (max_a |A~ T~ - target|_a / F_a)", worst_force,
                           kNodeForceTolerance));
  rep.items.push_back(Item("stored nodes exactly feasible (max (G T~ - h)_i / node thrust scale)", worst_primal,
                           qp::Tolerance::kPrimal, detail.str()));
  const bool power_objective = t.layout.objective.kind == ObjectiveKind::kPower;
  CheckItem kkt = Item(power_objective ? "stored nodes satisfy the power problem's KKT (stationarity relative to |grad f|)"
                                       : "stored nodes satisfy KKT (stationarity, complementarity)",
                       worst_stationarity, power_objective ? power::Tolerance::kStationarity : qp::Tolerance::kStationarity);
  kkt.pass = kkt.pass && failed == 0;
  rep.items.push_back(kkt);
  if (t.layout.tunnels() > 0) AddTunnelItems(t, models.front(), &rep);
  if (t.layout.limited()) {
    rep.items.push_back(Item("no stored thrust above max_thrust ((|T~_i| - T_max) / T_max)", std::max(worst_excess, -1.0),
                             qp::Tolerance::kPrimal));
    if (t.layout.saturation == SaturationPolicy::kLeastSquares) {
      std::ostringstream d;
      d << saturated << " saturated nodes, worst excess " << worst_ls_excess << "; " << not_maximal << " above "
        << kLeastSquaresExcess;
      rep.items.push_back(Item("saturated nodes: target the nearest attainable force (least-squares excess over the "
                               "exact support function, relative)",
                               worst_ls_excess, kLeastSquaresExcess, d.str()));
      rep.items.back().pass = rep.items.back().pass && not_maximal == 0;
    } else {
      CheckItem maximal = Item("saturated nodes: target = policy, factor + 1e-9 proved unattainable",
                               static_cast<double>(not_maximal), 0.0, std::to_string(saturated) + " saturated nodes");
      rep.items.push_back(maximal);
    }
  }
  if (t.is_capacity_shells()) rep.items.push_back(CapacityItem(t, models.front()));

  // Re-solve a seeded sample from scratch.
  std::vector<std::unique_ptr<NodeSolver>> solvers;
  for (const AllocationModel& model : models) {
    solvers.push_back(std::make_unique<NodeSolver>(model, SolverKind::kActiveSet, t.layout.saturation));
  }
  Random rng(seed);
  double worst = 0.0;
  long status_mismatch = 0;
  const long count = std::min(samples, t.nodes());
  for (long s = 0; s < count; ++s) {
    const long k = static_cast<long>(rng.Next() % static_cast<std::uint64_t>(t.nodes()));
    const Eigen::Vector3d tau = t.TauAt(k);
    const AllocationModel& model = models[BiasLevelOf(t, k)];
    const NodeSolution sol = solvers[BiasLevelOf(t, k)]->Solve(tau);
    if (static_cast<std::int8_t>(sol.status) != t.status[static_cast<size_t>(k)]) {
      ++status_mismatch;
      continue;
    }
    if (sol.status == NodeStatus::kInfeasible) continue;
    const Eigen::Map<const Eigen::VectorXd> stored(t.T.data() + k * w, w);
    const Eigen::VectorXd diff = stored - model.Thrust(sol.target, Eigen::VectorXd(sol.c));
    worst = std::max(worst, diff.cwiseAbs().maxCoeff() / NodeThrustScale(model, sol.target));
  }
  std::ostringstream d2;
  d2 << count << " nodes (seed " << seed << ") re-solved by the exact dual active-set method";
  if (status_mismatch > 0) d2 << "; " << status_mismatch << " disagree on the status";
  CheckItem resolve = Item("re-solved nodes agree with the stored T~", worst, kResolveTolerance, d2.str());
  resolve.pass = resolve.pass && status_mismatch == 0;
  rep.items.push_back(resolve);
  return rep;
}

}  // namespace thrustlut

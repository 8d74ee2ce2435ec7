#include "thrustlut/set_check.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "thrustlut/accuracy.hpp"
#include "thrustlut/table_set_builder.hpp"
#include "thrustlut/pieces.hpp"

namespace thrustlut {
namespace {

CheckItem Item(const std::string& name, double value, double limit, const std::string& detail = "") {
  return {name, value <= limit, value, limit, detail};
}

// How far (rad) direction a lies outside t's allowed arcs (0 inside).
constexpr double kHalfPi = 1.57079632679489661923;

double OutsideBy(const Thruster& t, double a) {
  if (DirectionAllowed(t, a, 0.0)) return 0.0;
  double lo = 0.0, hi = 3.2;
  if (!DirectionAllowed(t, a, hi)) return hi;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (DirectionAllowed(t, a, mid) ? hi : lo) = mid;
  }
  return hi;
}

// The grid box's per-axis scale S_a (as the runtime's inv_scale).
struct Scale {
  double inv[3];
  explicit Scale(const TableView& v) : inv{v.inv_scale(0), v.inv_scale(1), v.inv_scale(2)} {}
  double Norm(const double* x) const {
    double s = 0.0;
    for (int a = 0; a < 3; ++a) s += (x[a] * inv[a]) * (x[a] * inv[a]);
    return std::sqrt(s);
  }
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// A demand uniform in `reach` x the grid box of the set's first table.
void Draw(Random& rng, const Table& t, double reach, double tau[3]) {
  const double lo[3] = {t.axis_x.front(), t.axis_y.front(), t.axis_n.front()};
  const double hi[3] = {t.axis_x.back(), t.axis_y.back(), t.axis_n.back()};
  for (int a = 0; a < 3; ++a) tau[a] = reach * rng.Uniform(lo[a], hi[a]);
}

}  // namespace

bool SetCheckReport::pass() const {
  for (const CheckReport& r : tables) {
    if (!r.pass()) return false;
  }
  return set.pass();
}

std::string SetCheckReport::ToText() const {
  std::ostringstream s;
  for (size_t k = 0; k < tables.size(); ++k) {
    s << "table " << k << ":\n" << tables[k].ToText();
  }
  s << "set:\n" << set.ToText();
  if (!by_magnitude.empty()) {
    s.precision(3);
    s << "sub-optimality against the enumerated exact optimum (J_set / J_opt - 1), per magnitude of tau:\n"
      << "  magnitude  samples  saturated  mean      p99       max     | hysteresis " << hysteresis
      << ": mean      p99       max       switches (h=0 / h)\n";
    for (const SetMagnitudeRow& r : by_magnitude) {
      s << "  " << r.magnitude << "  " << r.samples << "  " << r.saturated << "  " << r.mean << "  " << r.p99 << "  "
        << r.max << "  |  " << r.hysteresis_mean << "  " << r.hysteresis_p99 << "  " << r.hysteresis_max << "  "
        << r.switches_stateless << " / " << r.switches_hysteresis << "\n";
    }
  }
  s << (pass() ? "set OK\n" : "set FAILED the check\n");
  return s.str();
}

std::string SetCheckReport::ToJson() const {
  nlohmann::ordered_json j;
  j["pass"] = pass();
  j["tables"] = nlohmann::ordered_json::array();
  for (const CheckReport& r : tables) j["tables"].push_back(nlohmann::ordered_json::parse(r.ToJson()));
  j["set"] = nlohmann::ordered_json::parse(set.ToJson());
  j["hysteresis"] = hysteresis;
  j["by_magnitude"] = nlohmann::ordered_json::array();
  for (const SetMagnitudeRow& r : by_magnitude) {
    j["by_magnitude"].push_back({{"magnitude", r.magnitude}, {"samples", r.samples}, {"saturated", r.saturated},
                                 {"suboptimality_mean", r.mean}, {"suboptimality_p99", r.p99}, {"suboptimality_max", r.max},
                                 {"hysteresis_mean", r.hysteresis_mean}, {"hysteresis_p99", r.hysteresis_p99},
                                 {"hysteresis_max", r.hysteresis_max}, {"bound_excess", r.bound_excess},
                                 {"switches_stateless", r.switches_stateless},
                                 {"switches_hysteresis", r.switches_hysteresis}});
  }
  return j.dump(2);
}

SetCheckReport CheckTableSet(const TableSet& set, const SetCheckOptions& o) {
  SetCheckReport rep;
  rep.hysteresis = o.hysteresis;
  for (size_t k = 0; k < set.tables.size(); ++k) {
    rep.tables.push_back(CheckTable(set.tables[k], o.table_samples, o.seed + k));
  }
  const int n = set.thrusters();
  // Stored nodes: each pieced unit's direction (its piece's mount plus the node's angle) in its
  // own allowed arcs.
  // How far a stored force is outside its arcs, as a force: |T| sin(angle outside), the half-plane
  // violation, relative to the table's thrust scale (as the feasibility item measures). An angle
  // alone is ill-posed where T~ is round-off (an idle unit): there it is reported, not gated.
  double node_outside = 0.0, worst_angle = 0.0, worst_angle_thrust = 0.0;
  long node_commands = 0;
  for (const Table& t : set.tables) {
    const double thrust_scale = std::max({std::fabs(t.axis_x.front()), t.axis_x.back(), std::fabs(t.axis_y.front()), t.axis_y.back()});
    for (long q = 0; q < t.nodes(); ++q) {
      // An infeasible node (a direction this combination's pieces cannot produce) holds the least
      // violation, not an allocation: its cells answer "infeasible", which the set takes last.
      if (t.status[static_cast<size_t>(q)] == static_cast<std::int8_t>(NodeStatus::kInfeasible)) continue;
      for (int i = 0; i < n; ++i) {
        const Thruster& own = set.layout.thrusters[static_cast<size_t>(i)];
        if (!own.pieced()) continue;
        const double tx = t.T[static_cast<size_t>(q * 2 * n + 2 * i)];
        const double ty = t.T[static_cast<size_t>(q * 2 * n + 2 * i + 1)];
        const double thrust = std::hypot(tx, ty);
        if (!(thrust > 0.0)) continue;  // no thrust: no direction
        ++node_commands;
        const double angle = OutsideBy(own, t.mount_angle[static_cast<size_t>(i)] + std::atan2(ty, tx));
        node_outside = std::max(node_outside, thrust * std::sin(std::min(angle, kHalfPi)) / thrust_scale);
        if (angle > worst_angle) {
          worst_angle = angle;
          worst_angle_thrust = thrust / thrust_scale;
        }
      }
    }
  }
  {
    std::ostringstream d;
    d.precision(3);
    d << node_commands << " commands of pieced units; worst angle outside " << worst_angle << " rad, at a thrust of "
      << worst_angle_thrust << " of the thrust scale";
    rep.set.items.push_back(Item("stored node commands inside their unit's allowed set (|T| sin(angle outside) / thrust scale)",
                                 node_outside, kNodeZoneRoundOff, d.str()));
  }

  // Sampled demands through the set's allocator, as a series (the hysteresis carries).
  const std::unique_ptr<TableSetRuntime> runtime = set.Runtime();
  CombinationOptions copt;
  copt.hysteresis = o.hysteresis;
  TableSetCheck sc;
  CombinationAllocator alloc(runtime->data, copt, &sc);
  if (!alloc.ready()) {
    rep.set.items.push_back({"set valid for the runtime", false, 1.0, 0.0, ToString(sc.error)});
    return rep;
  }
  const Scale scale(alloc.table_allocator(0).view());
  Random rng(o.seed);
  double outside = 0.0, tunnel_ty = 0.0, excess = 0.0, force_error = 0.0;
  long ok = 0, saturated = 0;
  ThrusterCommand cmd[kMaxThrusters];
  for (long q = 0; q < o.samples; ++q) {
    double tau[3];
    Draw(rng, set.tables.front(), o.reach, tau);
    double produced[3];
    const AllocStatus st = alloc.Allocate(tau, cmd, produced);
    if (st == AllocStatus::kOk) {
      ++ok;
      const double diff[3] = {produced[0] - tau[0], produced[1] - tau[1], produced[2] - tau[2]};
      const double norm = scale.Norm(tau);
      if (norm > 0.0) force_error = std::max(force_error, scale.Norm(diff) / norm);
    }
    if (st == AllocStatus::kSaturated) ++saturated;
    for (int i = 0; i < n; ++i) {
      const Thruster& own = set.layout.thrusters[static_cast<size_t>(i)];
      if (own.fixed_axis()) {
        tunnel_ty = std::max(tunnel_ty, std::fabs(cmd[i].ty));
      } else if (!cmd[i].held && cmd[i].thrust > 0.0) {
        outside = std::max(outside, OutsideBy(own, own.mount_angle + std::atan2(cmd[i].ty, cmd[i].tx)));
      }
      if (own.limited()) {
        const double limit = own.fixed_axis() && cmd[i].thrust < 0.0 ? own.max_reverse_thrust : own.max_thrust;
        excess = std::max(excess, std::fabs(cmd[i].thrust) / limit - 1.0);
      }
    }
  }
  std::ostringstream d;
  d << o.samples << " demands up to " << o.reach << " x the grid box (" << ok << " ok, " << saturated
    << " saturated), hysteresis " << o.hysteresis << ", seed " << o.seed << "; " << alloc.switches() << " switches";
  rep.set.items.push_back(Item("sampled commands inside their unit's allowed set (rad outside, worst)", outside,
                               kZoneRoundOff, d.str()));
  rep.set.items.push_back(Item("tunnels' T~y (exactly 0)", tunnel_ty, 0.0));
  rep.set.items.push_back(Item("thrust limits (worst T / T_max - 1)", std::max(0.0, excess), 1e-12));
  rep.set.items.push_back(Item("force error where ok (relative, per-axis scaled)", force_error, kSetForceTolerance));
  return rep;
}

void MeasureSetOptimality(const TableSet& set, const std::vector<double>& magnitudes, long samples, std::uint64_t seed,
                          double hysteresis, SetCheckReport* report) {
  const int n = set.thrusters();
  std::vector<double> w, s;
  for (const Thruster& t : set.layout.thrusters) {
    w.push_back(t.weight);
    s.push_back(t.swing_weight);
  }
  const std::unique_ptr<TableSetRuntime> runtime = set.Runtime();
  report->hysteresis = hysteresis;
  const TableView first = TableView::Create(runtime->data.tables[0]);
  const double inv[3] = {first.inv_scale(0), first.inv_scale(1), first.inv_scale(2)};
  // The exact reference: every enumerated combination, pruned ones included.
  ExactEnumeration exact(set.layout, inv);
  double worst_excess = -1.0;
  for (double m : magnitudes) {
    CombinationOptions stateless;
    stateless.hysteresis = 0.0;
    CombinationOptions with;
    with.hysteresis = hysteresis;
    CombinationAllocator a0(runtime->data, stateless);
    CombinationAllocator ah(runtime->data, with);
    SetMagnitudeRow row;
    row.magnitude = m;
    row.bound_excess = -1.0;
    std::vector<double> sub0, subh;
    Random rng(seed + static_cast<std::uint64_t>(1000 * m));
    ThrusterCommand c0[kMaxThrusters], ch[kMaxThrusters];
    for (long q = 0; q < samples; ++q) {
      double tau[3];
      Draw(rng, set.tables.front(), m, tau);
      const AllocStatus s0 = a0.Allocate(tau, c0);
      const AllocStatus sh = ah.Allocate(tau, ch);
      const ExactEnumeration::Answer opt = exact.Solve(tau);
      const double best = opt.combination >= 0 && opt.exact ? opt.objective : -1.0;
      if (best < 0.0 || s0 != AllocStatus::kOk || sh != AllocStatus::kOk) {
        ++row.saturated;
        continue;
      }
      ++row.samples;
      double own0[2 * kMaxThrusters], ownh[2 * kMaxThrusters];
      for (int i = 0; i < n; ++i) {
        own0[2 * i] = c0[i].tx, own0[2 * i + 1] = c0[i].ty;
        ownh[2 * i] = ch[i].tx, ownh[2 * i + 1] = ch[i].ty;
      }
      const double j0 = SetObjective(own0, n, w.data(), s.data());
      const double jh = SetObjective(ownh, n, w.data(), s.data());
      const double floor = 1e-300;
      sub0.push_back(std::max(0.0, j0 / std::max(best, floor) - 1.0));
      subh.push_back(std::max(0.0, jh / std::max(best, floor) - 1.0));
      if (j0 > 0.0) row.bound_excess = std::max(row.bound_excess, jh / j0 - 1.0 / (1.0 - hysteresis));
    }
    row.mean = Mean(sub0);
    row.p99 = Percentile(sub0, 0.99);
    row.max = sub0.empty() ? 0.0 : *std::max_element(sub0.begin(), sub0.end());
    row.hysteresis_mean = Mean(subh);
    row.hysteresis_p99 = Percentile(subh, 0.99);
    row.hysteresis_max = subh.empty() ? 0.0 : *std::max_element(subh.begin(), subh.end());
    row.switches_stateless = a0.switches();
    row.switches_hysteresis = ah.switches();
    worst_excess = std::max(worst_excess, row.bound_excess);
    report->by_magnitude.push_back(row);
  }
  // J_h <= J_0 / (1 - h) wherever both are exact: the hysteresis costs at most its margin (a
  // relative round-off of 1e-12 allowed).
  report->set.items.push_back(Item("hysteresis bound J_h / J_0 - 1/(1-h) (worst; <= 0 holds)", worst_excess, 1e-12));
}

}  // namespace thrustlut

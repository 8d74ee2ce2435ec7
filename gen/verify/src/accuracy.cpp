#include "thrustlut/accuracy.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "thrustlut/allocator.hpp"
#include "thrustlut/least_squares.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/scales.hpp"

namespace thrustlut {

namespace {

struct Summary {
  double mean = 0.0, p99 = 0.0, max = 0.0;
};

Summary Summarise(const std::vector<double>& v) {
  Summary out;
  if (v.empty()) return out;
  double sum = 0.0;
  for (double x : v) sum += x;
  out.mean = sum / static_cast<double>(v.size());
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(std::ceil(0.99 * sorted.size())) - 1);
  out.p99 = sorted[k];
  out.max = sorted.back();
  return out;
}

}  // namespace

AccuracyReport EvaluateAccuracy(const Table& table, const AccuracyOptions& options) {
  AccuracyReport rep;
  rep.samples = options.samples;
  rep.seed = options.seed;
  rep.limited = table.layout.limited();
  rep.tunnels = table.layout.tunnels();
  AllocationModel model(table.layout, table.P, table.V2);
  // The reference is the exact optimum of the table's own objective: sum w |T~ - b B|^2 with the
  // weights and, for a biased table, the runtime's default level b (the layout's). The power
  // objective's tables are compared with the quadratic optimum in |T~|^2 (its exact reference is
  // not a QP; tests/power_test.cpp certifies those nodes by their KKT conditions instead).
  const bool power = table.layout.objective.kind == ObjectiveKind::kPower;
  if (!table.bias_pattern.empty()) {
    model.SetBias(table.layout.objective.bias *
                  Eigen::Map<const Eigen::VectorXd>(table.bias_pattern.data(), static_cast<long>(table.bias_pattern.size())));
  }
  const auto objective = [&](const Eigen::VectorXd& t) { return power ? t.squaredNorm() : model.Objective(t); };
  rep.objective_text = power ? "|T|^2" : !table.bias_pattern.empty() ? "sum w |T - b B|^2" : table.layout.weighted() ? "sum w |T|^2" : "|T|^2";
  TableCheck check;
  const TableView view = TableView::Create(table.Data(), &check);
  if (!check.ok()) throw InputError(std::string("table is invalid: ") + check.field + ": " + ToString(check.error));
  Allocator allocator(view);
  NodeSolver exact(model, SolverKind::kActiveSet, table.layout.saturation);
  Random rng(options.seed);
  const int n = table.thrusters();
  std::vector<double> subopt, sat_error, sat_angle, sat_miss;
  const bool least_squares = table.layout.saturation == SaturationPolicy::kLeastSquares;
  const Eigen::Vector3d metric = least_squares ? LeastSquaresMetric(model) : Eigen::Vector3d::Ones();
  const double metric_size = least_squares ? LeastSquaresSize(model) : 1.0;
  subopt.reserve(static_cast<size_t>(options.samples));
  rep.max_sector_violation = -INFINITY;
  rep.max_thrust_excess = rep.limited ? -INFINITY : 0.0;
  ThrusterCommand cmd[kMaxThrusters];
  qp::ActiveSet previous;
  // The grid box (a shell table stores its layout's box in its axes too).
  const double lo[3] = {table.axis_x.front(), table.axis_y.front(), table.axis_n.front()};
  const double hi[3] = {table.axis_x.back(), table.axis_y.back(), table.axis_n.back()};
  rep.grid_kind = ToString(table.layout.grid.kind);
  // Force errors and directions are measured in units of the table's scales (docs/allocation.md#scales):
  // (X, Y, N) mixes force and moment, and these figures must not depend on the layout's units.
  const Scales scales = ScalesOf(table);
  for (long s = 0; s < options.samples; ++s) {
    const double widen = 1.0 + options.outside;
    const double tau[3] = {rng.Uniform(lo[0], hi[0]) * widen, rng.Uniform(lo[1], hi[1]) * widen,
                           rng.Uniform(lo[2], hi[2]) * widen};
    double produced[3];
    const AllocStatus st = allocator.Allocate(tau, cmd, produced);
    if (st == AllocStatus::kInfeasible) ++rep.infeasible;
    if (st == AllocStatus::kSaturated) ++rep.saturated;
    Eigen::VectorXd t(2 * n);
    for (int i = 0; i < n; ++i) {
      t(2 * i) = cmd[i].tx;
      t(2 * i + 1) = cmd[i].ty;
      const Thruster& th = table.layout.thrusters[static_cast<size_t>(i)];
      if (rep.limited && th.limited()) {
        // A tunnel's thrust is signed: its reverse rating bounds it below.
        const bool reverse = th.fixed_axis() && cmd[i].thrust < 0.0;
        const double limit = reverse ? th.max_reverse_thrust : table.max_thrust[static_cast<size_t>(i)];
        rep.max_thrust_excess = std::max(rep.max_thrust_excess, (std::fabs(cmd[i].thrust) - limit) / limit);
      }
      if (th.fixed_axis()) rep.max_tunnel_across = std::max(rep.max_tunnel_across, std::fabs(cmd[i].ty));
    }
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    const double norm = scales.Norm(tv);
    const Eigen::Vector3d made = table.A * t;
    rep.produced_report_error =
        std::max(rep.produced_report_error, scales.Force(made - Eigen::Vector3d(produced[0], produced[1], produced[2])));
    const bool exact_force = st == AllocStatus::kOk || st == AllocStatus::kScaled;
    if (norm > 0.0 && exact_force) rep.max_force_error = std::max(rep.max_force_error, scales.Norm(made - tv) / norm);
    const Eigen::VectorXd g = table.G * t - table.h;
    rep.max_halfplane_violation = std::max(rep.max_halfplane_violation, g.maxCoeff() / scales.thrust);
    for (int i = 0; i < n; ++i) {
      rep.max_sector_violation =
          std::max(rep.max_sector_violation, std::fabs(cmd[i].theta) - table.max_swing[static_cast<size_t>(i)]);
    }
    if (st == AllocStatus::kInfeasible) continue;
    const NodeSolution opt = exact.SolveWarm(tv, &previous, 1);
    previous = opt.active;
    if (opt.status == NodeStatus::kSaturated) ++rep.exact_saturated;
    if (st == AllocStatus::kSaturated || opt.status == NodeStatus::kSaturated) {
      const double target_norm = std::max(scales.Norm(opt.target), 1e-300);
      sat_error.push_back(scales.Norm(made - opt.target) / target_norm);
      const qp::Problem shrunk(model, (1.0 - kBeyondCapacityMargin) * made);
      if (qp::SolveDual(shrunk).outcome != qp::Outcome::kOptimal) ++rep.saturated_beyond_capacity;
      if (least_squares) {
        // How much further from tau the produced force is than the nearest attainable force
        // (docs/allocation.md#least-squares-saturation), in the policy's metric over its size.
        sat_miss.push_back((metric.cwiseProduct(tv - made).norm() - metric.cwiseProduct(tv - opt.target).norm()) /
                           metric_size);
      }
      if (table.layout.saturation == SaturationPolicy::kDirection && made.norm() > 0.0 && norm > 0.0) {
        const double cosine =
            std::clamp(scales.Scaled(made).dot(scales.Scaled(tv)) / (scales.Norm(made) * norm), -1.0, 1.0);
        sat_angle.push_back(std::acos(cosine));
      }
      continue;
    }
    const double t_opt = objective(model.Thrust(opt.target, Eigen::VectorXd(opt.c)));
    const double t_lut = objective(t);
    if (t_opt > 0.0) subopt.push_back((t_lut - t_opt) / t_opt);
  }
  const Summary so = Summarise(subopt);
  rep.suboptimality_mean = so.mean;
  rep.suboptimality_p99 = so.p99;
  rep.suboptimality_max = so.max;
  const Summary se = Summarise(sat_error);
  rep.saturated_force_error_mean = se.mean;
  rep.saturated_force_error_p99 = se.p99;
  rep.saturated_force_error_max = se.max;
  const Summary sm = Summarise(sat_miss);
  rep.least_squares = least_squares;
  rep.saturated_miss_excess_mean = sm.mean;
  rep.saturated_miss_excess_p99 = sm.p99;
  rep.saturated_miss_excess_max = sm.max;
  const Summary sa = Summarise(sat_angle);
  rep.saturated_angle_mean = sa.mean;
  rep.saturated_angle_max = sa.max;
  rep.saturated_angle_p99 = sa.p99;

  // Per magnitude: the same comparison at tau = magnitude x (uniform in the box).
  for (size_t q = 0; q < options.magnitudes.size(); ++q) {
    MagnitudeRow row;
    row.magnitude = options.magnitudes[q];
    Random r2(options.seed + 1000 + q);
    Allocator a2(view);
    std::vector<double> sub;
    qp::ActiveSet prev;
    for (long s = 0; s < options.samples; ++s) {
      const double tau[3] = {row.magnitude * r2.Uniform(lo[0], hi[0]), row.magnitude * r2.Uniform(lo[1], hi[1]),
                             row.magnitude * r2.Uniform(lo[2], hi[2])};
      const AllocStatus st = a2.Allocate(tau, cmd);
      if (st == AllocStatus::kSaturated) ++row.saturated;
      if (st != AllocStatus::kOk && st != AllocStatus::kScaled) continue;
      Eigen::VectorXd t(2 * n);
      for (int i = 0; i < n; ++i) {
        t(2 * i) = cmd[i].tx;
        t(2 * i + 1) = cmd[i].ty;
      }
      const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
      if (tv.norm() > 0.0) {
        row.max_force_error = std::max(row.max_force_error, scales.Norm(table.A * t - tv) / scales.Norm(tv));
      }
      const NodeSolution opt = exact.SolveWarm(tv, &prev, 1);
      prev = opt.active;
      if (opt.status != NodeStatus::kOptimal) continue;
      const double t_opt = objective(model.Thrust(opt.target, Eigen::VectorXd(opt.c)));
      if (t_opt > 0.0) sub.push_back((objective(t) - t_opt) / t_opt);
    }
    row.samples = static_cast<long>(sub.size());
    const Summary m = Summarise(sub);
    row.suboptimality_mean = m.mean;
    row.suboptimality_p99 = m.p99;
    row.suboptimality_max = m.max;
    rep.by_magnitude.push_back(row);
  }
  return rep;
}

std::string AccuracyReport::ToJson() const {
  nlohmann::ordered_json j;
  j["samples"] = samples;
  j["seed"] = seed;
  j["objective"] = objective_text;
  j["suboptimality"] = {{"mean", suboptimality_mean}, {"p99", suboptimality_p99}, {"max", suboptimality_max}};
  j["max_relative_force_error"] = max_force_error;
  j["max_sector_violation_rad"] = max_sector_violation;
  if (tunnels > 0) j["max_tunnel_across"] = max_tunnel_across;
  j["max_halfplane_violation"] = max_halfplane_violation;
  j["infeasible_samples"] = infeasible;
  j["max_produced_report_error"] = produced_report_error;
  j["grid_kind"] = grid_kind;
  j["by_magnitude"] = nlohmann::ordered_json::array();
  for (const MagnitudeRow& r : by_magnitude) {
    j["by_magnitude"].push_back({{"magnitude", r.magnitude}, {"samples", r.samples}, {"saturated", r.saturated},
                                 {"suboptimality", {{"mean", r.suboptimality_mean}, {"p99", r.suboptimality_p99},
                                                    {"max", r.suboptimality_max}}},
                                 {"max_relative_force_error", r.max_force_error}});
  }
  if (limited) {
    j["saturation"] = {{"table_saturated_samples", saturated},
                       {"exact_saturated_samples", exact_saturated},
                       {"saturated_fraction", samples > 0 ? static_cast<double>(saturated) / samples : 0.0},
                       {"max_thrust_excess", max_thrust_excess},
                       {"force_error", {{"mean", saturated_force_error_mean}, {"p99", saturated_force_error_p99},
                                        {"max", saturated_force_error_max}}},
                       {"angle_rad", {{"mean", saturated_angle_mean}, {"p99", saturated_angle_p99}, {"max", saturated_angle_max}}},
                       {"beyond_capacity_samples", saturated_beyond_capacity}};
    if (least_squares) {
      j["saturation"]["miss_excess"] = {{"mean", saturated_miss_excess_mean}, {"p99", saturated_miss_excess_p99},
                                        {"max", saturated_miss_excess_max}};
    }
  }
  return j.dump(2);
}

std::string AccuracyReport::ToText() const {
  std::ostringstream s;
  s.precision(3);
  s << "accuracy: " << samples << " random tau in the grid box (seed " << seed << "), " << grid_kind
    << " table vs exact QP\n";
  s << "  sub-optimality   mean " << suboptimality_mean << ", p99 " << suboptimality_p99 << ", max "
    << suboptimality_max << "   ((J_lut - J_opt) / J_opt, J = " << objective_text << ")\n";
  s << "  force error      max " << max_force_error << "   (|A T - tau|_F / |tau|_F, in units of the axes' scales)\n";
  s << "  sector           max |theta| - theta_bar = " << max_sector_violation << " rad   (negative: always inside)\n";
  if (tunnels > 0) {
    s << "  tunnels          max |T~y| = " << max_tunnel_across << (max_tunnel_across == 0.0 ? "   (exactly 0)\n" : "   (NOT 0)\n");
  }
  s << "  half-planes      max (G T - h)_i / T_scale = " << max_halfplane_violation << "\n";
  if (infeasible > 0) s << "  infeasible       " << infeasible << " samples touched infeasible nodes\n";
  if (!by_magnitude.empty()) {
    s << "  per magnitude    tau = m x (uniform in the box), " << samples << " each (sub-optimality of exact-force samples):\n";
    for (const MagnitudeRow& r : by_magnitude) {
      s << "    m = " << std::setw(6) << r.magnitude << ":  mean " << std::setw(9) << r.suboptimality_mean << "  p99 "
        << std::setw(9) << r.suboptimality_p99 << "  max " << std::setw(9) << r.suboptimality_max << "  force "
        << std::setw(9) << r.max_force_error;
      if (r.saturated > 0) s << "  (" << r.saturated << " saturated)";
      s << "\n";
    }
  }
  if (limited) {
    s << "  saturation       " << saturated << " of " << samples << " samples saturated by the table ("
      << (samples > 0 ? 100.0 * saturated / samples : 0.0) << " %), " << exact_saturated
      << " beyond the attainable set\n";
    s << "  thrust limit     max (T - T_max) / T_max = " << max_thrust_excess
      << (max_thrust_excess <= 0.0 ? "   (<= 0: never above)\n" : "   (ABOVE the limit)\n");
    s << "  saturated force  |produced - exact policy|_F / |exact|_F: mean " << saturated_force_error_mean << ", p99 "
      << saturated_force_error_p99 << ", max " << saturated_force_error_max << "\n";
    s << "  beyond capacity  " << saturated_beyond_capacity
      << " saturated samples produce an unattainable force (exact dual method, shrunk by 1e-9)\n";
    if (saturated_angle_max > 0.0 || saturated_angle_mean > 0.0) {
      s << "  saturated angle  produced vs demanded direction: mean " << saturated_angle_mean << " rad, p99 "
        << saturated_angle_p99 << " rad, max " << saturated_angle_max << " rad\n";
    } else if (least_squares) {
      s << "  saturated angle  not measured (least-squares: the nearest force, not along the demand)\n";
    } else {
      s << "  saturated angle  not measured (yaw-first keeps N, not the direction)\n";
    }
    if (least_squares) {
      s << "  saturated miss   (|M (tau - produced)| - |M (tau - nearest)|) / max w: mean " << saturated_miss_excess_mean
        << ", p99 " << saturated_miss_excess_p99 << ", max " << saturated_miss_excess_max << "\n";
    }
  }
  return s.str();
}

}  // namespace thrustlut

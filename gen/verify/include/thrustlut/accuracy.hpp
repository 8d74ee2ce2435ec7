// Table accuracy: the runtime's allocation from a table against the exact online QP (issue 3 §3).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "thrustlut/table.hpp"

namespace thrustlut {

struct AccuracyOptions {
  long samples = 10000;     ///< random tau, uniform in the grid box
  std::uint64_t seed = 1;   ///< fixed seed: the same report every run
  double outside = 0.0;     ///< > 0: also sample tau up to (1 + outside) x the box (scaled / saturated path)
  /// Magnitudes (fractions of the box) of the per-magnitude rows, `samples` each.
  std::vector<double> magnitudes = {1.0, 0.1, 0.01, 0.001, 3.0};
};

/// Accuracy of the samples drawn at one magnitude: tau = magnitude x (uniform in the grid box).
struct MagnitudeRow {
  double magnitude = 1.0;   ///< fraction of the box (1 = the box itself, > 1 beyond it)
  long samples = 0;         ///< samples with an exact-force status (ok, scaled) that were compared
  long saturated = 0;       ///< samples the table saturated (not in the sub-optimality figures)
  double suboptimality_mean = 0.0, suboptimality_p99 = 0.0, suboptimality_max = 0.0;
  double max_force_error = 0.0;
};

/// Relative shrink before a saturated sample's produced force is tested for attainability: the
/// produced force is A~ T~ of commands feasible to round-off (~1e-16), so 1e-9 leaves a wide margin.
inline constexpr double kBeyondCapacityMargin = 1e-9;

struct AccuracyReport {
  long samples = 0;
  std::uint64_t seed = 0;
  /// The objective J the sub-optimality is measured in: the table's own (sum w |T~ - b B|^2 with
  /// its weights and, biased, its default run-time level b), |T~|^2 for power tables.
  std::string objective_text = "|T|^2";
  /// Relative sub-optimality (J_lut - J_opt) / J_opt over the samples.
  double suboptimality_mean = 0.0;
  double suboptimality_p99 = 0.0;
  double suboptimality_max = 0.0;
  double max_force_error = 0.0;      ///< max |A T_lut - tau|_F / |tau|_F (Scales::Norm: per-axis scaled)
  double max_sector_violation = 0.0;     ///< max over thrusters of |theta_cmd| - theta_bar, rad
  int tunnels = 0;                       ///< tunnel thrusters in the layout
  double max_tunnel_across = 0.0;        ///< max over samples and tunnels of |T~y| (must be exactly 0)
  double max_halfplane_violation = 0.0;  ///< max (G T~_lut - h)_i / Scales::thrust: the raw force's feasibility
  long infeasible = 0;               ///< samples whose cell touched an infeasible node
  // Layouts with thrust limits:
  bool limited = false;
  long saturated = 0;                ///< samples the table reported saturated
  long exact_saturated = 0;          ///< samples beyond the attainable set (the exact policy saturates)
  double max_thrust_excess = 0.0;    ///< max over samples and limited thrusters of (T_i - T_max) / T_max
  /// Saturated samples: |produced - exact policy target| / |exact target| (mean, p99, max).
  double saturated_force_error_mean = 0.0;
  double saturated_force_error_p99 = 0.0;
  double saturated_force_error_max = 0.0;
  /// Saturated samples, least-squares policy: how much further from tau the produced force is than
  /// the nearest attainable force, (|M (tau - produced)| - |M (tau - nearest)|) / max w (mean, p99, max).
  bool least_squares = false;
  double saturated_miss_excess_mean = 0.0;
  double saturated_miss_excess_p99 = 0.0;
  double saturated_miss_excess_max = 0.0;
  /// Saturated samples, direction policy: angle between produced and demanded force, rad (max).
  double saturated_angle_max = 0.0;
  double saturated_angle_mean = 0.0;
  double saturated_angle_p99 = 0.0;
  /// Saturated samples whose produced force, shrunk by kBeyondCapacityMargin, the exact dual
  /// method proves unattainable: a force beyond capacity (0 when the table stays on the attainable side).
  long saturated_beyond_capacity = 0;
  /// max |produced - A~ T~ of the commands| / max(1, |tau|): the reported force is what is produced.
  double produced_report_error = 0.0;
  /// Sub-optimality per magnitude of tau (AccuracyOptions::magnitudes), so that no average over the
  /// box's volume hides the small demands where a DP vessel lives.
  std::vector<MagnitudeRow> by_magnitude;
  std::string grid_kind = "box";
  std::string ToJson() const;
  std::string ToText() const;
};

/// Deterministic uniform doubles in [0, 1) from a 64-bit seed (SplitMix64): the same numbers on
/// every platform, unlike std::uniform_real_distribution.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  std::uint64_t state_;
};

/// Evaluates the table against the exact QP solved with the table's own P and V2.
AccuracyReport EvaluateAccuracy(const Table& table, const AccuracyOptions& options);

}  // namespace thrustlut

// thrustlut runtime: tau = (X, Y, N) -> one command per azimuth thruster, from a table.
//
// A format-v2 table stores the optimal mounting-frame forces T~ at every grid node
// (docs/allocation.md). Inside the grid box T~(tau) is the trilinear blend of the cell's eight nodes.
// Why that is exact and feasible (docs/allocation.md#interpolation):
//   - each thruster's allowed set (sector, or sector within its inscribed thrust polygon) is convex
//     and the same for every tau, and trilinear weights are >= 0 and sum to 1, so the blend of
//     feasible nodes is feasible: sectors and thrust limits hold everywhere, not just at nodes;
//   - trilinear weights reproduce affine functions (sum_k w_k tau_k = tau), and A~ is linear, so in a
//     cell whose nodes all hold their own tau exactly, A~ T~(tau) = tau: the force is exact.
// A cell touching a saturated node produces the blend of the nodes' targets instead (status
// kSaturated, the force actually produced is reported). Outside the box a table without thrust
// limits scales tau in and T~ back (the optimum is homogeneous: still exact, status kScaled); a
// limited table brings tau into the box by its saturation policy (status kSaturated). A cell
// touching an infeasible node (a table built with --allow-infeasible) blends forces outside their
// sectors: each is projected into its sector (status kInfeasible). Whatever the status, `produced`
// is the force the returned thrusts and angles give.
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "thrustlut/capacity_shells.hpp"
#include "thrustlut/command_projection.hpp"
#include "thrustlut/table_view.hpp"

namespace thrustlut {

/// Outcome of one allocation call.
enum class AllocStatus : std::int8_t {
  kOk = 0,          ///< tau inside the grid box, interpolated between optimal nodes: force exact
  kScaled = 1,      ///< table without thrust limits, tau outside the box: scaled in, interpolated,
                    ///< scaled back (still exact)
  kInvalid = 2,     ///< tau had a NaN or infinity, or a command or the produced force would not
                    ///< be finite (a tau, or a table, beyond double's range): zero thrust, angles held
  kInfeasible = 3,  ///< a table node used by this call is infeasible: each force outside its sector
                    ///< (or rating) was projected into it, so the force is not exact (`produced`
                    ///< is what the commands give)
  kSaturated = 4,   ///< tau beyond what the thrusters can give (a saturated node was used, or a
                    ///< limited table's tau was outside the box): every limit held, the force
                    ///< produced is the policy's best, reported in `produced`
  kDeadband = 5,    ///< force exact but for thrusters below their idle_thrust (or held idle beyond
                    ///< round-off), which were commanded zero: the produced force differs from tau
                    ///< by at most the sum of those thrusts (reported in `produced`)
};

/// Status as the word used in CSV and JSON outputs. Never throws, does not allocate.
constexpr const char* ToString(AllocStatus s) noexcept {
  switch (s) {
    case AllocStatus::kOk: return "ok";
    case AllocStatus::kScaled: return "scaled";
    case AllocStatus::kInvalid: return "invalid";
    case AllocStatus::kInfeasible: return "infeasible";
    case AllocStatus::kSaturated: return "saturated";
    case AllocStatus::kDeadband: return "deadband";
  }
  return "unknown";
}

/// Command for one thruster.
struct ThrusterCommand {
  double tx = 0.0;       ///< mounting-frame force component along the mount direction, N
  double ty = 0.0;       ///< mounting-frame force component across it, N
  double thrust = 0.0;   ///< T = |T~|, N; a tunnel's is T~x with its sign (negative: reverse)
  double theta = 0.0;    ///< swing angle relative to the mount, rad, in [-theta_bar, theta_bar] (lut); 0 for a tunnel
  double azimuth = 0.0;  ///< absolute direction delta_0 + theta wrapped to (-pi, pi], rad
  double speed = 0.0;    ///< shaft speed n = sqrt(T / k), rev/s (k's unit decides); a tunnel's is signed,
                         ///< with T = k e n|n| in reverse (e its reverse_efficiency)
  bool held = false;     ///< true when the angle was held (idle thruster or invalid input); an
                         ///< azimuth's thrust, tx, ty are then 0 (its direction was round-off)
  bool idle = false;     ///< true when the thrust was below idle_thrust and commanded 0
};

/// Options of an Allocator.
struct AllocatorOptions {
  /// A thruster whose thrust is exactly 0 or below this fraction of the largest thrust in the same
  /// allocation keeps its last angle: its direction is round-off, not a command. Dimensionless.
  double idle_fraction = 1e-9;
  /// Absolute deadband for every thruster, force units: a thruster whose thrust is below
  /// max(this, its table idle_thrust) is commanded zero thrust and keeps its angle. Default 0 (none).
  double idle_thrust = 0.0;
  /// Bias-shell tables (a biased objective without thrust limits; docs/allocation.md#biased-tables):
  /// the bias level b, force units (the largest thrust of b B); kTableBias = the table's default
  /// level. Other tables hold their objective's level; setting one there makes the options invalid
  /// for them (Allocator::SetOptions returns false).
  double bias = kTableBias;
  /// Bias shells: the bias fades linearly from `bias` at tau = 0 to 0 at this cube norm of tau
  /// (max_a |tau_a| / S_a, the fraction of the table's grid scale), and is 0 beyond. 0 = no fade.
  double bias_fade = 0.0;
  static constexpr double kTableBias = -1.0;

  /// Checks every field; on failure *why names the field, its rule. Never throws.
  constexpr bool IsValid(const char** why = nullptr) const noexcept {
    if (!(idle_fraction >= 0.0 && idle_fraction < 1e-3)) {
      if (why != nullptr) *why = "idle_fraction must be in [0, 1e-3)";
      return false;
    }
    if (!(idle_thrust >= 0.0 && idle_thrust < 1e300)) {
      if (why != nullptr) *why = "idle_thrust must be finite and >= 0";
      return false;
    }
    if (!(bias == kTableBias || (bias >= 0.0 && bias < 1e300))) {
      if (why != nullptr) *why = "bias must be finite and >= 0 (or kTableBias, the table's level)";
      return false;
    }
    if (!(bias_fade >= 0.0 && bias_fade < 1e300)) {
      if (why != nullptr) *why = "bias_fade must be finite and >= 0 (0 = no fade)";
      return false;
    }
    return true;
  }

  /// IsValid, and a run-time bias only for a bias-shell table. Never throws.
  constexpr bool IsValidFor(const TableView& view, const char** why = nullptr) const noexcept {
    if (!IsValid(why)) return false;
    if (!view.bias_shells() && (bias != kTableBias || bias_fade != 0.0)) {
      if (why != nullptr) *why = "bias and bias_fade need a bias-shell table (objective biased, no thrust limits)";
      return false;
    }
    return true;
  }
};

/// Turns tau into thruster commands from a validated TableView. Holds per-thruster state (the last
/// commanded angle), so one allocator serves one control loop. Trivially copyable; every member
/// function never throws and does not allocate.
class Allocator {
 public:
  /// A box table blends a demand whose cube norm max_a |tau_a| / max(|min_a|, |max_a|) is below this
  /// at beta tau (beta = kSmallDemand / that norm) and divides by beta: the relative force error then
  /// has no floor at small demands (docs/allocation.md#small-demands). Only where the table's blend at
  /// tau = 0 is exactly the zero allocation (TableView::zero_at_origin()).
  static constexpr double kSmallDemand = 1e-3;

  /// An allocator with no table; ready() is false and Allocate() returns kInvalid.
  constexpr Allocator() noexcept = default;

  /// Binds to `view` (must outlive the allocator). All angles start at 0 (the mount direction).
  /// Invalid options are replaced by the defaults; check them with AllocatorOptions::IsValid.
  explicit Allocator(const TableView& view, const AllocatorOptions& options = {}) noexcept
      : view_(view), options_(options.IsValidFor(view) ? options : AllocatorOptions{}) {
    SyncBias();
  }

  constexpr bool ready() const noexcept { return view_.valid(); }
  constexpr const TableView& view() const noexcept { return view_; }
  constexpr int thrusters() const noexcept { return view_.thrusters(); }
  constexpr const AllocatorOptions& options() const noexcept { return options_; }
  /// Replaces the options (e.g. the run-time idle_thrust or bias level); options invalid for this
  /// table are ignored (returns false).
  bool SetOptions(const AllocatorOptions& options) noexcept {
    if (!options.IsValidFor(view_)) return false;
    options_ = options;
    SyncBias();
    return true;
  }
  /// Bias shells: the level at tau = 0 in force, units (before any fade); 0 for other tables.
  constexpr double bias() const noexcept { return bias_; }
  /// Bias shells: the level this allocator uses at demand tau (force units): bias(), faded by
  /// options().bias_fade; 0 for other tables. tau must be finite. What an online reference solves
  /// with to match the table.
  double BiasAt(const double tau[3]) const noexcept {
    double s = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double q = std::fabs(tau[a]) * view_.inv_scale(a);
      s = q > s ? q : s;
    }
    return FadedBias(s);
  }

  /// Last commanded swing angle of thruster i (rad, relative to the mount).
  constexpr double last_angle(int i) const noexcept { return last_angle_[i]; }
  /// Sets the held angles, e.g. to the measured ones at start-up. `angles` has thrusters() entries.
  void SetAngles(const double* angles) noexcept {
    for (int i = 0; i < thrusters(); ++i) last_angle_[i] = view_.fixed_axis(i) ? 0.0 : angles[i];
  }

  /// Table allocation: fills commands[0 .. thrusters()-1]. tau = {X, Y, N}. If `produced` is not
  /// null it receives A~ T~ of the commands (after any deadband, idle hold or projection): the force
  /// their thrusts and angles give, whatever the status; equal to tau to round-off when the status
  /// is kOk or kScaled, the policy's answer when kSaturated.
  AllocStatus Allocate(const double tau[3], ThrusterCommand* commands, double* produced = nullptr) noexcept {
    if (!ready() || !Finite3(tau)) {
      if (produced != nullptr) produced[0] = produced[1] = produced[2] = 0.0;
      return Invalid(commands);
    }
    double t[2 * kMaxThrusters];
    const AllocStatus status = Forces(tau, t);
    return Command(t, status, commands, produced);
  }

  /// The second half of Allocate: the table forces t (2 * thrusters() entries, from Forces) and
  /// the status Forces returned -> commands (sector clamp, deadband, idle hold) and, if `produced` is
  /// not null, the force they produce. Returns Allocate's status. A combination set's allocator
  /// (combination_allocator.hpp) looks up several tables and commands the chosen one's forces.
  AllocStatus Command(const double* t, AllocStatus forces_status, ThrusterCommand* commands,
                      double* produced = nullptr) noexcept {
    if (!ready()) {
      if (produced != nullptr) produced[0] = produced[1] = produced[2] = 0.0;
      return Invalid(commands);
    }
    AllocStatus status = forces_status;
    ForThrusters(view_.thrusters(), [&](auto tag) {
      constexpr int kN = decltype(tag)::value;
      double held[kN];
      for (int i = 0; i < kN; ++i) held[i] = last_angle_[i];
      const int converted = ConvertFixed<kN>(t, /*sector=*/true, commands);
      if ((converted & kZeroed) != 0 && (status == AllocStatus::kOk || status == AllocStatus::kScaled)) {
        status = AllocStatus::kDeadband;
      }
      // A force projected into its sector or rating is not the table's answer: on a valid table
      // only an infeasible node's least violation is (its status already says so).
      if ((converted & kProjected) != 0 && status != AllocStatus::kInvalid) status = AllocStatus::kInfeasible;
      double force[3] = {0.0, 0.0, 0.0};
      if (produced != nullptr) ProducedFixed<kN>(commands, force);
      if (status == AllocStatus::kInvalid || !FiniteFixed<kN>(commands, force)) {
        // A finite tau so large (or a table so extreme) that a command or the force overflows
        // double: nothing usable to command. The angles stay where they were.
        for (int i = 0; i < kN; ++i) last_angle_[i] = held[i];
        status = AllocStatus::kInvalid;
      }
      if (produced != nullptr) {
        for (int a = 0; a < 3; ++a) produced[a] = status == AllocStatus::kInvalid ? 0.0 : force[a];
      }
    });
    return status == AllocStatus::kInvalid ? Invalid(commands) : status;
  }

  /// Pseudoinverse allocation T~ = P tau (no sector, no thrust limit, paper 001 eq. (2) with c = 0)
  /// with the same command conversion; theta is in (-pi, pi]. Returns kOk or kInvalid.
  AllocStatus AllocatePinv(const double tau[3], ThrusterCommand* commands) noexcept {
    if (!ready() || !Finite3(tau)) return Invalid(commands);
    bool finite = true;
    ForThrusters(view_.thrusters(), [&](auto tag) {
      constexpr int kN = decltype(tag)::value;
      double t[2 * kN];
      double held[kN];
      for (int i = 0; i < kN; ++i) held[i] = last_angle_[i];
      PinvFixed<kN>(view_.data().P, tau, t);
      ConvertFixed<kN>(t, /*sector=*/false, commands);
      const double no_force[3] = {0.0, 0.0, 0.0};
      finite = FiniteFixed<kN>(commands, no_force);
      if (!finite) {
        for (int i = 0; i < kN; ++i) last_angle_[i] = held[i];
      }
    });
    return finite ? AllocStatus::kOk : Invalid(commands);
  }

  /// The mounting-frame forces T~(tau) the table gives (2 * thrusters() entries; interpolated, and
  /// scaled or saturated outside the box), before the command conversion. tau must be finite; a
  /// shell table returns kInvalid and zero forces when tau_a / S_a overflows double, and forces
  /// scaled beyond double's range are infinite (Allocate reports both as kInvalid).
  /// Does not change the allocator's state.
  AllocStatus Forces(const double tau[3], double* t) const noexcept {
    AllocStatus status = AllocStatus::kOk;
    ForThrusters(view_.thrusters(), [&](auto tag) { status = ForcesFixed<decltype(tag)::value>(tau, t); });
    return status;
  }

  /// Mounting-frame forces t = (T~1x, T~1y, ..., T~nx, T~ny) -> thrust, angle, azimuth, speed, with
  /// this allocator's idle hold (docs/allocation.md#thruster-command). With `sector`, theta is clamped into
  /// [-theta_bar, theta_bar]: round-off is removed, a force further out is projected onto the
  /// clamped direction, and a thrust beyond its rating is cut to it; without, theta is in (-pi, pi].
  /// Every command's tx, ty are the force its thrust and angle give (a held azimuth: zero). Used
  /// by Allocate(), AllocatePinv() and by external allocations (an online QP) for the same
  /// conversion. Returns true when the deadband or the idle hold zeroed a thruster that had thrust
  /// beyond round-off.
  bool ConvertThrust(const double* t, bool sector, ThrusterCommand* out) noexcept {
    bool zeroed = false;
    ForThrusters(view_.thrusters(), [&](auto tag) {
      zeroed = (ConvertFixed<decltype(tag)::value>(t, sector, out) & kZeroed) != 0;
    });
    return zeroed;
  }

  /// The forces t (2 * thrusters() entries) as Command turns them into commands, before the idle
  /// hold and the deadband: a force outside its sector projected into it, a thrust beyond its
  /// rating cut to it (ConvertThrust with the clamp). What a combination set scores an infeasible
  /// answer by. Does not change the allocator's state.
  void ProjectedForces(const double* t, double* out) const noexcept {
    ForThrusters(view_.thrusters(), [&](auto tag) {
      constexpr int kN = decltype(tag)::value;
      double fx[kN], fy[kN], thrust[kN], theta[kN];
      command::Project<kN>(view_, t, /*sector=*/true, fx, fy, thrust, theta);
      for (int i = 0; i < kN; ++i) {
        out[2 * i] = fx[i];
        out[2 * i + 1] = fy[i];
      }
    });
  }

  /// The force A~ T~ that `commands` (their tx, ty) produce. Never throws, does not allocate.
  void Produced(const ThrusterCommand* commands, double produced[3]) const noexcept {
    ForThrusters(view_.thrusters(), [&](auto tag) { ProducedFixed<decltype(tag)::value>(commands, produced); });
  }

 private:
  // Brings tau into the grid box: for a table without limits by the largest alpha in (0, 1] with
  // alpha tau inside (homogeneity, exact once scaled back); for a limited table by its saturation
  // policy (direction: the same alpha, not scaled back; yaw-first: N kept when it is inside the
  // box's N range and (X, Y) shrunk by the largest factor that fits). Returns the factor to scale
  // the blended forces back by (1 when none), and whether tau had to be brought in.
  double IntoBox(const double tau[3], double in[3], bool* outside) const noexcept {
    if (view_.limited() && view_.saturation() == Saturation::kLeastSquares) {
      // least-squares (docs/allocation.md#least-squares-saturation): the box's nearest point, axis
      // by axis (the nearest in any diagonal weighting); its nodes hold their own nearest forces.
      bool clamped = false;
      for (int a = 0; a < 3; ++a) {
        const double lo = view_.lower(a), hi = view_.upper(a);
        in[a] = tau[a] < lo ? lo : (tau[a] > hi ? hi : tau[a]);
        clamped = clamped || in[a] != tau[a];
      }
      *outside = clamped;
      if (clamped || !view_.zero_at_origin()) return 1.0;
      return SmallDemand(tau, in);
    }
    const bool yaw_first = view_.limited() && view_.saturation() == Saturation::kYawFirst &&
                           tau[2] <= view_.upper(2) && tau[2] >= view_.lower(2);
    const double alpha = view_.BoxFactor(tau, yaw_first ? 2 : 3);
    *outside = alpha < 1.0;
    if (!*outside && view_.zero_at_origin()) {
      const double beta = SmallDemand(tau, in);
      if (beta > 1.0) return beta;
    }
    in[0] = alpha * tau[0];
    in[1] = alpha * tau[1];
    in[2] = yaw_first ? tau[2] : alpha * tau[2];
    return view_.limited() ? 1.0 : alpha;
  }

  // A tiny demand (docs/allocation.md#small-demands): the cell's nodes are ~ a cell wide, so the
  // blend's round-off, relative to tau, would grow as 1 / |tau|. Blend at beta tau instead and
  // divide by beta: every allowed set contains 0 and is convex (a cone, or a polygon around the
  // origin), so T~ / beta stays feasible, and A~ T~ / beta = tau wherever the cell is attainable.
  // Returns beta (in = beta tau) when tau is that small, else 1 (in = tau).
  double SmallDemand(const double tau[3], double in[3]) const noexcept {
    double r = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double q = (tau[a] < 0.0 ? -tau[a] : tau[a]) * view_.inv_scale(a);
      r = q > r ? q : r;
    }
    const double beta = r > 0.0 && r < kSmallDemand ? kSmallDemand / r : 1.0;
    const bool use = beta > 1.0 && beta <= std::numeric_limits<double>::max();
    for (int a = 0; a < 3; ++a) in[a] = use ? beta * tau[a] : tau[a];
    return use ? beta : 1.0;
  }

  template <int N>
  AllocStatus ForcesFixed(const double tau[3], double* t) const noexcept {
    if (view_.capacity_shells()) return static_cast<AllocStatus>(capacity_shells::Forces<N>(view_, tau, t));
    if (view_.shells()) return ShellForcesFixed<N>(tau, t);
    return BoxForcesFixed<N>(tau, t);
  }

  // Shell tables (docs/allocation.md#shell-tables). tau = s * S (.) p with s the cube norm
  // max_a |tau_a| / S_a and p on the face of the unit cube that the largest ratio picks (the first
  // axis on a tie: the same nodes either way, since edges are shared). Bilinear weights on the face
  // reproduce p exactly, so without limits s * blend(T~ at s_1 = 1) produces s * S (.) p = tau at
  // every magnitude; with limits the blend is also linear in s between shells (s_0 = 0 is the zero
  // allocation), and the weights are a tensor product, so sum w tau_node = (sum_k w_k s_k) S (.)
  // (sum_ij w_ij p_ij) = tau wherever the used nodes are attainable.
  template <int N>
  AllocStatus ShellForcesFixed(const double tau_in[3], double* t) const noexcept {
    if (view_.bias_shells()) return BiasShellForcesFixed<N>(tau_in, t);
    constexpr long kM = 2 * N;
    const TableData& d = view_.data();
    double tau[3] = {tau_in[0], tau_in[1], tau_in[2]};
    double q[3];
    for (int a = 0; a < 3; ++a) q[a] = std::fabs(tau[a]) * view_.inv_scale(a);
    double s = q[0] > q[1] ? (q[0] > q[2] ? q[0] : q[2]) : (q[1] > q[2] ? q[1] : q[2]);
    if (s == 0.0 || !(s <= std::numeric_limits<double>::max())) {
      // Zero, or a finite tau whose cube norm tau_a / S_a overflows double: no direction to look up.
      for (int j = 0; j < kM; ++j) t[j] = 0.0;
      return s == 0.0 ? AllocStatus::kOk : AllocStatus::kInvalid;
    }
    const bool limited = view_.limited();
    const double top = d.shells[d.shell_count - 1];
    bool outside = false;
    if (limited && s > top) {
      // Beyond the outermost shell: the saturation policy brings tau in (as a box table does).
      outside = true;
      if (view_.saturation() == Saturation::kYawFirst && q[2] <= top) {
        const double f = top / (q[0] > q[1] ? q[0] : q[1]);
        tau[0] *= f;
        tau[1] *= f;
      } else {
        const double f = top / s;
        for (double& x : tau) x *= f;
      }
      for (int a = 0; a < 3; ++a) q[a] = std::fabs(tau[a]) * view_.inv_scale(a);
      s = q[0] > q[1] ? (q[0] > q[2] ? q[0] : q[2]) : (q[1] > q[2] ? q[1] : q[2]);
    }
    const int a = q[0] >= q[1] && q[0] >= q[2] ? 0 : (q[1] >= q[2] ? 1 : 2);
    const int face = 2 * a + (tau[a] < 0.0 ? 1 : 0);
    const int b = a == 0 ? 1 : 0;
    const int c = a == 2 ? 1 : 2;
    // 1 / s overflows for a subnormal s: divide then (rare), multiply otherwise.
    double u, v;
    if (s > 1e-300) {
      const double inv_s = 1.0 / s;
      u = tau[b] * view_.inv_scale(b) * inv_s;
      v = tau[c] * view_.inv_scale(c) * inv_s;
    } else {
      u = (tau[b] * view_.inv_scale(b)) / s;
      v = (tau[c] * view_.inv_scale(c)) / s;
    }
    u = u > 1.0 ? 1.0 : (u < -1.0 ? -1.0 : u);
    v = v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v);
    int i, j;
    double fu, fv;
    view_.Locate(0, u, &i, &fu);
    view_.Locate(0, v, &j, &fv);
    const double gu = 1.0 - fu;
    const double gv = 1.0 - fv;
    if (!limited) {
      // One shell and homogeneity: the 4 corners of the face cell, scaled by s / s_1.
      const long node = view_.ShellNodeIndex(face, i, j, 0);
      const long* off = view_.corner_offsets();
      const double* p0 = d.T + node * kM;
      const double* p1 = p0 + off[2];
      const double* p2 = p0 + off[4];
      const double* p3 = p0 + off[6];
      const double radial = s * view_.inv_first_shell();
      const double w0 = gu * gv * radial, w1 = gu * fv * radial, w2 = fu * gv * radial, w3 = fu * fv * radial;
      for (int jj = 0; jj < kM; ++jj) t[jj] = w0 * p0[jj] + w1 * p1[jj] + w2 * p2[jj] + w3 * p3[jj];
      if (view_.has_nonoptimal()) {
        const double wq[4] = {w0, w1, w2, w3};
        const long corner[4] = {node, node + off[2] / kM, node + off[4] / kM, node + off[6] / kM};
        for (int q4 = 0; q4 < 4; ++q4) {
          if (wq[q4] != 0.0 && d.status[corner[q4]] == static_cast<std::int8_t>(NodeStatus::kInfeasible)) {
            return AllocStatus::kInfeasible;
          }
        }
      }
      return AllocStatus::kOk;
    }
    // Radial position: between shell k - 1 (or the zero allocation when k = 0) and shell k.
    int k = 0;
    double fs = 1.0;
    if (s <= d.shells[0]) {
      fs = s / d.shells[0];
    } else {
      int lo = 0;
      int hi = d.shell_count - 1;  // shells[lo] < s <= shells[hi]
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (d.shells[mid] < s) lo = mid; else hi = mid;
      }
      k = hi;
      fs = (s - d.shells[lo]) / (d.shells[hi] - d.shells[lo]);
      fs = fs > 1.0 ? 1.0 : fs;
    }
    const bool lower = k > 0;  // the lower shell is a stored one
    const double gs = 1.0 - fs;
    // Corner bits (bi, bj, bk): bk = 1 is shell k, bk = 0 shell k - 1 (absent when k = 0).
    const double w[8] = {lower ? gu * gv * gs : 0.0, gu * gv * fs, lower ? gu * fv * gs : 0.0, gu * fv * fs,
                         lower ? fu * gv * gs : 0.0, fu * gv * fs, lower ? fu * fv * gs : 0.0, fu * fv * fs};
    const long node = view_.ShellNodeIndex(face, i, j, lower ? k - 1 : k);
    const long* offsets = view_.corner_offsets();
    long shifted[8];
    for (int q8 = 0; q8 < 8; ++q8) {
      // Without a stored lower shell, bit 0 selects nothing extra: both halves read shell k.
      shifted[q8] = lower ? offsets[q8] : offsets[q8 & 6];
    }
    bool infeasible = false;
    bool saturated = outside;
    if (view_.has_nonoptimal()) {
      for (int q8 = 0; q8 < 8; ++q8) {
        const long corner = node + shifted[q8] / kM;
        const std::int8_t st = w[q8] != 0.0 ? d.status[corner] : std::int8_t{0};
        infeasible = infeasible || st == static_cast<std::int8_t>(NodeStatus::kInfeasible);
        saturated = saturated || st == static_cast<std::int8_t>(NodeStatus::kSaturated);
      }
    }
    Blend<kM>(d.T + node * kM, shifted, w, t);
    if (infeasible) return AllocStatus::kInfeasible;
    if (saturated) return AllocStatus::kSaturated;
    return AllocStatus::kOk;
  }

  // Bias-shell tables (docs/allocation.md#biased-tables). Without thrust limits the biased optimum
  // is homogeneous in (tau, b) jointly: T~(l tau; l b) = l T~(tau; b). With q = max_a |tau_a| / S_a
  // and r = b / b_ref, m = max(q, r) brings (tau, b) onto the table's surface: b = b_ref and
  // |tau|_c = kappa <= 1 (kappa = q / r), or |tau|_c = 1 and b = (2 - kappa) b_ref (kappa = 2 - r / q).
  // The face blend reproduces the direction p, the level blend is linear in kappa where the nodes'
  // force is (kappa S (.) p up to 1, S (.) p beyond; both hold at the stored kappa = 1), so
  // m * A~ blend = m * kappa S (.) p = q S (.) p = tau, or m * S (.) p = tau: exact at every (tau, b).
  // Sectors are cones, so m * (a convex blend of feasible nodes) is feasible.
  template <int N>
  AllocStatus BiasShellForcesFixed(const double tau[3], double* t) const noexcept {
    constexpr long kM = 2 * N;
    const TableData& d = view_.data();
    double q[3];
    for (int a = 0; a < 3; ++a) q[a] = std::fabs(tau[a]) * view_.inv_scale(a);
    const double s = q[0] > q[1] ? (q[0] > q[2] ? q[0] : q[2]) : (q[1] > q[2] ? q[1] : q[2]);
    const double r = FadedBias(s) * view_.inv_bias_reference();
    const double m = s > r ? s : r;
    if (m == 0.0) {
      for (int j = 0; j < kM; ++j) t[j] = 0.0;
      return AllocStatus::kOk;
    }
    const double kappa = s <= r ? s / r : 2.0 - r / s;
    int face = 0;
    double u = 0.0, v = 0.0;
    if (s > 0.0) {
      const int a = q[0] >= q[1] && q[0] >= q[2] ? 0 : (q[1] >= q[2] ? 1 : 2);
      face = 2 * a + (tau[a] < 0.0 ? 1 : 0);
      const int ab = a == 0 ? 1 : 0;
      const int ac = a == 2 ? 1 : 2;
      u = (tau[ab] * view_.inv_scale(ab)) / s;
      v = (tau[ac] * view_.inv_scale(ac)) / s;
      u = u > 1.0 ? 1.0 : (u < -1.0 ? -1.0 : u);
      v = v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v);
    }  // tau = 0: every node at kappa = 0 holds b_ref B, whatever the face
    int i, j;
    double fu, fv;
    view_.Locate(0, u, &i, &fu);
    view_.Locate(0, v, &j, &fv);
    int lo = 0;
    int hi = d.shell_count - 1;  // shells[lo] <= kappa <= shells[hi], hi = lo + 1
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      if (d.shells[mid] <= kappa) lo = mid; else hi = mid;
    }
    double fs = (kappa - d.shells[lo]) / (d.shells[hi] - d.shells[lo]);
    fs = fs < 0.0 ? 0.0 : (fs > 1.0 ? 1.0 : fs);
    const double gu = (1.0 - fu) * m, gv = 1.0 - fv, gs = 1.0 - fs;
    const double fum = fu * m;
    const double w[8] = {gu * gv * gs, gu * gv * fs, gu * fv * gs, gu * fv * fs,
                         fum * gv * gs, fum * gv * fs, fum * fv * gs, fum * fv * fs};
    const long node = view_.ShellNodeIndex(face, i, j, lo);
    Blend<kM>(d.T + node * kM, view_.corner_offsets(), w, t);
    if (view_.has_nonoptimal()) {
      for (int q8 = 0; q8 < 8; ++q8) {
        const long corner = node + view_.corner_offset(q8) / kM;
        if (w[q8] != 0.0 && d.status[corner] == static_cast<std::int8_t>(NodeStatus::kInfeasible)) {
          return AllocStatus::kInfeasible;
        }
      }
    }
    return AllocStatus::kOk;
  }

  // The run-time level at cube norm s: bias_ falling linearly to 0 at s = bias_fade (if set).
  double FadedBias(double s) const noexcept {
    if (!(options_.bias_fade > 0.0)) return bias_;
    const double f = 1.0 - s / options_.bias_fade;
    return f > 0.0 ? bias_ * f : 0.0;
  }

  void SyncBias() noexcept {
    bias_ = !view_.bias_shells() ? 0.0
            : options_.bias == AllocatorOptions::kTableBias ? view_.data().bias_level
                                                             : options_.bias;
  }

  template <int N>
  AllocStatus BoxForcesFixed(const double tau[3], double* t) const noexcept {
    constexpr long kM = 2 * N;
    bool outside = false;
    double in[3];
    const double alpha = IntoBox(tau, in, &outside);
    int ix, iy, in_;
    double fx, fy, fn;
    view_.Locate(0, in[0], &ix, &fx);
    view_.Locate(1, in[1], &iy, &fy);
    view_.Locate(2, in[2], &in_, &fn);
    // Trilinear weights of the cell's 8 corners; corner k = (bx, by, bn) in bits 2, 1, 0.
    const double gx = 1.0 - fx;
    const double gy = 1.0 - fy;
    const double gn = 1.0 - fn;
    const double w[8] = {gx * gy * gn, gx * gy * fn, gx * fy * gn, gx * fy * fn,
                         fx * gy * gn, fx * gy * fn, fx * fy * gn, fx * fy * fn};
    const long node = view_.NodeIndex(ix, iy, in_);
    const TableData& d = view_.data();
    bool infeasible = false;
    bool saturated = outside && view_.limited();
    if (view_.has_nonoptimal()) {
      // A node is "used" when its weight is not zero; only then does its status count.
      for (int k = 0; k < 8; ++k) {
        const long corner = node + view_.corner_offset(k) / kM;
        const std::int8_t st = w[k] != 0.0 ? d.status[corner] : std::int8_t{0};
        infeasible = infeasible || st == static_cast<std::int8_t>(NodeStatus::kInfeasible);
        saturated = saturated || st == static_cast<std::int8_t>(NodeStatus::kSaturated);
      }
    }
    Blend<kM>(d.T + node * kM, view_.corner_offsets(), w, t);
    if (alpha != 1.0) {
      const double inv = 1.0 / alpha;
      for (int j = 0; j < kM; ++j) t[j] *= inv;
    }
    if (infeasible) return AllocStatus::kInfeasible;
    if (saturated) return AllocStatus::kSaturated;
    return outside ? AllocStatus::kScaled : AllocStatus::kOk;
  }

  template <int N>
  void ProducedFixed(const ThrusterCommand* commands, double produced[3]) const noexcept {
    const double* A = view_.data().A;
    for (int a = 0; a < 3; ++a) {
      double s = 0.0;
      for (int i = 0; i < N; ++i) s += A[a * 2 * N + 2 * i] * commands[i].tx + A[a * 2 * N + 2 * i + 1] * commands[i].ty;
      produced[a] = s;
    }
  }

  // ConvertFixed's result bits: a thruster that had thrust beyond round-off was commanded zero
  // (deadband, idle hold); command::kProjected, a force outside its sector or rating (an
  // infeasible node's least violation, or an external answer) was projected into it.
  static constexpr int kZeroed = 1;
  static constexpr int kProjected = command::kProjected;

  // Mounting-frame forces -> commands whose thrust and angle produce exactly the tx, ty they report
  // (so ProducedFixed is the force the commands give, docs/allocation.md#thruster-command):
  //   - with `sector`, a force whose angle the clamp moves beyond round-off is projected onto the
  //     clamped direction (thrust cos(dtheta), 0 when negative), and a thrust beyond its rating
  //     (a tunnel's either way) is cut to it;
  //   - a held azimuth (thrust below idle_fraction of the largest: its angle is round-off) is
  //     commanded zero at its held angle, so that its force is what its angle and thrust say.
  // Returns kZeroed | kProjected bits.
  template <int N>
  int ConvertFixed(const double* t, bool sector, ThrusterCommand* out) noexcept {
    const TableData& d = view_.data();
    constexpr int n = N;
    double fx[kMaxThrusters], fy[kMaxThrusters], thrust[kMaxThrusters], theta[kMaxThrusters];
    int result = command::Project<N>(view_, t, sector, fx, fy, thrust, theta);
    double largest = 0.0;
    for (int i = 0; i < n; ++i) largest = thrust[i] > largest ? thrust[i] : largest;
    const double idle = options_.idle_fraction * largest;
    const double dropped = command::kRoundOff * largest;
    const bool deadband = view_.has_idle() || options_.idle_thrust > 0.0;
    for (int i = 0; i < n; ++i) {
      ThrusterCommand& cmd = out[i];
      const bool tunnel = view_.has_fixed_axis() && view_.fixed_axis(i);  // or a fixed unit
      cmd.tx = fx[i];
      cmd.ty = fy[i];
      cmd.thrust = thrust[i];
      cmd.idle = false;
      if (deadband) {
        const double own = d.idle_thrust != nullptr ? d.idle_thrust[i] : 0.0;
        const double floor = own > options_.idle_thrust ? own : options_.idle_thrust;
        if (thrust[i] > 0.0 && thrust[i] < floor) {
          cmd.tx = cmd.ty = cmd.thrust = thrust[i] = 0.0;
          cmd.idle = true;
          result |= kZeroed;
        }
      }
      cmd.held = thrust[i] == 0.0 || thrust[i] < idle;
      if (cmd.held && !tunnel) {
        // Its direction is round-off: commanded zero at the held angle (a tunnel's angle is its
        // mount whatever its thrust, so its force already is what its command says).
        if (thrust[i] > dropped) result |= kZeroed;
        cmd.tx = cmd.ty = cmd.thrust = thrust[i] = 0.0;
      }
      if (!cmd.held) last_angle_[i] = theta[i];
      cmd.theta = last_angle_[i];
      cmd.azimuth = WrapPi(d.mount_angle[i] + cmd.theta);
      cmd.speed = std::sqrt(thrust[i] / d.thrust_coefficient[i]);
      if (tunnel) TunnelCommand(d, i, &cmd);
    }
    return result;
  }

  // A tunnel (docs/allocation.md#thruster-command): its axis is the mount, so the angle is the
  // mount's, never a swing; the thrust is T~x with its sign (T~y is exactly 0 in a tunnel table),
  // and the shaft speed follows the sign, with reverse thrust k e n|n| (e = reverse_efficiency).
  void TunnelCommand(const TableData& d, int i, ThrusterCommand* cmd) noexcept {
    const double tx = cmd->tx;
    const double k = tx < 0.0 ? d.thrust_coefficient[i] * d.reverse_efficiency[i] : d.thrust_coefficient[i];
    last_angle_[i] = 0.0;
    cmd->ty = 0.0;  // +-0 in the blend of exact zeros: +0
    cmd->theta = 0.0;
    cmd->azimuth = d.mount_angle[i];
    cmd->thrust = tx;
    const double n = std::sqrt(std::fabs(tx) / k);
    cmd->speed = tx < 0.0 ? -n : n;
  }

  static constexpr double kPi = 3.14159265358979323846;

  static bool Finite3(const double tau[3]) noexcept {
    return std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
  }

  // True when every command field and the force are finite. x - x is 0 for a finite x and NaN for
  // an infinity or NaN, so one sum of them decides (branch-free; no overflow from adding values).
  template <int N>
  static bool FiniteFixed(const ThrusterCommand* commands, const double force[3]) noexcept {
    double z = (force[0] - force[0]) + (force[1] - force[1]) + (force[2] - force[2]);
    for (int i = 0; i < N; ++i) {
      const ThrusterCommand& c = commands[i];
      z += (c.tx - c.tx) + (c.ty - c.ty) + (c.thrust - c.thrust) + (c.theta - c.theta) + (c.speed - c.speed);
    }
    return z == 0.0;
  }

  // The sizes come from the table: dispatch once to fixed-size loops the compiler unrolls.
  template <typename F>
  static void ForThrusters(int n, F&& f) noexcept {
    switch (n) {
      case 2: f(std::integral_constant<int, 2>{}); break;
      case 3: f(std::integral_constant<int, 3>{}); break;
      case 4: f(std::integral_constant<int, 4>{}); break;
      case 5: f(std::integral_constant<int, 5>{}); break;
      case 6: f(std::integral_constant<int, 6>{}); break;
      case 7: f(std::integral_constant<int, 7>{}); break;
      case 8: f(std::integral_constant<int, 8>{}); break;
      case 9: f(std::integral_constant<int, 9>{}); break;
      case 10: f(std::integral_constant<int, 10>{}); break;
      case 11: f(std::integral_constant<int, 11>{}); break;
      case 12: f(std::integral_constant<int, 12>{}); break;
      case 13: f(std::integral_constant<int, 13>{}); break;
      case 14: f(std::integral_constant<int, 14>{}); break;
      case 15: f(std::integral_constant<int, 15>{}); break;
      case 16: f(std::integral_constant<int, 16>{}); break;
      default: break;  // a validated view has 2..16 thrusters
    }
  }

  // t = sum over the 8 corners of w_k * T~_k; corner k's forces start at cell + offset[k].
  template <int M>
  static void Blend(const double* cell, const long* offset, const double* w, double* c) noexcept {
    const double* p[8];
    for (int k = 0; k < 8; ++k) p[k] = cell + offset[k];
    for (int j = 0; j < M; ++j) {
      c[j] = w[0] * p[0][j] + w[1] * p[1][j] + w[2] * p[2][j] + w[3] * p[3][j] + w[4] * p[4][j] +
             w[5] * p[5][j] + w[6] * p[6][j] + w[7] * p[7][j];
    }
  }

  // T~ = P tau (paper 001 eq. (2) with c = 0); t has 2n entries.
  template <int N>
  static void PinvFixed(const double* P, const double tau[3], double* t) noexcept {
    for (int r = 0; r < 2 * N; ++r) {
      const double* p = P + 3 * r;
      t[r] = p[0] * tau[0] + p[1] * tau[1] + p[2] * tau[2];
    }
  }

  AllocStatus Invalid(ThrusterCommand* out) const noexcept {
    for (int i = 0; i < thrusters(); ++i) {
      ThrusterCommand& cmd = out[i];
      cmd = ThrusterCommand{};
      cmd.theta = last_angle_[i];
      cmd.azimuth = WrapPi(view_.data().mount_angle[i] + cmd.theta);
      cmd.held = true;
    }
    return AllocStatus::kInvalid;
  }

  // Wraps an angle to (-pi, pi]. Mount plus swing is within one turn of the range: one step.
  static double WrapPi(double a) noexcept {
    double w = a;
    if (w > kPi) {
      w -= 2.0 * kPi;
    } else if (w <= -kPi) {
      w += 2.0 * kPi;
    }
    if (!(w > -kPi && w <= kPi)) {  // far out (an angle set by SetAngles): exact reduction
      w = std::remainder(a, 2.0 * kPi);
      if (w <= -kPi) w += 2.0 * kPi;
    }
    return w;
  }

  TableView view_{};
  AllocatorOptions options_{};
  double bias_ = 0.0;  // bias shells: the run-time level (force units), from the options or the table
  double last_angle_[kMaxThrusters] = {};
};

}  // namespace thrustlut

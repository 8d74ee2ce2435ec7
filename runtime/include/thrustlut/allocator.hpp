// thrustlut runtime: tau = (X, Y, N) -> one command per azimuth thruster, from a table.
//
// docs/allocation.md (paper 001 §2.2, eq. (2)): T~ = P tau + V2 c. Inside the grid box c is the
// trilinear interpolation of the tabulated optima; outside it tau is scaled into the box and c scaled
// back (homogeneity, docs/allocation.md#facts, fact 2). Every c reproduces tau exactly (A~ V2 = 0),
// and an interpolated c between exactly feasible nodes is feasible (docs/allocation.md#facts,
// fact 1), so the force is exact and every thruster stays inside its sector.
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "thrustlut/table_view.hpp"

namespace thrustlut {

/// Outcome of one allocation call.
enum class AllocStatus : std::int8_t {
  kOk = 0,          ///< tau inside the grid box, interpolated
  kScaled = 1,      ///< tau outside the box: scaled in, interpolated, scaled back (still exact)
  kInvalid = 2,     ///< tau had a NaN or infinity: zero thrust, angles held
  kInfeasible = 3,  ///< a table node used by this call is infeasible: the force is exact but the
                    ///< commanded angles were clamped into the sectors
};

/// Status as the word used in CSV and JSON outputs. Never throws, does not allocate.
constexpr const char* ToString(AllocStatus s) noexcept {
  switch (s) {
    case AllocStatus::kOk: return "ok";
    case AllocStatus::kScaled: return "scaled";
    case AllocStatus::kInvalid: return "invalid";
    case AllocStatus::kInfeasible: return "infeasible";
  }
  return "unknown";
}

/// Command for one thruster.
struct ThrusterCommand {
  double tx = 0.0;       ///< mounting-frame force component along the mount direction, N
  double ty = 0.0;       ///< mounting-frame force component across it, N
  double thrust = 0.0;   ///< T = |T~|, N
  double theta = 0.0;    ///< swing angle relative to the mount, rad, in [-theta_bar, theta_bar] (lut)
  double azimuth = 0.0;  ///< absolute direction delta_0 + theta wrapped to (-pi, pi], rad
  double speed = 0.0;    ///< shaft speed n = sqrt(T / k), rev/s (k's unit decides)
  bool held = false;     ///< true when the angle was held (idle thruster or invalid input)
};

/// Options of an Allocator.
struct AllocatorOptions {
  /// A thruster whose thrust is exactly 0 or below this fraction of the largest thrust in the same
  /// allocation keeps its last angle: its direction is round-off, not a command. Dimensionless.
  double idle_fraction = 1e-9;

  /// Checks every field; on failure *why names the field, its rule. Never throws.
  constexpr bool IsValid(const char** why = nullptr) const noexcept {
    if (!(idle_fraction >= 0.0 && idle_fraction < 1e-3)) {
      if (why != nullptr) *why = "idle_fraction must be in [0, 1e-3)";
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
  /// An allocator with no table; ready() is false and Allocate() returns kInvalid.
  constexpr Allocator() noexcept = default;

  /// Binds to `view` (must outlive the allocator). All angles start at 0 (the mount direction).
  /// Invalid options are replaced by the defaults; check them with AllocatorOptions::IsValid.
  explicit Allocator(const TableView& view, const AllocatorOptions& options = {}) noexcept
      : view_(view), options_(options.IsValid() ? options : AllocatorOptions{}) {}

  constexpr bool ready() const noexcept { return view_.valid(); }
  constexpr const TableView& view() const noexcept { return view_; }
  constexpr int thrusters() const noexcept { return view_.thrusters(); }

  /// Last commanded swing angle of thruster i (rad, relative to the mount).
  constexpr double last_angle(int i) const noexcept { return last_angle_[i]; }
  /// Sets the held angles, e.g. to the measured ones at start-up. `angles` has thrusters() entries.
  void SetAngles(const double* angles) noexcept {
    for (int i = 0; i < thrusters(); ++i) last_angle_[i] = angles[i];
  }

  /// Table allocation: fills commands[0 .. thrusters()-1]. tau = {X, Y, N}.
  AllocStatus Allocate(const double tau[3], ThrusterCommand* commands) noexcept {
    if (!ready() || !Finite3(tau)) return Invalid(commands);
    AllocStatus status = AllocStatus::kOk;
    ForThrusters(view_.thrusters(), [&](auto tag) {
      constexpr int kN = decltype(tag)::value;
      double c[2 * kN - 3];
      status = CoefficientsFixed<kN>(tau, c);
      double t[2 * kN];
      ComposeFixed<kN>(view_.data().P, view_.data().V2, tau, c, t);
      ConvertFixed<kN>(t, /*sector=*/true, commands);
    });
    return status;
  }

  /// Pseudoinverse allocation T~ = P tau (no sector, paper 001 eq. (2) with c = 0) with the same
  /// command conversion; theta is in (-pi, pi]. Returns kOk or kInvalid.
  AllocStatus AllocatePinv(const double tau[3], ThrusterCommand* commands) noexcept {
    if (!ready() || !Finite3(tau)) return Invalid(commands);
    ForThrusters(view_.thrusters(), [&](auto tag) {
      constexpr int kN = decltype(tag)::value;
      double t[2 * kN];
      ComposeFixed<kN>(view_.data().P, view_.data().V2, tau, nullptr, t);
      ConvertFixed<kN>(t, /*sector=*/false, commands);
    });
    return AllocStatus::kOk;
  }

  /// The null-space coefficients c(tau) the table gives (interpolated, scaled outside the box),
  /// c has null_dim() entries. tau must be finite. Does not change the allocator's state.
  AllocStatus Coefficients(const double tau[3], double* c) const noexcept {
    AllocStatus status = AllocStatus::kOk;
    ForThrusters(view_.thrusters(), [&](auto tag) { status = CoefficientsFixed<decltype(tag)::value>(tau, c); });
    return status;
  }

  /// Mounting-frame forces t = (T~1x, T~1y, ..., T~nx, T~ny) -> thrust, angle, azimuth, speed, with
  /// this allocator's idle hold (docs/allocation.md#thruster-command). With `sector`, theta is clamped into
  /// [-theta_bar, theta_bar] (removing round-off); without, theta is in (-pi, pi]. Used by
  /// Allocate(), AllocatePinv() and by external allocations (an online QP) for the same conversion.
  void ConvertThrust(const double* t, bool sector, ThrusterCommand* out) noexcept {
    ForThrusters(view_.thrusters(), [&](auto tag) { ConvertFixed<decltype(tag)::value>(t, sector, out); });
  }

 private:
  template <int N>
  AllocStatus CoefficientsFixed(const double tau[3], double* c) const noexcept {
    constexpr long m = 2 * N - 3;
    // Largest alpha in (0, 1] with alpha * tau inside the box (docs/allocation.md#facts, fact 2).
    double alpha = 1.0;
    for (int a = 0; a < 3; ++a) {
      // (tau is finite here, so plain comparisons replace std::fmin, a library call.)
      if (tau[a] > view_.upper(a)) {
        const double s = view_.upper(a) / tau[a];
        alpha = s < alpha ? s : alpha;
      }
      if (tau[a] < view_.lower(a)) {
        const double s = view_.lower(a) / tau[a];
        alpha = s < alpha ? s : alpha;
      }
    }
    int ix, iy, in;
    double fx, fy, fn;
    view_.Locate(0, alpha * tau[0], &ix, &fx);
    view_.Locate(1, alpha * tau[1], &iy, &fy);
    view_.Locate(2, alpha * tau[2], &in, &fn);
    // Trilinear weights of the cell's 8 corners; corner k = (bx, by, bn) in bits 2, 1, 0.
    const double gx = 1.0 - fx;
    const double gy = 1.0 - fy;
    const double gn = 1.0 - fn;
    const double w[8] = {gx * gy * gn, gx * gy * fn, gx * fy * gn, gx * fy * fn,
                         fx * gy * gn, fx * gy * fn, fx * fy * gn, fx * fy * fn};
    const long node = view_.NodeIndex(ix, iy, in);
    const TableData& d = view_.data();
    bool infeasible = false;
    if (view_.has_infeasible()) {
      // A node is "used" when its weight is not zero; only then does its status count.
      for (int k = 0; k < 8; ++k) {
        const long corner = node + view_.corner_offset(k) / m;
        infeasible = infeasible || (w[k] != 0.0 && d.status[corner] != static_cast<std::int8_t>(NodeStatus::kOptimal));
      }
    }
    const double* cell = d.c + node * m;
    Blend<m>(cell, view_.corner_offsets(), w, c);
    if (alpha < 1.0) {
      const double inv = 1.0 / alpha;
      for (int j = 0; j < m; ++j) c[j] *= inv;
    }
    if (infeasible) return AllocStatus::kInfeasible;
    return alpha < 1.0 ? AllocStatus::kScaled : AllocStatus::kOk;
  }

  template <int N>
  void ConvertFixed(const double* t, bool sector, ThrusterCommand* out) noexcept {
    const TableData& d = view_.data();
    constexpr int n = N;
    double thrust[kMaxThrusters];
    double largest = 0.0;
    for (int i = 0; i < n; ++i) {
      thrust[i] = Norm(t[2 * i], t[2 * i + 1]);
      largest = thrust[i] > largest ? thrust[i] : largest;
    }
    const double idle = options_.idle_fraction * largest;
    for (int i = 0; i < n; ++i) {
      ThrusterCommand& cmd = out[i];
      cmd.tx = t[2 * i];
      cmd.ty = t[2 * i + 1];
      cmd.thrust = thrust[i];
      cmd.held = thrust[i] == 0.0 || thrust[i] < idle;
      if (!cmd.held) {
        double theta = std::atan2(cmd.ty, cmd.tx);
        if (sector) {
          // On a feasible table theta is inside [-theta_bar, theta_bar] up to round-off; the clamp
          // removes that round-off (and, for an infeasible node, keeps the command in the sector).
          const double bar = d.max_swing[i];
          theta = theta > bar ? bar : (theta < -bar ? -bar : theta);
        }
        last_angle_[i] = theta;
      }
      cmd.theta = last_angle_[i];
      cmd.azimuth = WrapPi(d.mount_angle[i] + cmd.theta);
      cmd.speed = std::sqrt(thrust[i] / d.thrust_coefficient[i]);
    }
  }

  static constexpr double kPi = 3.14159265358979323846;

  static bool Finite3(const double tau[3]) noexcept {
    return std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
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

  // c = sum over the 8 corners of w_k * c_k; corner k's coefficients start at cell + offset[k].
  template <int M>
  static void Blend(const double* cell, const long* offset, const double* w, double* c) noexcept {
    const double* p[8];
    for (int k = 0; k < 8; ++k) p[k] = cell + offset[k];
    for (int j = 0; j < M; ++j) {
      c[j] = w[0] * p[0][j] + w[1] * p[1][j] + w[2] * p[2][j] + w[3] * p[3][j] + w[4] * p[4][j] +
             w[5] * p[5][j] + w[6] * p[6][j] + w[7] * p[7][j];
    }
  }

  // T~ = P tau + V2 c (paper 001 eq. (2)), or P tau alone when c is null; t has 2n entries.
  template <int N>
  static void ComposeFixed(const double* P, const double* V2, const double tau[3], const double* c,
                           double* t) noexcept {
    constexpr int kRows = 2 * N;
    constexpr int kM = 2 * N - 3;
    for (int r = 0; r < kRows; ++r) {
      const double* p = P + 3 * r;
      double s = p[0] * tau[0] + p[1] * tau[1] + p[2] * tau[2];
      if (c != nullptr) {
        const double* v = V2 + kM * r;
        for (int j = 0; j < kM; ++j) s += v[j] * c[j];
      }
      t[r] = s;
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

  // sqrt(x^2 + y^2); std::hypot only where the squares could overflow or underflow.
  static double Norm(double x, double y) noexcept {
    const double ax = std::fabs(x);
    const double ay = std::fabs(y);
    if (ax < 1e150 && ay < 1e150 && (ax > 1e-150 || ay > 1e-150 || (ax == 0.0 && ay == 0.0))) {
      return std::sqrt(x * x + y * y);
    }
    return std::hypot(x, y);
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
  double last_angle_[kMaxThrusters] = {};
};

}  // namespace thrustlut

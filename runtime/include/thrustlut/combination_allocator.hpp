// thrustlut runtime: allocation from a combination set (docs/allocation.md#combinations).
//
// A thruster whose allowed set is not convex (a sector wider than 90 deg, forbidden zones) is
// served by convex pieces; a combination takes one piece per such thruster, and its table is an
// ordinary convex table (every guarantee of allocator.hpp holds in it). The set's allocator looks
// tau up in every retained combination's table and commands the best answer:
//   - among the answers whose force is exact (status kOk or kScaled) the lowest objective
//     J = sum_i w_i (T~ix^2 + s_i T~iy^2) of the blended forces;
//   - when none is exact, the saturated one whose produced force misses tau least
//     (sum_a ((A~ T~ - tau)_a / S_a)^2); an infeasible answer only when no other is left, and
//     then the one whose commands (its forces projected into the pieces) miss tau least.
// Hysteresis: it keeps the current combination while that answer is of the same rank (exact,
// saturated, infeasible) and its score is at most 1 / (1 - h) times the best one's (h = CombinationOptions::hysteresis),
// so that noise on tau cannot swing a unit across a zone back and forth; h = 0 is the stateless best.
// Every command is inside its piece (a convex subset of the unit's allowed set), so never inside a
// zone or outside the sector. Commands are given in each thruster's own mounting frame (tx, ty,
// theta relative to the layout's mount angle), whatever piece served it.
//
// Cost: one table lookup per retained combination plus one command conversion. State: one
// Allocator per table (about 1 KB each) and the held angles. Standard library only, C++17, no heap,
// no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "thrustlut/allocator.hpp"
#include "thrustlut/table_view.hpp"

namespace thrustlut {

/// Most tables a combination set holds (retained combinations).
inline constexpr int kMaxCombinationTables = 16;

/// Raw, non-owning description of a combination set: what a generated header or the HDF5 loader
/// provides. Lengths in elements, as in TableData.
struct TableSetData {
  int count = 0;                        ///< retained combinations, 1..kMaxCombinationTables
  const TableData* tables = nullptr;    ///< [count] one convex table per combination
  std::size_t tables_length = 0;
  int thrusters = 0;                    ///< n, as every table's
  const double* mount_angle = nullptr;  ///< [n] the layout's own mount angles, rad: the frame of the commands
  std::size_t mount_angle_length = 0;
  const std::int8_t* combination = nullptr;  ///< [count][n] piece index per thruster (0 for a convex unit)
  std::size_t combination_length = 0;
  const double* weight = nullptr;       ///< [n] objective weights w_i > 0; nullptr: all 1
  std::size_t weight_length = 0;
  const double* swing_weight = nullptr; ///< [n] swing weights s_i > 0; nullptr: all 1
  std::size_t swing_weight_length = 0;
};

/// Why a TableSetData cannot be used.
enum class SetError : std::uint8_t {
  kNone = 0,
  kCount,        ///< count outside [1, kMaxCombinationTables], or a null array
  kBufferSize,   ///< a length does not match count or thrusters
  kTable,        ///< a table is invalid (TableSetCheck::table_check says why)
  kMismatch,     ///< a table's thruster count, tunnels or limits differ from the set's
  kMountAngle,   ///< a mount angle not finite or outside (-pi, pi]
  kCombination,  ///< a piece index is negative
  kWeight,       ///< a weight not finite and > 0
};

constexpr const char* ToString(SetError e) noexcept {
  switch (e) {
    case SetError::kNone: return "valid";
    case SetError::kCount: return "a set holds 1 to 16 tables, and its arrays must not be null";
    case SetError::kBufferSize: return "declared size does not match the buffer length";
    case SetError::kTable: return "a table of the set is invalid";
    case SetError::kMismatch: return "every table must have the set's thrusters, tunnels and thrust limits";
    case SetError::kMountAngle: return "mount angle must be finite and in (-pi, pi]";
    case SetError::kCombination: return "piece indices must be >= 0";
    case SetError::kWeight: return "weights must be finite and > 0";
  }
  return "unknown error";
}

struct TableSetCheck {
  SetError error = SetError::kNone;
  int table = -1;          ///< the table at fault (kTable, kMismatch), else -1
  TableCheck table_check;  ///< kTable: the table's own check
  constexpr bool ok() const noexcept { return error == SetError::kNone; }
};

/// Rank of an answer in the set's choice (docs/allocation.md#combinations): 0 when its force is
/// exact (ok, scaled), 1 saturated (the best the table's pieces can give), 2 infeasible (a cell
/// touching a node the pieces cannot produce: last resort) or invalid.
constexpr int AnswerRank(AllocStatus s) noexcept {
  return s == AllocStatus::kOk || s == AllocStatus::kScaled ? 0 : (s == AllocStatus::kSaturated ? 1 : 2);
}

/// Scores within this relative margin are a tie: overlapping pieces often give the same optimum,
/// whose objectives then differ by round-off only, and a tie keeps the earlier (or current) answer
/// instead of letting round-off pick (the choice is then the same in every unit system).
inline constexpr double kScoreTie = 1e-9;

/// The set's choice rule: answer a (its rank, its score: the objective when exact, else the miss)
/// is better than answer b. A lower rank wins; within a rank a score lower by more than kScoreTie
/// (relative; a tie keeps b).
constexpr bool BetterAnswer(int rank_a, double score_a, int rank_b, double score_b) noexcept {
  return rank_a < rank_b || (rank_a == rank_b && score_a < score_b * (1.0 - kScoreTie));
}

/// Objective J of mounting-frame forces t of n thrusters: sum_i w_i (t_ix^2 + s_i t_iy^2)
/// (w, s may be null: all 1). Never throws.
inline double SetObjective(const double* t, int n, const double* w, const double* s) noexcept {
  double j = 0.0;
  for (int i = 0; i < n; ++i) {
    const double wi = w != nullptr ? w[i] : 1.0;
    const double si = s != nullptr ? s[i] : 1.0;
    j += wi * (t[2 * i] * t[2 * i] + si * t[2 * i + 1] * t[2 * i + 1]);
  }
  return j;
}

/// Miss of forces t of n thrusters with allocation matrix A [3][2n]: sum_a ((A t - tau)_a inv_scale_a)^2.
inline double SetMiss(const double* A, const double* t, int n, const double tau[3], const double inv_scale[3]) noexcept {
  const int m = 2 * n;
  double e = 0.0;
  for (int a = 0; a < 3; ++a) {
    double f = 0.0;
    for (int j = 0; j < m; ++j) f += A[a * m + j] * t[j];
    const double r = (f - tau[a]) * inv_scale[a];
    e += r * r;
  }
  return e;
}

/// Options of a CombinationAllocator.
struct CombinationOptions {
  /// Relative margin h in [0, 0.5]: the current combination is kept while its score is at most
  /// 1 / (1 - h) times the best's (docs/allocation.md#hysteresis). 0: the stateless best.
  double hysteresis = 0.05;
  /// Options of every table's allocator (deadband, idle hold).
  AllocatorOptions allocator{};
  constexpr bool IsValid(const char** why = nullptr) const noexcept {
    if (!(hysteresis >= 0.0 && hysteresis <= 0.5)) {
      if (why != nullptr) *why = "hysteresis must be in [0, 0.5]";
      return false;
    }
    return allocator.IsValid(why);
  }
};

/// Turns tau into thruster commands from a combination set. Holds the current combination and the
/// held angles, so one allocator serves one control loop. Every member function never throws and
/// does not allocate.
class CombinationAllocator {
 public:
  /// An allocator with no set; ready() is false and Allocate() returns kInvalid.
  CombinationAllocator() noexcept = default;

  /// Validates `data` (every table as TableView::Create does, then the set's rules; the tables must
  /// outlive the allocator) and binds to it; on failure ready() is false and *check says why.
  /// Invalid options are replaced by the defaults.
  explicit CombinationAllocator(const TableSetData& data, const CombinationOptions& options = {},
                                TableSetCheck* check = nullptr) noexcept {
    TableSetCheck result = Validate(data);
    if (check != nullptr) *check = result;
    if (!result.ok()) return;
    options_ = options.IsValid() ? options : CombinationOptions{};
    count_ = data.count;
    n_ = data.thrusters;
    for (int k = 0; k < count_; ++k) {
      views_[k] = TableView::Create(data.tables[k]);
      allocators_[k] = Allocator(views_[k], options_.allocator);
    }
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < count_; ++k) {
        // The rotation from table k's piece frame of thruster i into its own, computed once.
        const double d = data.tables[k].mount_angle[i] - data.mount_angle[i];
        offset_[k][i] = d;
        cos_[k][i] = std::cos(d);
        sin_[k][i] = std::sin(d);
      }
      weight_[i] = data.weight != nullptr ? data.weight[i] : 1.0;
      swing_weight_[i] = data.swing_weight != nullptr ? data.swing_weight[i] : 1.0;
    }
    data_ = data;
    ready_ = true;
  }

  /// The set's rules; every table is checked with TableView::Create. Linear in the tables' size.
  static TableSetCheck Validate(const TableSetData& d) noexcept {
    TableSetCheck c;
    auto fail = [&](SetError e, int table = -1) {
      c.error = e;
      c.table = table;
      return c;
    };
    if (d.count < 1 || d.count > kMaxCombinationTables || d.tables == nullptr || d.mount_angle == nullptr ||
        d.combination == nullptr) {
      return fail(SetError::kCount);
    }
    if (d.thrusters < 2 || d.thrusters > kMaxThrusters) return fail(SetError::kMismatch);
    const std::size_t n = static_cast<std::size_t>(d.thrusters);
    if (d.tables_length != static_cast<std::size_t>(d.count) || d.mount_angle_length != n ||
        d.combination_length != static_cast<std::size_t>(d.count) * n ||
        d.weight_length != (d.weight == nullptr ? 0 : n) || d.swing_weight_length != (d.swing_weight == nullptr ? 0 : n)) {
      return fail(SetError::kBufferSize);
    }
    constexpr double kPi = 3.14159265358979323846;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(std::isfinite(d.mount_angle[i]) && d.mount_angle[i] > -kPi && d.mount_angle[i] <= kPi)) {
        return fail(SetError::kMountAngle);
      }
      const double w = d.weight != nullptr ? d.weight[i] : 1.0;
      const double s = d.swing_weight != nullptr ? d.swing_weight[i] : 1.0;
      if (!(w > 0.0 && w < 1e300 && s > 0.0 && s < 1e300)) return fail(SetError::kWeight);
    }
    for (std::size_t q = 0; q < d.combination_length; ++q) {
      if (d.combination[q] < 0) return fail(SetError::kCombination);
    }
    TableView first;
    for (int k = 0; k < d.count; ++k) {
      const TableView view = TableView::Create(d.tables[k], &c.table_check);
      if (!view.valid()) return fail(SetError::kTable, k);
      if (view.thrusters() != d.thrusters) return fail(SetError::kMismatch, k);
      if (k == 0) first = view;
      if (view.limited() != first.limited() || view.has_fixed_axis() != first.has_fixed_axis()) {
        return fail(SetError::kMismatch, k);
      }
      for (int i = 0; i < d.thrusters; ++i) {
        if (view.tunnel(i) != first.tunnel(i) || view.fixed_axis(i) != first.fixed_axis(i)) {
          return fail(SetError::kMismatch, k);
        }
      }
    }
    c.table_check = TableCheck{};
    return c;
  }

  bool ready() const noexcept { return ready_; }
  int thrusters() const noexcept { return n_; }
  /// Retained combinations (tables).
  int combinations() const noexcept { return count_; }
  const CombinationOptions& options() const noexcept { return options_; }
  /// Replaces the options (false, and nothing changed, when they are invalid).
  bool SetOptions(const CombinationOptions& options) noexcept {
    if (!options.IsValid()) return false;
    for (int k = 0; k < count_; ++k) {
      if (!allocators_[k].SetOptions(options.allocator)) return false;
    }
    options_ = options;
    return true;
  }
  /// The combination (table index) the last Allocate chose; -1 before the first.
  int combination() const noexcept { return current_; }
  /// Piece of thruster i in combination k (TableSetData::combination).
  int piece(int k, int i) const noexcept { return data_.combination[k * n_ + i]; }
  /// True when the last Allocate chose another combination than the call before it.
  bool switched() const noexcept { return switched_; }
  /// Combination switches since construction (or Reset).
  long switches() const noexcept { return switches_; }
  /// Forgets the current combination (the next call takes the best) and the switch count.
  void Reset() noexcept {
    current_ = -1;
    switched_ = false;
    switches_ = 0;
  }
  /// The allocator of combination k's table (its forces, its view).
  const Allocator& table_allocator(int k) const noexcept { return allocators_[k]; }
  /// Last commanded swing angle of thruster i, rad, relative to the layout's mount.
  double last_angle(int i) const noexcept { return last_angle_[i]; }
  /// Sets the held angles (relative to the layout's mounts), e.g. the measured ones at start-up.
  void SetAngles(const double* angles) noexcept {
    for (int i = 0; i < n_; ++i) last_angle_[i] = angles[i];
  }

  /// The objective J of mounting-frame forces t of combination k: sum_i w_i (t_ix^2 + s_i t_iy^2).
  /// The same in every piece's frame for a pieced unit (s_i = 1 there), so scores compare.
  double Objective(const double* t) const noexcept { return SetObjective(t, n_, weight_, swing_weight_); }

  /// Table allocation from the set: fills commands[0 .. thrusters()-1] in each thruster's own
  /// mounting frame. `produced` (if not null) receives the force the commands give. The status is
  /// the chosen table's (Allocator::Allocate).
  AllocStatus Allocate(const double tau[3], ThrusterCommand* commands, double* produced = nullptr) noexcept {
    if (!ready_) {
      if (produced != nullptr) produced[0] = produced[1] = produced[2] = 0.0;
      for (int i = 0; i < kMaxThrusters && i < n_; ++i) commands[i] = ThrusterCommand{};
      return AllocStatus::kInvalid;
    }
    double t[kMaxCombinationTables][2 * kMaxThrusters];
    AllocStatus status[kMaxCombinationTables];
    double score[kMaxCombinationTables];
    int rank[kMaxCombinationTables];
    const bool finite = std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
    int best = -1;
    for (int k = 0; finite && k < count_; ++k) {
      status[k] = allocators_[k].Forces(tau, t[k]);
      rank[k] = AnswerRank(status[k]);
      if (status[k] == AllocStatus::kInfeasible) {
        // Its forces leave the pieces' sectors and will be projected into them: score the miss of
        // what the commands will give, not of the table's blend (which is exact and scores 0).
        double projected[2 * kMaxThrusters];
        allocators_[k].ProjectedForces(t[k], projected);
        score[k] = Miss(k, projected, tau);
      } else {
        score[k] = rank[k] == 0 ? Objective(t[k]) : Miss(k, t[k], tau);
      }
      if (status[k] == AllocStatus::kInvalid || !(score[k] == score[k])) continue;
      if (best < 0 || BetterAnswer(rank[k], score[k], rank[best], score[best])) best = k;
    }
    if (best < 0) {
      // tau not finite, or no table gives a usable answer: the current table reports it.
      const int k = current_ >= 0 ? current_ : 0;
      HoldInto(k);
      double zero[2 * kMaxThrusters] = {};
      const AllocStatus s = allocators_[k].Command(zero, AllocStatus::kInvalid, commands, produced);
      ToOwnFrames(k, commands);
      return s;
    }
    int chosen = best;
    const double h = options_.hysteresis;
    if (h > 0.0 && current_ >= 0 && current_ != best) {
      const int c = current_;
      if (status[c] != AllocStatus::kInvalid && rank[c] == rank[best] && score[best] >= (1.0 - h) * score[c]) {
        chosen = c;
      }
    }
    switched_ = current_ >= 0 && chosen != current_;
    if (switched_) ++switches_;
    current_ = chosen;
    HoldInto(chosen);
    const AllocStatus s = allocators_[chosen].Command(t[chosen], status[chosen], commands, produced);
    ToOwnFrames(chosen, commands);
    return s;
  }

  /// Pseudoinverse allocation (no sector, no limit: allocator.hpp's AllocatePinv on the first
  /// table), commands in the thrusters' own frames. Returns kOk or kInvalid.
  AllocStatus AllocatePinv(const double tau[3], ThrusterCommand* commands) noexcept {
    if (!ready_) return AllocStatus::kInvalid;
    HoldInto(0);
    const AllocStatus s = allocators_[0].AllocatePinv(tau, commands);
    ToOwnFrames(0, commands);
    return s;
  }

  /// Commands for mounting-frame forces `own` given in the thrusters' own frames (an external
  /// allocation, e.g. an online optimum): thrust, angle in (-pi, pi] (no sector clamp), speed, with
  /// the idle hold. Returns true when the deadband zeroed a thruster. Does not change the combination.
  bool ConvertOwn(const double* own, ThrusterCommand* commands) noexcept {
    if (!ready_) return false;
    double t[2 * kMaxThrusters];
    for (int i = 0; i < n_; ++i) {
      const double cs = cos_[0][i], sn = sin_[0][i];
      t[2 * i] = Offset(0, i) != 0.0 ? cs * own[2 * i] + sn * own[2 * i + 1] : own[2 * i];
      t[2 * i + 1] = Offset(0, i) != 0.0 ? -sn * own[2 * i] + cs * own[2 * i + 1] : own[2 * i + 1];
    }
    HoldInto(0);
    const bool zeroed = allocators_[0].ConvertThrust(t, /*sector=*/false, commands);
    ToOwnFrames(0, commands);
    return zeroed;
  }

  /// The force A~ T~ that `commands` (in the thrusters' own frames) produce.
  void Produced(const ThrusterCommand* commands, double produced[3]) const noexcept {
    for (int a = 0; a < 3; ++a) produced[a] = 0.0;
    if (!ready_) return;
    const double* A = views_[0].data().A;
    const int m = 2 * n_;
    for (int i = 0; i < n_; ++i) {
      // Table 0's columns of thruster i act on its forces in table 0's frame.
      const double cs = cos_[0][i], sn = sin_[0][i];
      const double tx = cs * commands[i].tx + sn * commands[i].ty;
      const double ty = -sn * commands[i].tx + cs * commands[i].ty;
      for (int a = 0; a < 3; ++a) produced[a] += A[a * m + 2 * i] * tx + A[a * m + 2 * i + 1] * ty;
    }
  }

 private:
  // The miss of combination k's forces t: sum_a ((A~ t - tau)_a / S_a)^2, S the set's first table's scale.
  double Miss(int k, const double* t, const double tau[3]) const noexcept {
    const double inv[3] = {views_[0].inv_scale(0), views_[0].inv_scale(1), views_[0].inv_scale(2)};
    return SetMiss(views_[k].data().A, t, n_, tau, inv);
  }

  // The mount of thruster i's piece in combination k (the table's mount angle) minus its own.
  double Offset(int k, int i) const noexcept { return offset_[k][i]; }

  // Hands the held angles to table k's allocator, in its pieces' frames.
  void HoldInto(int k) noexcept {
    double a[kMaxThrusters];
    for (int i = 0; i < n_; ++i) a[i] = last_angle_[i] - Offset(k, i);
    allocators_[k].SetAngles(a);
  }

  // Commands of table k -> each thruster's own mounting frame; remembers the angles.
  void ToOwnFrames(int k, ThrusterCommand* commands) noexcept {
    for (int i = 0; i < n_; ++i) {
      ThrusterCommand& c = commands[i];
      const double d = Offset(k, i);
      if (d != 0.0) {
        const double cs = cos_[k][i];
        const double sn = sin_[k][i];
        const double tx = c.tx;
        const double ty = c.ty;
        c.tx = cs * tx - sn * ty;
        c.ty = sn * tx + cs * ty;
        c.theta = Wrap(c.theta + d);
      }
      last_angle_[i] = c.theta;
    }
  }

  static double Wrap(double a) noexcept {
    constexpr double kPi = 3.14159265358979323846;
    double w = a;
    while (w > kPi) w -= 2.0 * kPi;
    while (w <= -kPi) w += 2.0 * kPi;
    return w;
  }

  TableSetData data_{};
  TableView views_[kMaxCombinationTables]{};
  Allocator allocators_[kMaxCombinationTables]{};
  CombinationOptions options_{};
  double weight_[kMaxThrusters] = {};
  double swing_weight_[kMaxThrusters] = {};
  double last_angle_[kMaxThrusters] = {};
  double offset_[kMaxCombinationTables][kMaxThrusters] = {};  // table k's mount of unit i minus its own
  double cos_[kMaxCombinationTables][kMaxThrusters] = {};  // rotation of table k's frame of unit i into its own
  double sin_[kMaxCombinationTables][kMaxThrusters] = {};
  int count_ = 0;
  int n_ = 0;
  int current_ = -1;
  long switches_ = 0;
  bool switched_ = false;
  bool ready_ = false;
};

}  // namespace thrustlut

// thrustlut runtime: allocation with failure configurations (docs/capability.md#failure-tables).
//
// A failure set holds the intact table and one table per single failure of a redundancy group,
// each for the remaining thrusters (their own A~, P, V2: every guarantee of allocator.hpp holds in
// each). SetConfiguration(k) switches to configuration k in bounded time (the remaining units take
// over the angles last commanded); the failed thrusters are commanded zero thrust and hold their
// angle; the status words are Allocator's. A configuration without authority (rank < 3 left) has
// no table: its thrusters are all commanded zero and Allocate returns kSaturated.
//
// Consequence analysis: for the present tau, the configurations that could not give it (a bit per
// configuration: its table's lookup saturates, or, for a box table with its nodes' utilisation
// stored, the blend of the utilisation exceeds 1; or it has no authority and tau != 0), one table
// lookup per configuration, no state changed; and the worst capacity margin 1 - rho over the
// failure configurations (rho the fraction of the direction's capacity tau uses) where every
// failure table is a capacity-shell table or has utilisation.
//
// Standard library only, C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "thrustlut/allocator.hpp"
#include "thrustlut/capacity_shells.hpp"
#include "thrustlut/table_view.hpp"

namespace thrustlut {

/// Most configurations of a failure set: intact plus one per thruster of the largest layout.
inline constexpr int kMaxConfigurations = kMaxThrusters + 1;

/// Raw, non-owning description of a failure set (what the HDF5 loader provides). Lengths in elements.
struct ConfigurationData {
  int count = 0;                      ///< configurations, 1..kMaxConfigurations; 0 is intact
  const TableData* tables = nullptr;  ///< [count]; a configuration without authority: ignored
  std::size_t tables_length = 0;
  int thrusters = 0;                  ///< n of the intact layout
  const std::int8_t* active = nullptr;  ///< [count][n] 1: the thruster works in that configuration
  std::size_t active_length = 0;
  const std::int8_t* authority = nullptr;  ///< [count] 1: it has a table (rank 3 left)
  std::size_t authority_length = 0;
  /// Optional (null: none): the exact utilisation u >= 0 (or +infinity) of every node of every box
  /// table with authority, configuration after configuration, each table's nodes in its T order
  /// (docs/capability.md#consequence-analysis). u(tau) is the smallest factor on the thrust limits
  /// that makes tau attainable; the consequence analysis then flags a configuration where the
  /// trilinear blend of u exceeds 1, instead of where the lookup saturates.
  const double* utilisation = nullptr;
  std::size_t utilisation_length = 0;
};

/// Why a ConfigurationData cannot be used.
enum class ConfigurationError : std::uint8_t {
  kNone = 0,
  kCount,       ///< count outside [1, kMaxConfigurations], thrusters outside [2, kMaxThrusters], or a null array
  kBufferSize,  ///< a length does not match count or thrusters
  kIntact,      ///< configuration 0 is not every thruster with authority
  kTable,       ///< a table is invalid (ConfigurationCheck::table_check says why)
  kMismatch,    ///< a table's thruster count differs from its configuration's working thrusters
  kUtilisation,  ///< utilisation given but not one value >= 0 (or +infinity) per node of every box table
};

constexpr const char* ToString(ConfigurationError e) noexcept {
  switch (e) {
    case ConfigurationError::kNone: return "valid";
    case ConfigurationError::kCount: return "a failure set holds 1 to 17 configurations of 2 to 16 thrusters, and its arrays must not be null";
    case ConfigurationError::kBufferSize: return "declared size does not match the buffer length";
    case ConfigurationError::kIntact: return "configuration 0 must be intact: every thruster working, with a table";
    case ConfigurationError::kTable: return "a table of the failure set is invalid";
    case ConfigurationError::kMismatch: return "a table must have exactly its configuration's working thrusters";
    case ConfigurationError::kUtilisation: return "utilisation must hold one value >= 0 (or +infinity) per node of every box table with authority";
  }
  return "unknown error";
}

struct ConfigurationCheck {
  ConfigurationError error = ConfigurationError::kNone;
  int configuration = -1;  ///< the configuration at fault (kTable, kMismatch), else -1
  TableCheck table_check;
  constexpr bool ok() const noexcept { return error == ConfigurationError::kNone; }
};

/// What the consequence analysis found for one tau.
struct Consequence {
  std::uint32_t lost = 0;  ///< bit k set: configuration k could not give tau (bit 0: intact)
  /// min over failure configurations of 1 - rho (rho = |tau|_c / capacity along tau's direction:
  /// > 0 inside, < 0 beyond; -infinity when a configuration without authority would have to give a
  /// tau != 0); for a box table with stored utilisation, 1 - (its blend of u), a lower bound of the
  /// exact margin 1 - u(tau). NaN unless every failure configuration with authority is a
  /// capacity-shell table or has utilisation.
  double worst_margin = std::numeric_limits<double>::quiet_NaN();
  /// margin[k]: configuration k's own margin, as worst_margin's terms (1 - rho, or 1 - the blend
  /// of u; the smallest over a combination set's tables' rho or u); -infinity without authority
  /// and tau != 0, 1 without authority and tau = 0 (nothing asked of it); NaN where its tables
  /// give no measure (a box table without utilisation), for a tau that is not finite, or k >= the
  /// set's configurations. For a finite tau worst_margin is the min of margin[1 ..] when none of
  /// them is NaN, else NaN.
  double margin[kMaxConfigurations] = {};
};

/// Pieces shared by the failure-set allocators (ConfigurationAllocator here, and
/// CombinationConfigurationAllocator in combination_configuration_allocator.hpp).
namespace failure_detail {

/// The checks both kinds of failure-set data share: counts, null arrays, lengths and an intact
/// configuration 0 (every thruster working, with authority). `tables_null`, `tables_length`: the
/// per-configuration tables' (or sets') array.
inline ConfigurationError CheckShape(int count, bool tables_null, std::size_t tables_length, int thrusters,
                                     const std::int8_t* active, std::size_t active_length,
                                     const std::int8_t* authority, std::size_t authority_length) noexcept {
  if (count < 1 || count > kMaxConfigurations || thrusters < 2 || thrusters > kMaxThrusters || tables_null ||
      active == nullptr || authority == nullptr) {
    return ConfigurationError::kCount;
  }
  const std::size_t c = static_cast<std::size_t>(count), n = static_cast<std::size_t>(thrusters);
  if (tables_length != c || active_length != c * n || authority_length != c) return ConfigurationError::kBufferSize;
  bool intact = authority[0] == 1;
  for (std::size_t i = 0; i < n; ++i) intact = intact && active[i] == 1;
  return intact ? ConfigurationError::kNone : ConfigurationError::kIntact;
}

/// map[i]: thruster i's index among the working ones of an active row (1: works), -1 when failed.
/// Returns how many work.
inline int MapWorking(const std::int8_t* active_row, int n, int* map) noexcept {
  int working = 0;
  for (int i = 0; i < n; ++i) map[i] = active_row[i] == 1 ? working++ : -1;
  return working;
}

/// The angle a in (-pi, pi].
inline double WrapPi(double a) noexcept {
  const double two_pi = 6.283185307179586;
  a = std::fmod(a, two_pi);
  if (a > 3.141592653589793) a -= two_pi;
  if (a <= -3.141592653589793) a += two_pi;
  return a;
}

/// The intact layout's commands from a configuration's: thruster i takes sub[map[i]] (and holds
/// its angle), a failed one (map[i] < 0, or map null: no authority) zero thrust at its held angle.
inline void MergeCommands(const ThrusterCommand* sub, const int* map, int n, const double* mount, double* held,
                          ThrusterCommand* commands) noexcept {
  for (int i = 0; i < n; ++i) {
    const int j = map != nullptr ? map[i] : -1;
    if (j >= 0) {
      commands[i] = sub[j];
      held[i] = sub[j].theta;
    } else {
      commands[i] = ThrusterCommand{};
      commands[i].theta = held[i];
      commands[i].azimuth = WrapPi(mount[i] + held[i]);
      commands[i].held = true;
    }
  }
}

/// The angles table allocators take on a switch: the working thrusters' held ones, in order.
inline void WorkingAngles(const int* map, int n, const double* held, double* angles) noexcept {
  for (int i = 0; i < n; ++i) {
    if (map[i] >= 0) angles[map[i]] = held[i];
  }
}

/// Upper bound of u(tau) from a box table's node utilisations u: tau brought into the box by the
/// largest alpha in (0, 1] (the box holds 0), the trilinear blend of the cell's u there, divided
/// by alpha. u is a gauge of the (convex) attainable set: convex and homogeneous, so by Jensen the
/// result bounds u(tau) from above, and 1 or less proves tau attainable. A used corner with
/// u = infinity gives infinity.
inline double UtilisationBound(const TableView& v, const double* u, const double tau[3]) noexcept {
  const double alpha = v.BoxFactor(tau);
  // A box face at exactly 0 with tau beyond it: the table says nothing that way.
  if (!(alpha > 0.0)) return std::numeric_limits<double>::infinity();
  int cell[3];
  double f[3];
  for (int a = 0; a < 3; ++a) v.Locate(a, alpha * tau[a], &cell[a], &f[a]);
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    const int bx = (k >> 2) & 1, by = (k >> 1) & 1, bn = k & 1;
    const double w = (bx ? f[0] : 1.0 - f[0]) * (by ? f[1] : 1.0 - f[1]) * (bn ? f[2] : 1.0 - f[2]);
    if (w == 0.0) continue;
    const double uk = u[v.NodeIndex(cell[0] + bx, cell[1] + by, cell[2] + bn)];
    if (!(uk <= std::numeric_limits<double>::max())) return std::numeric_limits<double>::infinity();
    sum += w * uk;
  }
  return sum / alpha;
}

/// Whether a utilisation array holds only values >= 0 or +infinity (refuses NaN).
inline bool UtilisationValues(const double* u, std::size_t length) noexcept {
  for (std::size_t j = 0; j < length; ++j) {
    if (!(u[j] >= 0.0)) return false;
  }
  return true;
}

/// The consequence rule on one table (its allocator `a`; `u` its stored node utilisation or null):
/// whether the table shows tau attainable. A box table with u: its blend bound <= 1; a
/// capacity-shell table: rho <= 1 from one face search (no blend is needed); another box table:
/// its lookup (Allocator::Forces) does not saturate. *least takes the min of itself and the bound
/// or rho; *measured is cleared when the table gives neither (a box table without u, or an
/// invalid shell answer).
inline bool TableAttainable(const Allocator& a, const double* u, const double tau[3], double* least,
                            bool* measured) noexcept {
  const TableView& v = a.view();
  if (u != nullptr) {
    const double b = UtilisationBound(v, u, tau);
    *least = b < *least ? b : *least;
    return b <= 1.0;
  }
  if (v.capacity_shells()) {
    double rho = 0.0;
    const int s = capacity_shells::Status(v, tau, &rho);
    if (s == capacity_shells::kInvalid) *measured = false;
    if (s != capacity_shells::kInvalid) *least = rho < *least ? rho : *least;
    return s == capacity_shells::kOk;
  }
  double t[2 * kMaxThrusters];
  const AllocStatus s = a.Forces(tau, t);
  *measured = false;
  return !(s == AllocStatus::kSaturated || s == AllocStatus::kInfeasible || s == AllocStatus::kInvalid);
}

/// What both failure-set allocators share (ConfigurationAllocator, CombinationConfigurationAllocator):
/// the configurations' working maps, the active configuration, the held angles, switching, the
/// commands of the intact layout and the consequence analysis' bookkeeping. `Derived` provides
/// Resume(k, angles) (hand the held angles to configuration k's allocator), AllocateIn(k, tau,
/// sub, produced, pinv) (its allocation of the working units) and Attainable(k, tau, &least,
/// &measured) (whether configuration k shows tau attainable: TableAttainable over its tables).
template <class Derived>
class ConfiguredAllocatorBase {
 public:
  constexpr bool ready() const noexcept { return count_ > 0; }
  constexpr int configurations() const noexcept { return count_; }
  constexpr int thrusters() const noexcept { return n_; }
  /// The active configuration (0: intact).
  constexpr int configuration() const noexcept { return active_; }
  /// Configuration k has a table or set (rank 3 left).
  constexpr bool authority(int k) const noexcept { return k >= 0 && k < count_ && authority_[k]; }
  /// Thruster i works in configuration k.
  constexpr bool working(int k, int i) const noexcept { return k >= 0 && k < count_ && i >= 0 && i < n_ && map_[k][i] >= 0; }

  /// Switches to configuration k: the working thrusters keep the angles last commanded, the
  /// failed ones hold theirs. O(n), no heap. Returns false (and changes nothing) for a k out of range.
  bool SetConfiguration(int k) noexcept {
    if (k < 0 || k >= count_) return false;
    active_ = k;
    if (authority_[k]) {
      double angles[kMaxThrusters];
      WorkingAngles(map_[k], n_, held_, angles);
      static_cast<Derived*>(this)->Resume(k, angles);
    }
    return true;
  }

  /// Allocation in the active configuration: commands[0 .. thrusters()-1] for the intact layout's
  /// thrusters; a failed thruster gets zero thrust at its held angle (held = true). `produced`: the
  /// force the commands give (zero without authority).
  AllocStatus Allocate(const double tau[3], ThrusterCommand* commands, double* produced = nullptr) noexcept {
    return Run(tau, commands, produced, false);
  }

  /// The pseudoinverse of the active configuration's remaining thrusters (Allocator::AllocatePinv:
  /// no sector, no limit), the failed ones zero at their held angle. Returns kOk or kInvalid
  /// (kSaturated without authority).
  AllocStatus AllocatePinv(const double tau[3], ThrusterCommand* commands) noexcept {
    return Run(tau, commands, nullptr, true);
  }

  /// The consequence analysis of tau (TableAttainable on each table): no state changed, bounded
  /// time. A non-finite tau: every bit set. A configuration without authority loses every tau != 0.
  Consequence Analyse(const double tau[3]) const noexcept {
    Consequence out;
    if (!ready()) return out;
    const bool finite = std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
    const bool zero = tau[0] == 0.0 && tau[1] == 0.0 && tau[2] == 0.0;
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    for (double& m : out.margin) m = kNaN;
    bool margins = true;
    double worst = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      bool lost = !finite;
      if (finite && !authority_[k]) {
        lost = !zero;
        out.margin[k] = zero ? 1.0 : -std::numeric_limits<double>::infinity();  // nothing to give it
      }
      if (finite && authority_[k]) {
        bool measured = true;
        double least = std::numeric_limits<double>::infinity();  // the smallest bound or rho
        lost = !static_cast<const Derived*>(this)->Attainable(k, tau, &least, &measured);
        if (measured) out.margin[k] = 1.0 - least;
        if (k > 0 && !measured) margins = false;
      }
      if (k > 0 && finite && out.margin[k] < worst) worst = out.margin[k];
      if (lost) out.lost |= std::uint32_t{1} << k;
    }
    if (margins && count_ > 1) out.worst_margin = worst;
    return out;
  }

 protected:
  // The shape checks (CheckShape), then the working maps and authority of every configuration.
  ConfigurationError Bind(int count, bool tables_null, std::size_t tables_length, int thrusters, const std::int8_t* active,
                          std::size_t active_length, const std::int8_t* authority, std::size_t authority_length) noexcept {
    const ConfigurationError e = CheckShape(count, tables_null, tables_length, thrusters, active, active_length, authority,
                                            authority_length);
    if (e != ConfigurationError::kNone) return e;
    count_ = count;
    n_ = thrusters;
    for (int k = 0; k < count_; ++k) {
      working_[k] = MapWorking(active + static_cast<std::size_t>(k) * static_cast<std::size_t>(n_), n_, map_[k]);
      authority_[k] = authority[k] == 1;
    }
    return e;
  }

  AllocStatus Run(const double tau[3], ThrusterCommand* commands, double* produced, bool pinv) noexcept {
    if (!ready()) {
      if (produced != nullptr) produced[0] = produced[1] = produced[2] = 0.0;
      return AllocStatus::kInvalid;
    }
    const int k = active_;
    ThrusterCommand sub[kMaxThrusters];
    AllocStatus status = AllocStatus::kSaturated;
    if (authority_[k]) {
      status = static_cast<Derived*>(this)->AllocateIn(k, tau, sub, produced, pinv);
    } else if (produced != nullptr) {
      produced[0] = produced[1] = produced[2] = 0.0;
    }
    MergeCommands(sub, authority_[k] ? map_[k] : nullptr, n_, mount_, held_, commands);
    return status;
  }

  int map_[kMaxConfigurations][kMaxThrusters] = {};  // intact thruster -> its index in configuration k, -1 failed
  int working_[kMaxConfigurations] = {};             // working thrusters of configuration k
  bool authority_[kMaxConfigurations] = {};
  double held_[kMaxThrusters] = {};   // last commanded angle per intact thruster
  double mount_[kMaxThrusters] = {};  // the intact layout's mount angles
  int count_ = 0;
  int n_ = 0;
  int active_ = 0;
};

}  // namespace failure_detail

class ConfigurationAllocator : public failure_detail::ConfiguredAllocatorBase<ConfigurationAllocator> {
 public:
  /// An allocator with no set; ready() is false and Allocate() returns kInvalid.
  ConfigurationAllocator() noexcept = default;

  /// Checks `data` (result in *check when not null) and makes one Allocator per configuration with
  /// authority, each with `options`. Starts in configuration 0 (intact).
  explicit ConfigurationAllocator(const ConfigurationData& data, const AllocatorOptions& options = {},
                                  ConfigurationCheck* check = nullptr) noexcept {
    ConfigurationCheck c;
    Validate(data, options, &c);
    if (check != nullptr) *check = c;
    if (!c.ok()) count_ = 0;  // held_ starts at 0 (its initialiser)
  }

  /// The table allocator of configuration k (its thrusters are the working ones, in order).
  constexpr const Allocator& table_allocator(int k) const noexcept { return alloc_[k]; }

  // Inherited: ready, configurations, thrusters, configuration, authority, working,
  // SetConfiguration, Allocate, AllocatePinv and Analyse (one lookup per configuration: a box
  // table with stored utilisation blends its cell's node utilisations, a capacity-shell table takes
  // rho from its face search, another box table flags where its lookup saturates).

 private:
  friend class failure_detail::ConfiguredAllocatorBase<ConfigurationAllocator>;

  void Resume(int k, const double* angles) noexcept { alloc_[k].SetAngles(angles); }
  AllocStatus AllocateIn(int k, const double tau[3], ThrusterCommand* sub, double* produced, bool pinv) noexcept {
    return pinv ? alloc_[k].AllocatePinv(tau, sub) : alloc_[k].Allocate(tau, sub, produced);
  }
  bool Attainable(int k, const double tau[3], double* least, bool* measured) const noexcept {
    return failure_detail::TableAttainable(alloc_[k], utilisation_[k], tau, least, measured);
  }

  void Validate(const ConfigurationData& d, const AllocatorOptions& options, ConfigurationCheck* c) noexcept {
    c->error = Bind(d.count, d.tables == nullptr, d.tables_length, d.thrusters, d.active, d.active_length, d.authority,
                    d.authority_length);
    if (!c->ok()) return;
    for (int k = 0; k < count_; ++k) {
      if (!authority_[k]) continue;
      const TableView view = TableView::Create(d.tables[k], &c->table_check);
      if (!c->table_check.ok()) {
        c->error = ConfigurationError::kTable;
        c->configuration = k;
        return;
      }
      if (view.thrusters() != working_[k]) {
        c->error = ConfigurationError::kMismatch;
        c->configuration = k;
        return;
      }
      alloc_[k] = Allocator(view, options);
    }
    if (d.utilisation != nullptr && !TakeUtilisation(d)) {
      c->error = ConfigurationError::kUtilisation;
      return;
    }
    for (int i = 0; i < n_; ++i) mount_[i] = d.tables[0].mount_angle[i];
  }

  // Points utilisation_[k] into d.utilisation for each box table with authority; false (none
  // taken) unless the length is their nodes' total and every value is >= 0 or +infinity.
  bool TakeUtilisation(const ConfigurationData& d) noexcept {
    std::size_t total = 0;
    for (int k = 0; k < count_; ++k) {
      if (!authority_[k]) continue;
      if (alloc_[k].view().shells()) return false;
      total += static_cast<std::size_t>(alloc_[k].view().nodes());
    }
    if (total != d.utilisation_length || !failure_detail::UtilisationValues(d.utilisation, total)) return false;
    std::size_t at = 0;
    for (int k = 0; k < count_; ++k) {
      if (!authority_[k]) continue;
      utilisation_[k] = d.utilisation + at;
      at += static_cast<std::size_t>(alloc_[k].view().nodes());
    }
    return true;
  }

  Allocator alloc_[kMaxConfigurations];
  const double* utilisation_[kMaxConfigurations] = {};  // box tables' node utilisations, or null
};

}  // namespace thrustlut

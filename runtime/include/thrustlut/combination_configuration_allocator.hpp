// thrustlut runtime: allocation with failure configurations of a layout whose allowed sets are not
// all convex (forbidden zones, sectors wider than 90 deg; docs/capability.md#failure-tables).
//
// The failure set of such a layout holds, for the intact layout and for each single failure of a
// redundancy group, a combination set of the remaining thrusters (combination_allocator.hpp: one
// convex table per retained combination of pieces, the best answer chosen with hysteresis). This
// allocator is ConfigurationAllocator with a CombinationAllocator in place of each table's
// Allocator: SetConfiguration(k) switches in bounded time (the remaining units take over the
// angles last commanded, the new set starts without a current combination), the failed thrusters
// are commanded zero thrust and hold their angle, the status words are Allocator's. Every command of
// a working unit lies in one of its pieces: never inside a zone, never outside its sector.
//
// Consequence analysis: tau is attainable after a failure when some combination can give it, so a
// configuration is flagged when none of its tables shows tau attainable (the rule of
// ConfigurationAllocator::Analyse applied to each table: the blend of stored node utilisation, a
// capacity shell's rho, or the lookup's saturation). The margin of a configuration is
// 1 - min over its tables of (blended u or rho). Cost: one lookup per table of every
// configuration (at most kMaxConfigurations x kMaxCombinationTables).
//
// State: one CombinationAllocator (about 30 KB) per configuration, about 0.5 MB in all: make it
// static or create it at start-up, not on a real-time thread's stack. Standard library only,
// C++17, no heap, no exceptions, no I/O, no globals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"

namespace thrustlut {

/// Raw, non-owning description of a failure set of combination sets. Lengths in elements.
struct CombinationConfigurationData {
  int count = 0;                          ///< configurations, 1..kMaxConfigurations; 0 is intact
  const TableSetData* sets = nullptr;     ///< [count]; a configuration without authority: ignored
  std::size_t sets_length = 0;
  int thrusters = 0;                      ///< n of the intact layout
  const std::int8_t* active = nullptr;    ///< [count][n] 1: the thruster works in that configuration
  std::size_t active_length = 0;
  const std::int8_t* authority = nullptr; ///< [count] 1: it has a set (rank 3 left)
  std::size_t authority_length = 0;
  /// Optional (null: none): the exact utilisation u >= 0 (or +infinity) of every node of every box
  /// table (capacity-shell tables take none: their rho serves), configuration after configuration
  /// (those with authority), each set's tables in order, each table's nodes in its T order; u of a
  /// table is its own combination's (ConfigurationData::utilisation).
  const double* utilisation = nullptr;
  std::size_t utilisation_length = 0;
};

struct CombinationConfigurationCheck {
  ConfigurationError error = ConfigurationError::kNone;
  int configuration = -1;   ///< the configuration at fault (kTable, kMismatch), else -1
  TableSetCheck set_check;  ///< kTable: its set's own check
  constexpr bool ok() const noexcept { return error == ConfigurationError::kNone; }
};

class CombinationConfigurationAllocator {
 public:
  /// An allocator with no set; ready() is false and Allocate() returns kInvalid.
  CombinationConfigurationAllocator() noexcept = default;

  /// Checks `data` (result in *check when not null) and makes one CombinationAllocator per
  /// configuration with authority, each with `options`. Starts in configuration 0 (intact).
  explicit CombinationConfigurationAllocator(const CombinationConfigurationData& data,
                                             const CombinationOptions& options = {},
                                             CombinationConfigurationCheck* check = nullptr) noexcept {
    CombinationConfigurationCheck c;
    Validate(data, options, &c);
    if (check != nullptr) *check = c;
    if (!c.ok()) count_ = 0;
  }

  constexpr bool ready() const noexcept { return count_ > 0; }
  constexpr int configurations() const noexcept { return count_; }
  constexpr int thrusters() const noexcept { return n_; }
  /// The active configuration (0: intact).
  constexpr int configuration() const noexcept { return active_; }
  /// Configuration k has a set (rank 3 left).
  constexpr bool authority(int k) const noexcept { return k >= 0 && k < count_ && authority_[k]; }
  /// Thruster i works in configuration k.
  constexpr bool working(int k, int i) const noexcept { return k >= 0 && k < count_ && i >= 0 && i < n_ && map_[k][i] >= 0; }
  /// The combination allocator of configuration k (its thrusters are the working ones, in order).
  constexpr const CombinationAllocator& set_allocator(int k) const noexcept { return sets_[k]; }
  /// The combination (table of the active configuration's set) the last Allocate chose; -1 before
  /// the first since the last switch, or without authority.
  int combination() const noexcept { return authority_[active_] ? sets_[active_].combination() : -1; }

  /// Switches to configuration k: the working thrusters keep the angles last commanded, the failed
  /// ones hold theirs, and the set starts without a current combination (its best answer is taken
  /// at the next call). O(n), no heap. Returns false (and changes nothing) for a k out of range.
  bool SetConfiguration(int k) noexcept {
    if (k < 0 || k >= count_) return false;
    active_ = k;
    if (authority_[k]) {
      double angles[kMaxThrusters];
      failure_detail::WorkingAngles(map_[k], n_, held_, angles);
      sets_[k].Reset();
      sets_[k].SetAngles(angles);
    }
    return true;
  }

  /// Allocation in the active configuration: commands[0 .. thrusters()-1] for the intact layout's
  /// thrusters in their own mounting frames; a failed thruster gets zero thrust at its held angle
  /// (held = true). `produced`: the force the commands give (zero without authority).
  AllocStatus Allocate(const double tau[3], ThrusterCommand* commands, double* produced = nullptr) noexcept {
    return Run(tau, commands, produced, false);
  }

  /// The pseudoinverse of the active configuration's remaining thrusters (no sector, no limit), the
  /// failed ones zero at their held angle. Returns kOk or kInvalid (kSaturated without authority).
  AllocStatus AllocatePinv(const double tau[3], ThrusterCommand* commands) noexcept {
    return Run(tau, commands, nullptr, true);
  }

  /// The consequence analysis of tau (see the file comment): no state changed, bounded time. A
  /// non-finite tau: every bit set.
  Consequence Analyse(const double tau[3]) const noexcept {
    Consequence out;
    if (!ready()) return out;
    const bool finite = std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
    const bool zero = tau[0] == 0.0 && tau[1] == 0.0 && tau[2] == 0.0;
    bool margins = true;
    double worst = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      bool lost = !finite;
      if (finite && !authority_[k]) lost = !zero;
      if (finite && authority_[k]) {
        bool measured = true;
        double least = std::numeric_limits<double>::infinity();  // min over tables of u or rho
        lost = !AnyAttainable(k, tau, &least, &measured);
        if (k > 0 && measured) {
          const double m = 1.0 - least;
          worst = m < worst ? m : worst;
        }
        if (k > 0 && !measured) margins = false;
      }
      if (k > 0 && !authority_[k] && !zero) worst = -std::numeric_limits<double>::infinity();
      if (lost) out.lost |= std::uint32_t{1} << k;
    }
    if (margins && count_ > 1) out.worst_margin = worst;
    return out;
  }

 private:
  // Whether some table of configuration k shows tau attainable; *least: the smallest blended u or
  // rho over its tables, *measured false when a table gives neither (a box table without
  // utilisation, or an invalid shell answer).
  bool AnyAttainable(int k, const double tau[3], double* least, bool* measured) const noexcept {
    const CombinationAllocator& set = sets_[k];
    bool any = false;
    for (int j = 0; j < set.combinations(); ++j) {
      const Allocator& a = set.table_allocator(j);
      const TableView& v = a.view();
      if (utilisation_[k][j] != nullptr) {
        const double u = failure_detail::UtilisationBound(v, utilisation_[k][j], tau);
        any = any || u <= 1.0;
        *least = u < *least ? u : *least;
      } else if (v.capacity_shells()) {
        double rho = 0.0;
        const int s = capacity_shells::Status(v, tau, &rho);
        any = any || s == capacity_shells::kOk;
        if (s == capacity_shells::kInvalid) *measured = false;
        if (s != capacity_shells::kInvalid) *least = rho < *least ? rho : *least;
      } else {
        double t[2 * kMaxThrusters];
        const AllocStatus s = a.Forces(tau, t);
        any = any || !(s == AllocStatus::kSaturated || s == AllocStatus::kInfeasible || s == AllocStatus::kInvalid);
        *measured = false;
      }
    }
    return any;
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
      status = pinv ? sets_[k].AllocatePinv(tau, sub) : sets_[k].Allocate(tau, sub, produced);
    } else if (produced != nullptr) {
      produced[0] = produced[1] = produced[2] = 0.0;
    }
    failure_detail::MergeCommands(sub, authority_[k] ? map_[k] : nullptr, n_, mount_, held_, commands);
    return status;
  }

  void Validate(const CombinationConfigurationData& d, const CombinationOptions& options,
                CombinationConfigurationCheck* c) noexcept {
    c->error = failure_detail::CheckShape(d.count, d.sets == nullptr, d.sets_length, d.thrusters, d.active,
                                          d.active_length, d.authority, d.authority_length);
    if (!c->ok()) return;
    const std::size_t n = static_cast<std::size_t>(d.thrusters);
    count_ = d.count;
    n_ = d.thrusters;
    for (int k = 0; k < count_; ++k) {
      const int working = failure_detail::MapWorking(d.active + static_cast<std::size_t>(k) * n, n_, map_[k]);
      authority_[k] = d.authority[k] == 1;
      if (!authority_[k]) continue;
      sets_[k] = CombinationAllocator(d.sets[k], options, &c->set_check);
      if (!sets_[k].ready()) {
        c->error = ConfigurationError::kTable;
        c->configuration = k;
        return;
      }
      if (sets_[k].thrusters() != working) {
        c->error = ConfigurationError::kMismatch;
        c->configuration = k;
        return;
      }
    }
    if (d.utilisation != nullptr && !TakeUtilisation(d)) {
      c->error = ConfigurationError::kUtilisation;
      return;
    }
    for (int i = 0; i < n_; ++i) mount_[i] = d.sets[0].mount_angle[i];
  }

  // Points utilisation_[k][j] into d.utilisation for every box table of every set with authority
  // (shell tables are skipped); false (none taken) unless the length is their nodes' total and
  // every value is >= 0 or +inf.
  bool TakeUtilisation(const CombinationConfigurationData& d) noexcept {
    std::size_t total = 0;
    for (int k = 0; k < count_; ++k) {
      for (int j = 0; authority_[k] && j < sets_[k].combinations(); ++j) {
        const TableView& v = sets_[k].table_allocator(j).view();
        if (!v.shells()) total += static_cast<std::size_t>(v.nodes());
      }
    }
    if (total != d.utilisation_length || !failure_detail::UtilisationValues(d.utilisation, total)) return false;
    std::size_t at = 0;
    for (int k = 0; k < count_; ++k) {
      for (int j = 0; authority_[k] && j < sets_[k].combinations(); ++j) {
        const TableView& v = sets_[k].table_allocator(j).view();
        if (v.shells()) continue;
        utilisation_[k][j] = d.utilisation + at;
        at += static_cast<std::size_t>(v.nodes());
      }
    }
    return true;
  }

  CombinationAllocator sets_[kMaxConfigurations];
  int map_[kMaxConfigurations][kMaxThrusters] = {};  // intact thruster -> its index in configuration k, -1 failed
  bool authority_[kMaxConfigurations] = {};
  const double* utilisation_[kMaxConfigurations][kMaxCombinationTables] = {};  // box tables' node u, or null
  double held_[kMaxThrusters] = {};   // last commanded angle per intact thruster (own mounting frame)
  double mount_[kMaxThrusters] = {};  // the intact layout's own mount angles
  int count_ = 0;
  int n_ = 0;
  int active_ = 0;
};

}  // namespace thrustlut

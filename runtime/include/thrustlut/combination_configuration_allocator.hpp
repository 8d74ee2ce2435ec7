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

class CombinationConfigurationAllocator
    : public failure_detail::ConfiguredAllocatorBase<CombinationConfigurationAllocator> {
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

  /// The combination allocator of configuration k (its thrusters are the working ones, in order).
  constexpr const CombinationAllocator& set_allocator(int k) const noexcept { return sets_[k]; }
  /// The combination (table of the active configuration's set) the last Allocate chose; -1 before
  /// the first since the last switch, or without authority.
  int combination() const noexcept { return authority_[active_] ? sets_[active_].combination() : -1; }

  // Inherited: ready, configurations, thrusters, configuration, authority, working, Allocate,
  // AllocatePinv (the active set's first table's pseudoinverse), Analyse (see the file comment) and
  // SetConfiguration, which here also clears the new set's current combination: its best answer
  // is taken at the next call.

 private:
  friend class failure_detail::ConfiguredAllocatorBase<CombinationConfigurationAllocator>;

  void Resume(int k, const double* angles) noexcept {
    sets_[k].Reset();
    sets_[k].SetAngles(angles);
  }
  AllocStatus AllocateIn(int k, const double tau[3], ThrusterCommand* sub, double* produced, bool pinv) noexcept {
    return pinv ? sets_[k].AllocatePinv(tau, sub) : sets_[k].Allocate(tau, sub, produced);
  }
  // Some table of configuration k shows tau attainable (one combination suffices).
  bool Attainable(int k, const double tau[3], double* least, bool* measured) const noexcept {
    bool any = false;
    for (int j = 0; j < sets_[k].combinations(); ++j) {
      any = failure_detail::TableAttainable(sets_[k].table_allocator(j), utilisation_[k][j], tau, least, measured) || any;
    }
    return any;
  }

  void Validate(const CombinationConfigurationData& d, const CombinationOptions& options,
                CombinationConfigurationCheck* c) noexcept {
    c->error = Bind(d.count, d.sets == nullptr, d.sets_length, d.thrusters, d.active, d.active_length, d.authority,
                    d.authority_length);
    if (!c->ok()) return;
    for (int k = 0; k < count_; ++k) {
      if (!authority_[k]) continue;
      sets_[k] = CombinationAllocator(d.sets[k], options, &c->set_check);
      if (!sets_[k].ready()) {
        c->error = ConfigurationError::kTable;
        c->configuration = k;
        return;
      }
      if (sets_[k].thrusters() != working_[k]) {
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
  const double* utilisation_[kMaxConfigurations][kMaxCombinationTables] = {};  // box tables' node u, or null
};

}  // namespace thrustlut

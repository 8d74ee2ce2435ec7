// C API over the C++ runtime (thrustlut/runtime.h). No heap: the allocator lives in the caller's
// thrustlut_allocator storage, constructed in place.
#include "thrustlut/runtime.h"

#include <new>
#include <type_traits>

#include "thrustlut/allocator.hpp"
#include "thrustlut/combination_allocator.hpp"
#include "thrustlut/combination_configuration_allocator.hpp"
#include "thrustlut/configuration_allocator.hpp"

namespace {

// The allocator copies the (pointer-only) table description, so only the arrays must outlive it.
struct CAllocator {
  thrustlut::Allocator allocator;
};

static_assert(sizeof(CAllocator) <= THRUSTLUT_ALLOCATOR_BYTES, "raise THRUSTLUT_ALLOCATOR_BYTES");
static_assert(alignof(CAllocator) <= alignof(double), "C storage alignment too small");
static_assert(std::is_trivially_destructible_v<CAllocator>, "C storage is never destroyed");
static_assert(THRUSTLUT_MAX_THRUSTERS == thrustlut::kMaxThrusters, "C and C++ maxima differ");
// The failure-set allocator: its Allocators copy each table's (pointer-only) description.
struct CConfigurationAllocator {
  thrustlut::ConfigurationAllocator allocator;
};
static_assert(sizeof(CConfigurationAllocator) <= THRUSTLUT_CONFIGURATION_ALLOCATOR_BYTES,
              "raise THRUSTLUT_CONFIGURATION_ALLOCATOR_BYTES");
static_assert(alignof(CConfigurationAllocator) <= alignof(double), "C storage alignment too small");
static_assert(std::is_trivially_destructible_v<CConfigurationAllocator>, "C storage is never destroyed");
static_assert(THRUSTLUT_MAX_CONFIGURATIONS == thrustlut::kMaxConfigurations, "C and C++ maxima differ");
// The combination-set allocator: its views and Allocators copy each table's description.
struct CCombinationAllocator {
  thrustlut::CombinationAllocator allocator;
};
static_assert(sizeof(CCombinationAllocator) <= THRUSTLUT_COMBINATION_ALLOCATOR_BYTES,
              "raise THRUSTLUT_COMBINATION_ALLOCATOR_BYTES");
static_assert(alignof(CCombinationAllocator) <= alignof(double), "C storage alignment too small");
static_assert(std::is_trivially_destructible_v<CCombinationAllocator>, "C storage is never destroyed");
static_assert(THRUSTLUT_MAX_COMBINATIONS == thrustlut::kMaxCombinationTables, "C and C++ maxima differ");
// The failure set of combination sets: its tables' descriptions live here, beside the allocator
// (whose set allocators keep pointers into them), so the caller's storage holds everything.
struct CCombinationConfigurationAllocator {
  thrustlut::CombinationConfigurationAllocator allocator;
  thrustlut::TableData tables[thrustlut::kMaxConfigurations][thrustlut::kMaxCombinationTables];
  thrustlut::TableSetData sets[thrustlut::kMaxConfigurations];
};
static_assert(sizeof(CCombinationConfigurationAllocator) <= THRUSTLUT_COMBINATION_CONFIGURATION_ALLOCATOR_BYTES,
              "raise THRUSTLUT_COMBINATION_CONFIGURATION_ALLOCATOR_BYTES");
static_assert(alignof(CCombinationConfigurationAllocator) <= alignof(double), "C storage alignment too small");
static_assert(std::is_trivially_destructible_v<CCombinationConfigurationAllocator>, "C storage is never destroyed");
static_assert(THRUSTLUT_TABLE_FORMAT_VERSION == thrustlut::kTableFormatVersion, "format versions differ");
static_assert(sizeof(signed char) == sizeof(std::int8_t), "status element size");

CAllocator* Get(thrustlut_allocator* a) noexcept { return std::launder(reinterpret_cast<CAllocator*>(a->storage_.bytes_)); }
const CAllocator* Get(const thrustlut_allocator* a) noexcept {
  return std::launder(reinterpret_cast<const CAllocator*>(a->storage_.bytes_));
}

thrustlut::TableData ToData(const thrustlut_table& t) noexcept {
  thrustlut::TableData d;
  d.thrusters = t.thrusters;
  d.size_x = t.size_x;
  d.size_y = t.size_y;
  d.size_n = t.size_n;
  d.axis_x = t.axis_x;
  d.axis_x_length = t.axis_x_length;
  d.axis_y = t.axis_y;
  d.axis_y_length = t.axis_y_length;
  d.axis_n = t.axis_n;
  d.axis_n_length = t.axis_n_length;
  d.T = t.T;
  d.T_length = t.T_length;
  d.status = reinterpret_cast<const std::int8_t*>(t.status);
  d.status_length = t.status_length;
  d.A = t.A;
  d.A_length = t.A_length;
  d.P = t.P;
  d.P_length = t.P_length;
  d.mount_angle = t.mount_angle;
  d.mount_angle_length = t.mount_angle_length;
  d.max_swing = t.max_swing;
  d.max_swing_length = t.max_swing_length;
  d.thrust_coefficient = t.thrust_coefficient;
  d.thrust_coefficient_length = t.thrust_coefficient_length;
  d.max_thrust = t.max_thrust;
  d.max_thrust_length = t.max_thrust_length;
  d.idle_thrust = t.idle_thrust;
  d.idle_thrust_length = t.idle_thrust_length;
  // An out-of-range code must fail validation, not wrap into a valid one.
  d.saturation = (t.saturation >= 0 && t.saturation <= 2) ? static_cast<std::int8_t>(t.saturation) : std::int8_t{-1};
  d.grid_kind = (t.grid_kind >= 0 && t.grid_kind <= 3) ? static_cast<std::int8_t>(t.grid_kind) : std::int8_t{-1};
  d.bias_reference = t.bias_reference;
  d.bias_level = t.bias_level;
  d.type = reinterpret_cast<const std::int8_t*>(t.type);
  d.type_length = t.type_length;
  d.max_reverse_thrust = t.max_reverse_thrust;
  d.max_reverse_thrust_length = t.max_reverse_thrust_length;
  d.reverse_efficiency = t.reverse_efficiency;
  d.reverse_efficiency_length = t.reverse_efficiency_length;
  d.face_points = t.face_points;
  d.face_axis = t.face_axis;
  d.face_axis_length = t.face_axis_length;
  d.shell_count = t.shell_count;
  d.shells = t.shells;
  d.shells_length = t.shells_length;
  d.scale = t.scale;
  d.scale_length = t.scale_length;
  d.capacity = t.capacity;
  d.capacity_length = t.capacity_length;
  return d;
}

void ToC(const thrustlut::ThrusterCommand* in, int n, thrustlut_command* out) noexcept {
  for (int i = 0; i < n; ++i) {
    out[i].tx = in[i].tx;
    out[i].ty = in[i].ty;
    out[i].thrust = in[i].thrust;
    out[i].theta = in[i].theta;
    out[i].azimuth = in[i].azimuth;
    out[i].speed = in[i].speed;
    out[i].held = in[i].held ? 1 : 0;
    out[i].idle = in[i].idle ? 1 : 0;
  }
}

// The options of idle_fraction (< 0: the default); false and *why (if not NULL) when invalid.
bool Options(double idle_fraction, thrustlut::AllocatorOptions* options, const char** why) noexcept {
  if (idle_fraction >= 0.0) options->idle_fraction = idle_fraction;
  const char* bad = nullptr;
  if (options->IsValid(&bad)) return true;
  if (why != nullptr) *why = bad;
  return false;
}

}  // namespace

// The fields both failure-set descriptions share, from a C one (thrustlut_failure_set or
// thrustlut_combination_failure_set) into its C++ one.
template <class CSet, class Data>
void FillShape(const CSet& set, Data* d) noexcept {
  d->thrusters = set.thrusters;
  d->active = reinterpret_cast<const std::int8_t*>(set.active);
  d->active_length = set.thrusters > 0 ? static_cast<std::size_t>(set.count) * static_cast<std::size_t>(set.thrusters) : 0;
  d->authority = reinterpret_cast<const std::int8_t*>(set.authority);
  d->authority_length = static_cast<std::size_t>(set.count);
  d->utilisation = set.utilisation;
  d->utilisation_length = set.utilisation_length;
}

// A C set's description, its tables converted into `tables` [set.count].
thrustlut::TableSetData ToSetData(const thrustlut_table_set& set, thrustlut::TableData* tables) noexcept {
  for (int k = 0; k < set.count; ++k) tables[k] = ToData(set.tables[k]);
  const std::size_t n = set.thrusters > 0 ? static_cast<std::size_t>(set.thrusters) : 0;
  thrustlut::TableSetData d;
  d.count = set.count;
  d.tables = tables;
  d.tables_length = static_cast<std::size_t>(set.count);
  d.thrusters = set.thrusters;
  d.mount_angle = set.mount_angle;
  d.mount_angle_length = n;
  d.combination = reinterpret_cast<const std::int8_t*>(set.combination);
  d.combination_length = static_cast<std::size_t>(set.count) * n;
  d.weight = set.weight;
  d.weight_length = set.weight != nullptr ? n : 0;
  d.swing_weight = set.swing_weight;
  d.swing_weight_length = set.swing_weight != nullptr ? n : 0;
  return d;
}

// idle_fraction and hysteresis as thrustlut_combination_allocator_init takes them; false (and *why)
// when invalid.
bool CombinationOptionsOf(double idle_fraction, double hysteresis, thrustlut::CombinationOptions* options,
                          const char** why) noexcept {
  if (!Options(idle_fraction, &options->allocator, why)) return false;
  if (hysteresis >= 0.0 || hysteresis != hysteresis) options->hysteresis = hysteresis;  // NaN: refused below
  const char* bad = nullptr;
  if (!options->IsValid(&bad)) {
    if (why != nullptr) *why = bad;
    return false;
  }
  return true;
}

extern "C" {

int thrustlut_table_validate(const thrustlut_table* table, const char** field, const char** rule, long* index) {
  thrustlut::TableCheck check;
  if (table == nullptr) {
    check.error = thrustlut::TableError::kNullPointer;
    check.field = "table";
  } else {
    check = thrustlut::TableView::Validate(ToData(*table));
  }
  if (field != nullptr) *field = check.field;
  if (rule != nullptr) *rule = thrustlut::ToString(check.error);
  if (index != nullptr) *index = check.index;
  return check.ok() ? 0 : 1;
}

int thrustlut_allocator_init(thrustlut_allocator* alloc, const thrustlut_table* table, double idle_fraction,
                             const char** why) {
  CAllocator* state = ::new (static_cast<void*>(alloc->storage_.bytes_)) CAllocator{};
  if (table == nullptr) {
    if (why != nullptr) *why = "table is NULL";
    return 1;
  }
  thrustlut::TableCheck check;
  const thrustlut::TableView view = thrustlut::TableView::Create(ToData(*table), &check);
  if (!check.ok()) {
    if (why != nullptr) *why = thrustlut::ToString(check.error);
    return 1;
  }
  thrustlut::AllocatorOptions options;
  if (!Options(idle_fraction, &options, why)) return 1;
  state->allocator = thrustlut::Allocator(view, options);
  if (why != nullptr) *why = "valid";
  return 0;
}

thrustlut_status thrustlut_allocate(thrustlut_allocator* alloc, const double tau[3], thrustlut_command* cmd,
                                    double produced[3]) {
  CAllocator* state = Get(alloc);
  thrustlut::ThrusterCommand out[thrustlut::kMaxThrusters];
  const thrustlut::AllocStatus s = state->allocator.Allocate(tau, out, produced);
  ToC(out, state->allocator.thrusters(), cmd);
  return static_cast<thrustlut_status>(s);
}

thrustlut_status thrustlut_allocate_pinv(thrustlut_allocator* alloc, const double tau[3], thrustlut_command* cmd) {
  CAllocator* state = Get(alloc);
  thrustlut::ThrusterCommand out[thrustlut::kMaxThrusters];
  const thrustlut::AllocStatus s = state->allocator.AllocatePinv(tau, out);
  ToC(out, state->allocator.thrusters(), cmd);
  return static_cast<thrustlut_status>(s);
}

int thrustlut_set_idle_thrust(thrustlut_allocator* alloc, double idle_thrust) {
  CAllocator* state = Get(alloc);
  thrustlut::AllocatorOptions options = state->allocator.options();
  options.idle_thrust = idle_thrust;
  if (!options.IsValid()) return 1;
  state->allocator.SetOptions(options);
  return 0;
}

int thrustlut_set_bias(thrustlut_allocator* alloc, double level, double fade) {
  CAllocator* state = Get(alloc);
  thrustlut::AllocatorOptions options = state->allocator.options();
  options.bias = level < 0.0 ? thrustlut::AllocatorOptions::kTableBias : level;
  options.bias_fade = fade;
  if (level != level) return 1;  // NaN
  return state->allocator.SetOptions(options) ? 0 : 1;
}

int thrustlut_thrusters(const thrustlut_allocator* alloc) { return Get(alloc)->allocator.thrusters(); }

int thrustlut_configuration_allocator_init(thrustlut_configuration_allocator* alloc, const thrustlut_failure_set* set,
                                           double idle_fraction, const char** why) {
  CConfigurationAllocator* state = ::new (static_cast<void*>(alloc->storage_.bytes_)) CConfigurationAllocator{};
  if (set == nullptr || set->tables == nullptr || set->count < 1 || set->count > THRUSTLUT_MAX_CONFIGURATIONS) {
    if (why != nullptr) *why = thrustlut::ToString(thrustlut::ConfigurationError::kCount);
    return 1;
  }
  thrustlut::TableData tables[thrustlut::kMaxConfigurations];
  for (int k = 0; k < set->count; ++k) {
    if (set->authority != nullptr && set->authority[k] == 1) tables[k] = ToData(set->tables[k]);
  }
  thrustlut::ConfigurationData d;
  d.count = set->count;
  d.tables = tables;
  d.tables_length = static_cast<std::size_t>(set->count);
  FillShape(*set, &d);
  thrustlut::AllocatorOptions options;
  if (!Options(idle_fraction, &options, why)) return 1;
  thrustlut::ConfigurationCheck check;
  state->allocator = thrustlut::ConfigurationAllocator(d, options, &check);
  if (why != nullptr) *why = check.ok() ? "valid" : check.error == thrustlut::ConfigurationError::kTable
                                                        ? thrustlut::ToString(check.table_check.error)
                                                        : thrustlut::ToString(check.error);
  return check.ok() ? 0 : 1;
}

int thrustlut_set_configuration(thrustlut_configuration_allocator* alloc, int k) {
  return std::launder(reinterpret_cast<CConfigurationAllocator*>(alloc->storage_.bytes_))->allocator.SetConfiguration(k) ? 0 : 1;
}

int thrustlut_configuration(const thrustlut_configuration_allocator* alloc) {
  const auto* state = std::launder(reinterpret_cast<const CConfigurationAllocator*>(alloc->storage_.bytes_));
  return state->allocator.ready() ? state->allocator.configuration() : -1;
}

thrustlut_status thrustlut_allocate_configured(thrustlut_configuration_allocator* alloc, const double tau[3],
                                               thrustlut_command* cmd, double produced[3]) {
  auto* state = std::launder(reinterpret_cast<CConfigurationAllocator*>(alloc->storage_.bytes_));
  thrustlut::ThrusterCommand out[thrustlut::kMaxThrusters];
  const thrustlut::AllocStatus s = state->allocator.Allocate(tau, out, produced);
  ToC(out, state->allocator.thrusters(), cmd);
  return static_cast<thrustlut_status>(s);
}

unsigned long thrustlut_consequence(const thrustlut_configuration_allocator* alloc, const double tau[3],
                                    double* worst_margin) {
  const auto* state = std::launder(reinterpret_cast<const CConfigurationAllocator*>(alloc->storage_.bytes_));
  const thrustlut::Consequence c = state->allocator.Analyse(tau);
  if (worst_margin != nullptr) *worst_margin = c.worst_margin;
  return c.lost;
}

int thrustlut_combination_allocator_init(thrustlut_combination_allocator* alloc, const thrustlut_table_set* set,
                                         double idle_fraction, double hysteresis, const char** why) {
  CCombinationAllocator* state = ::new (static_cast<void*>(alloc->storage_.bytes_)) CCombinationAllocator{};
  if (set == nullptr || set->tables == nullptr || set->count < 1 || set->count > THRUSTLUT_MAX_COMBINATIONS) {
    if (why != nullptr) *why = thrustlut::ToString(thrustlut::SetError::kCount);
    return 1;
  }
  thrustlut::TableData tables[thrustlut::kMaxCombinationTables];
  const thrustlut::TableSetData d = ToSetData(*set, tables);
  thrustlut::CombinationOptions options;
  if (!CombinationOptionsOf(idle_fraction, hysteresis, &options, why)) return 1;
  thrustlut::TableSetCheck check;
  state->allocator = thrustlut::CombinationAllocator(d, options, &check);
  if (why != nullptr) *why = check.ok() ? "valid" : check.error == thrustlut::SetError::kTable
                                                        ? thrustlut::ToString(check.table_check.error)
                                                        : thrustlut::ToString(check.error);
  return check.ok() ? 0 : 1;
}

thrustlut_status thrustlut_allocate_combination(thrustlut_combination_allocator* alloc, const double tau[3],
                                                thrustlut_command* cmd, double produced[3]) {
  auto* state = std::launder(reinterpret_cast<CCombinationAllocator*>(alloc->storage_.bytes_));
  thrustlut::ThrusterCommand out[thrustlut::kMaxThrusters];
  const thrustlut::AllocStatus s = state->allocator.Allocate(tau, out, produced);
  ToC(out, state->allocator.thrusters(), cmd);
  return static_cast<thrustlut_status>(s);
}

int thrustlut_combination(const thrustlut_combination_allocator* alloc) {
  const auto* state = std::launder(reinterpret_cast<const CCombinationAllocator*>(alloc->storage_.bytes_));
  return state->allocator.ready() ? state->allocator.combination() : -1;
}

long thrustlut_combination_switches(const thrustlut_combination_allocator* alloc) {
  return std::launder(reinterpret_cast<const CCombinationAllocator*>(alloc->storage_.bytes_))->allocator.switches();
}

int thrustlut_combination_configuration_allocator_init(thrustlut_combination_configuration_allocator* alloc,
                                                       const thrustlut_combination_failure_set* set,
                                                       double idle_fraction, double hysteresis, const char** why) {
  auto* state = ::new (static_cast<void*>(alloc->storage_.bytes_)) CCombinationConfigurationAllocator{};
  if (set == nullptr || set->sets == nullptr || set->count < 1 || set->count > THRUSTLUT_MAX_CONFIGURATIONS) {
    if (why != nullptr) *why = thrustlut::ToString(thrustlut::ConfigurationError::kCount);
    return 1;
  }
  for (int k = 0; k < set->count; ++k) {
    if (set->authority == nullptr || set->authority[k] != 1) continue;
    const thrustlut_table_set& one = set->sets[k];
    if (one.tables == nullptr || one.count < 1 || one.count > THRUSTLUT_MAX_COMBINATIONS) {
      if (why != nullptr) *why = thrustlut::ToString(thrustlut::SetError::kCount);
      return 1;
    }
    state->sets[k] = ToSetData(one, state->tables[k]);
  }
  thrustlut::CombinationConfigurationData d;
  d.count = set->count;
  d.sets = state->sets;
  d.sets_length = static_cast<std::size_t>(set->count);
  FillShape(*set, &d);
  thrustlut::CombinationOptions options;
  if (!CombinationOptionsOf(idle_fraction, hysteresis, &options, why)) return 1;
  thrustlut::CombinationConfigurationCheck check;
  // Built in place (trivially destructible): no 0.5 MB temporary on the caller's stack.
  ::new (static_cast<void*>(&state->allocator)) thrustlut::CombinationConfigurationAllocator(d, options, &check);
  if (why != nullptr) {
    *why = check.ok() ? "valid"
                      : check.error != thrustlut::ConfigurationError::kTable ? thrustlut::ToString(check.error)
                      : check.set_check.error == thrustlut::SetError::kTable ? thrustlut::ToString(check.set_check.table_check.error)
                                                                             : thrustlut::ToString(check.set_check.error);
  }
  return check.ok() ? 0 : 1;
}

int thrustlut_set_combination_configuration(thrustlut_combination_configuration_allocator* alloc, int k) {
  return std::launder(reinterpret_cast<CCombinationConfigurationAllocator*>(alloc->storage_.bytes_))
                 ->allocator.SetConfiguration(k)
             ? 0
             : 1;
}

int thrustlut_combination_configuration(const thrustlut_combination_configuration_allocator* alloc) {
  const auto* state = std::launder(reinterpret_cast<const CCombinationConfigurationAllocator*>(alloc->storage_.bytes_));
  return state->allocator.ready() ? state->allocator.configuration() : -1;
}

thrustlut_status thrustlut_allocate_combination_configured(thrustlut_combination_configuration_allocator* alloc,
                                                           const double tau[3], thrustlut_command* cmd,
                                                           double produced[3], int* combination) {
  auto* state = std::launder(reinterpret_cast<CCombinationConfigurationAllocator*>(alloc->storage_.bytes_));
  thrustlut::ThrusterCommand out[thrustlut::kMaxThrusters];
  const thrustlut::AllocStatus s = state->allocator.Allocate(tau, out, produced);
  ToC(out, state->allocator.thrusters(), cmd);
  if (combination != nullptr) *combination = state->allocator.ready() ? state->allocator.combination() : -1;
  return static_cast<thrustlut_status>(s);
}

unsigned long thrustlut_combination_consequence(const thrustlut_combination_configuration_allocator* alloc,
                                                const double tau[3], double* worst_margin) {
  const auto* state = std::launder(reinterpret_cast<const CCombinationConfigurationAllocator*>(alloc->storage_.bytes_));
  const thrustlut::Consequence c = state->allocator.Analyse(tau);
  if (worst_margin != nullptr) *worst_margin = c.worst_margin;
  return c.lost;
}

const char* thrustlut_status_name(thrustlut_status status) {
  return thrustlut::ToString(static_cast<thrustlut::AllocStatus>(status));
}

}  // extern "C"

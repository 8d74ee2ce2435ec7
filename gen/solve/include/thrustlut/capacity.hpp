// The capacities of a capacity-shell table (grid.radial capacity-fraction,
// docs/allocation.md#capacity-shells): per face direction p, the largest attainable cube norm along p.
#pragma once

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/table.hpp"

namespace thrustlut {

/// Relative step by which a capacity found by bisection is lowered until the boundary node
/// c S (.) p itself (as Table::TauAt forms it) is proved attainable by the exact dual method.
inline constexpr double kCapacityBackoff = 1e-12;

/// Fills t->capacity [6][M][M]: c(p) = the direction policy's factor (Saturate) of a far point
/// along p, lowered by kCapacityBackoff until the outer node is attainable. Shared edge and corner
/// directions are computed once, so their capacities are bit-identical. Throws InputError when a
/// direction has no attainable multiple (its sectors cannot produce it): capacity shells need every
/// direction.
void ComputeCapacities(const AllocationModel& model, Table* t);

}  // namespace thrustlut

// The one sign convention of environment loads (docs/vessels.md#sign-convention,
// docs/capability.md#sign-convention), followed by every consumer: the simulator's wind
// feed-forward, the capability analysis and its --table cross-check.
//
// A load (wind, current, mean wave drift; a load table or a vessel's model) is the force and moment
// the environment exerts ON THE HULL, (X, Y, N) in the vessel frame (x forward, y starboard, N
// positive turning the bow to starboard), in the layout's force units. Wind from the bow pushes
// the hull astern: X < 0. To hold station the thrusters must produce the opposite, -load; a load
// is never itself a thrust demand.
#pragma once

#include <Eigen/Dense>

namespace thrustlut::sim {

/// The thrust (X, Y, N) that balances an environment load on the hull: its negative. Every
/// consumer turns a load into a demand through this function, so that the convention is stated
/// and applied in one place.
inline Eigen::Vector3d ThrustToBalance(const Eigen::Vector3d& load) { return -load; }

}  // namespace thrustlut::sim

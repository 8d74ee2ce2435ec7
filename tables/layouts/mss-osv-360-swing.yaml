# The MSS OSV with 360-degree stern azimuths (mss-osv-360.yaml, every number's source there) and a
# swing weight of 4 on both stern units: the thrust component across each unit's mount direction
# (ahead) costs 4 times the component along it (docs/allocation.md#swing-weight), so the units
# resist turning away from ahead. For the swing study of docs/vessels.md#swing-study: the biased
# (swing-free) objective does not take tunnels or 360-degree units yet.
name: mss-osv-360-swing
description: MSS offshore supply vessel with 360-degree stern azimuths and swing weight 4; kN and metres.
thrusters:
  - {name: bow-tunnel-1,   type: tunnel, x: 37,    y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.015306122448979591, max_thrust: 300}
  - {name: bow-tunnel-2,   type: tunnel, x: 35,    y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.015306122448979591, max_thrust: 300}
  - {name: stern-stbd,     type: azimuth-360, x: -41.5, y: 7,  mount_angle_deg: 0, thrust_coefficient: 0.018666666666666668, max_thrust: 420, swing_weight: 4}
  - {name: stern-port,     type: azimuth-360, x: -41.5, y: -7, mount_angle_deg: 0, thrust_coefficient: 0.016375, max_thrust: 655, swing_weight: 4}
grid:
  X: {points: 21}
  Y: {points: 21}
  N: {points: 21}

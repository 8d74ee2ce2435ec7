# The MSS offshore supply vessel (mss-osv.yaml: every number and its source there, from osv.m and
# thrConfig.m of Fossen's MSS toolbox) with the stern azimuths as SIMosv.m's allocator limits them:
# SIMosv.m (MSS, VESSELS/SIMosv.m) bounds each azimuth's angle by az_max = deg2rad(60) ("Max azimuth
# rotation angle") and its normalised thrust u by [-1, 1], so a unit pushes along alpha or, reversed,
# along alpha + 180 deg: thrust directions in [-60, 60] deg or in [120, 240] deg, two opposite 120-deg
# sectors. Written here as 360-degree units whose forbidden zones (thrust directions, from x towards y)
# are the two gaps, (60, 120) and (-120, -60) deg. Each sector is one convex piece, so the layout has
# 2 x 2 = 4 combinations of pieces (docs/allocation.md#combinations). Reverse thrust is taken equal to
# forward (SIMosv.m's u in [-1, 1] with one K_max per unit); a unit turns through 180 deg only by
# swinging through the gap, which the table's commands never point into.
# The grid: the combination in which both stern units push ahead cannot push astern, so capacity
# shells (star-shaped about tau = 0) do not apply; a 25^3 box spanning the attainable set's bounding
# box, as the generator would default to (85 s on 2 jobs on the 2-core reference machine; tests
# build it on a 9^3 box).
# Units: kN, metres, kN/rpm^2.
name: mss-osv-simosv
description: MSS offshore supply vessel with SIMosv.m's reversible +-60-degree stern azimuths (two opposite sectors each); kN and metres.
thrusters:
  - {name: bow-tunnel-1, type: tunnel, x: 37, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.015306122448979591, max_thrust: 300}
  - {name: bow-tunnel-2, type: tunnel, x: 35, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.015306122448979591, max_thrust: 300}
  - name: stern-stbd
    type: azimuth-360
    x: -41.5
    y: 7
    mount_angle_deg: 0
    thrust_coefficient: 0.018666666666666668
    max_thrust: 420
    forbidden_zones: [{from_deg: 60, to_deg: 120}, {from_deg: -120, to_deg: -60}]
  - name: stern-port
    type: azimuth-360
    x: -41.5
    y: -7
    mount_angle_deg: 0
    thrust_coefficient: 0.016375
    max_thrust: 655
    forbidden_zones: [{from_deg: 60, to_deg: 120}, {from_deg: -120, to_deg: -60}]
grid:                      # the attainable set's bounding box (every unit is limited)
  X: {points: 25}
  Y: {points: 25}
  N: {points: 25}

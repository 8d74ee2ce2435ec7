# The MSS offshore supply vessel (mss-osv.yaml: every number and its source there, from osv.m and
# thrConfig.m of Fossen's MSS toolbox) as a modern refit: its two stern azimuths turn freely
# (type azimuth-360), and each keeps out of a forbidden zone where its wash would hit the other unit.
# Zones (thrust directions, body frame, from x towards y; the wash goes the opposite way):
#   the units are s = 14 m apart (y = +7 and -7 m, osv.m's l_y); DNV-ST-0111 sizes a zone's
#   half-angle as arctan(0.1 + D/s) when s < 15 D. MSS gives no propeller diameter: D = 3.0 m is
#   our assumption for a 420-655 kN azimuth (a 2.5 MW unit), so the half-angle is
#   arctan(0.1 + 3.0/14) = 17.4 deg, rounded up to 17.5.
#   stern-stbd (y = +7): its wash hits stern-port when it blows towards -y, i.e. when it thrusts
#   towards +y: zone 90 +- 17.5 deg. stern-port (y = -7): thrust towards -y: zone -90 +- 17.5 deg.
# The allowed set of each stern unit is a 325-deg arc: two overlapping half-plane pieces, so the
# layout has 2 x 2 = 4 combinations of pieces (docs/allocation.md#combinations). Units: kN, metres,
# kN/rpm^2. No grid: every unit is limited, so the default capacity shells apply.
name: mss-osv-refit
description: MSS offshore supply vessel refitted with 360-degree stern azimuths and forbidden zones facing each other; kN and metres.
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
    forbidden_zones: [{from_deg: 72.5, to_deg: 107.5}]
  - name: stern-port
    type: azimuth-360
    x: -41.5
    y: -7
    mount_angle_deg: 0
    thrust_coefficient: 0.016375
    max_thrust: 655
    forbidden_zones: [{from_deg: -107.5, to_deg: -72.5}]

# The offshore supply vessel (OSV) of Fossen's MSS toolbox (github.com/cybergalactic/MSS), as
# published: two bow tunnel thrusters and two stern azimuths. Units: kN, metres; thrust coefficients
# in kN/rpm^2, so that the shaft-speed command is in rpm. Sources, each number:
#   osv.m (MSS, VESSELS/osv.m, "Ship model parameters"):
#     L = 83 m; l_x = [37, 35, -L/2, -L/2] (= -41.5 m), l_y = [0, 0, 7, -7] m;
#     K_max = [300e3 300e3 420e3 655e3] N (max thrust) -> 300, 300, 420, 655 kN;
#     n_max = [140 140 150 200] rpm; K_thr = K_max ./ n_max.^2 -> k = 300/140^2, 420/150^2, 655/200^2
#     kN/rpm^2 (T = K_thr n|n|, the same coefficient both ways: a tunnel's reverse equals its
#     forward rating, reverse_efficiency 1, the defaults).
#   thrConfig.m (MSS): a tunnel 'T' gives the column [0 1 l_x]: thrust along +y (starboard), so
#     mount_angle_deg 90; an azimuth at angle alpha gives [cos a, sin a, l_x sin a - l_y cos a]:
#     alpha from x towards y, as mount_angle_deg + swing here (mount 0: forward).
#   SIMosv.m (MSS, VESSELS/SIMosv.m): az_max = deg2rad(60), "Max azimuth rotation angle": swing +-60.
# Where SIMosv.m differs from osv.m: its K_max = diag([300e3, 300e3, 655e3, 655e3]) and n_max =
# [140, 140, 150, 150] give both stern units 655 kN; this layout follows osv.m (the plant model).
# SIMosv.m also bounds the azimuths' normalised u in [-1, 1] (they may reverse), which with +-60 deg
# is two opposite sectors: a non-convex set, a combination set of 4 tables, in mss-osv-simosv.yaml.
# Here they push forward only (type azimuth, thrust >= 0); mss-osv-360.yaml has them turning freely. So this vessel
# cannot push astern (attainable X is [~0, 1075] kN: generate and check warn of a lopsided box), and
# a pure yaw moment falls to the two tunnels 2 m apart (check's amplification up to 28x): both true
# of the published layout, not slips.
name: mss-osv
description: Fossen's MSS offshore supply vessel (osv.m, SIMosv.m), as published; kN and metres.
thrusters:
  - {name: bow-tunnel-1,   type: tunnel, x: 37,    y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.015306122448979591, max_thrust: 300}
  - {name: bow-tunnel-2,   type: tunnel, x: 35,    y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.015306122448979591, max_thrust: 300}
  - {name: stern-stbd,     x: -41.5, y: 7,  mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 0.018666666666666668, max_thrust: 420}
  - {name: stern-port,     x: -41.5, y: -7, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 0.016375, max_thrust: 655}
grid:                      # the attainable set's bounding box (every unit is limited)
  X: {points: 21}
  Y: {points: 21}
  N: {points: 21}

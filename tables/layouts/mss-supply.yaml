# The 76.2 m supply vessel of Fossen's MSS toolbox (github.com/cybergalactic/MSS) with the thruster
# layout MSS publishes for it: two bow tunnels, two stern tunnels and two main propellers. Units: kN,
# metres; thrust coefficients in kN/rpm^2, so that the shaft-speed command is in rpm. Sources, each
# number (CRAFT/SHIP/SIMsupply.m, the stored copy at commit 108ceda; VESSELS/SIMsupply.m before the
# MSS re-organisation has the same numbers):
#   L = 76.2 m (line 42; supply.m line 37).
#   Units #1-#4 are tunnels 'T', #5 the right (starboard) and #6 the left (port) main propeller 'M'
#   (lines 35-41); positions l_x = [30, 22, -22, -30, -L/2, -L/2] = [.., -38.1, -38.1] m and
#   l_y = [0, 0, 0, 0, 8, -8] m (lines 52-53).
#   K_thr = diag([3.2, 3.2, 3.2, 3.2, 31.2, 31.2]) N/rpm^2 (line 50) -> 0.0032 and 0.0312 kN/rpm^2;
#   n_max = [250, 250, 250, 250, 160, 160] rpm (line 46); max thrust K n_max^2: 3.2 * 250^2 = 200 kN
#   per tunnel, 31.2 * 160^2 = 798.72 kN per main propeller (MSS's comment rounds it to 799 kN,
#   lines 48-49). The same K and the same n_max both ways (SIMsupply.m clamps n to [-n_max, n_max],
#   line 111): each unit's reverse rating equals its forward one (reverse_efficiency 1, the default).
#   thrConfig.m (LIBRARY/modeling): a tunnel 'T' gives the column [0 1 l_x] (thrust along +y, the
#   starboard side: mount_angle_deg 90); a main propeller 'M' gives [1 0 -l_y] (thrust along +x,
#   either sign: here a fixed-axis 'tunnel' unit with mount_angle_deg 0, the only fixed-axis
#   bidirectional type this tool has).
# Not an azimuth layout: MSS gives this vessel no azimuth thrusters, and its allocation
# (allocPseudoinverse with W = I, lines 55 and 88) has no thrust limits; here every unit is limited
# at its MSS rating. Capacity (the attainable set's extent, reported by generate): surge +-1597 kN
# (the two mains), sway +-800 kN (the four tunnels), yaw +-33580 kN m (tunnels 200 kN x (30 + 22 +
# 22 + 30) m = 20800, mains 798.72 kN x 2 x 8 m = 12780). A moderate DP environment for this hull (0.5 m/s current, SIMsupply.m line 24,
# plus a 15 m/s beam wind on ~500 m^2) asks for well under 200 kN of sway: a wide margin.
# Grid: the automatic box (every unit limited), 21 points per axis as mss-osv.yaml.
name: mss-supply
description: Fossen's MSS 76.2 m supply vessel (supply.m, SIMsupply.m) as published - 4 tunnels, 2 main propellers; kN and metres.
thrusters:
  - {name: bow-tunnel-1,   type: tunnel, x: 30,    y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.0032, max_thrust: 200}
  - {name: bow-tunnel-2,   type: tunnel, x: 22,    y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.0032, max_thrust: 200}
  - {name: stern-tunnel-1, type: tunnel, x: -22,   y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.0032, max_thrust: 200}
  - {name: stern-tunnel-2, type: tunnel, x: -30,   y: 0,  mount_angle_deg: 90, thrust_coefficient: 0.0032, max_thrust: 200}
  - {name: main-stbd,      type: tunnel, x: -38.1, y: 8,  mount_angle_deg: 0,  thrust_coefficient: 0.0312, max_thrust: 798.72}
  - {name: main-port,      type: tunnel, x: -38.1, y: -8, mount_angle_deg: 0,  thrust_coefficient: 0.0312, max_thrust: 798.72}
grid:                      # the attainable set's bounding box (every unit is limited)
  X: {points: 21}
  Y: {points: 21}
  N: {points: 21}

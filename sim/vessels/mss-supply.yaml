# The supply vessel of Fossen's MSS toolbox (github.com/cybergalactic/MSS): supply.m, a linear
# low-speed DP model (valid for U < 3 m/s) identified by Fossen, Sagatun and Soerensen (1996),
# "Identification of Dynamically Positioned Ships", Control Engineering Practice 4(3):369-376.
# Units: kN, metres, seconds (masses in t = kN s^2/m, inertia t m^2; damping kN s/m, kN s, kN m s).
# Source: CRAFT/SHIP/models/supply.m, the newest stored copy (commit 108ceda; VESSELS/supply.m and
# VESSELS/models/supply.m before the MSS re-organisation); "supply.m:N" is its line N.
#   L = 76.2 m, g = 9.81 m/s^2, mass = 6000e3 kg (supply.m:37-39; the oldest VESSELS/supply.m has
#   g = 9.8, which changes D by 0.05 %).
#   Bis-system (non-dimensional) matrices (supply.m:45-51):
#     M'' = [1.1274 0 0; 0 1.8902 -0.0744; 0 -0.0744 0.1278]
#     D'' = [0.0358 0 0; 0 0.1183 -0.0124; 0 -0.0041 0.0308]
#   Made dimensional as supply.m:63-64 does, with T = diag(1, 1, 1/L), T^-1 = diag(1, 1, L):
#     M = mass T^-2 (T M'' T^-1)            ->  M_ij = mass l_i l_j M''_ij
#     D = mass T^-2 (sqrt(g/L) T D'' T^-1)  ->  D_ij = mass sqrt(g/L) l_i l_j D''_ij
#   with l = (1, 1, L) and sqrt(g/L) = 0.358804 1/s; then kg -> t, N -> kN. D is not symmetric
#   (D''23 != D''32, as published); its symmetric part is positive definite.
name: mss-supply
description: Fossen's MSS 76.2 m supply vessel (supply.m, linear DP model of Fossen et al. 1996) in kN, m, s.
force_unit: kN            # one of N, kN, MN; lengths m, times s, angles deg
layout: ../../tables/layouts/mss-supply.yaml  # SIMsupply.m's 4 tunnels + 2 main propellers, sources there
mass_matrix:              # M = M_RB + M_A as identified (rigid body and added mass together); t, t m, t m^2
  - [6764.4, 0, 0]                         # 6000 x 1.1274
  - [0, 11341.2, -34015.68]                # 6000 x 1.8902; 6000 x 76.2 x (-0.0744)
  - [0, -34015.68, 4452378.192]            # 6000 x 76.2^2 x 0.1278
damping_matrix:           # linear D; kN s/m, kN s, kN m s
  - [77.07105342208935, 0, 0]                          # 6000 x 0.358804 x 0.0358
  - [0, 254.67892792830088, -2034.1591328900502]       # x 0.1183; x 76.2 x (-0.0124)
  - [0, -672.5848745846133, 385007.2676231961]         # x 76.2 x (-0.0041); x 76.2^2 x 0.0308
# Open-loop: M^-1 D has time constants 11.5, 44.5 and 87.8 s (eigenvalues -0.0871, -0.0225, -0.0114 1/s).
# No quadratic_damping: supply.m is linear (SIMsupply.m feeds it the current-relative velocity, line 101).
dimensions: {length: 76.2, beam: 18, draught: 6.1, frontal_wind_area: 234, lateral_wind_area: 495.3}   # m, m^2
# length: supply.m:37. MSS gives only L and the mass (SIMsupply.m's display, 'Mass 6000 tonnes');
# beam, draught and wind areas are our estimates:
#   beam 18 m: L/B = 4.2, usual for PSVs of this length (the MSS OSV, 83 m, has 18 m);
#   draught 6.1 m: displacement 6000 t / 1.025 t/m^3 = 5853.7 m^3 = Cb L B T with Cb = 0.70 -> 6.10 m;
#   wind areas by the rule of mss-osv.yaml: frontal B x 13 m = 234 m^2, lateral L x 6.5 m = 495.3 m^2.
wind_model: {model: blendermann, vessel_type: "Offshore supply vessel"}
# Row 11 of blendermann94.m's BDATA (LIBRARY/environment/blendermann94.m:27, 65); MSS itself applies no
# wind to this vessel (SIMsupply.m has only the current: Vc = 0.5 m/s, betaVc = 20 deg, lines 24-25).
thruster_dynamics: {slew_rate_deg_s: 17.19, thrust_time_constant_s: 1.0}
# thrust_time_constant: SIMsupply.m:43 T_n = 1 s, a first-order lag on shaft speed
#   (ndot = (n_c - n) / T_n, line 102) with n clamped to +-n_max (line 111); here read as the thrust lag.
# slew_rate: inert for this layout (no azimuths in MSS's supply vessel); 17.19 deg/s = 0.3 rad/s is
#   SIMosv.m's azimuth rate limit (CRAFT/SHIP/SIMosv.m:365), kept for a refit with azimuths.

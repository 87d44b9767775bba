"""The layout of the packed wind parameters ``wp`` (N_WP,) that ``plant_sim.wind.field.pack_wind``
builds and every wind kernel reads: one name per slot, so no reader indexes by number.

``wp`` layout:

=====  ================================================================
idx    meaning
=====  ================================================================
0-2    steady wind NED (m/s)
3      turbulence on (1/0)
4      xi of grid row 0 (m)
5      grid spacing dx (m)
6-7    heading cos, sin (tanker; also the frozen-field direction)
8      wake on (1/0)
9-11   tanker reference point at t = 0, NED (m)
12-14  tanker ground velocity NED (m/s)
15     wake circulation Gamma_0 x scale (m^2/s)
16     vortex spacing b_0 (m)
17     core radius r_c (m)
18     pair descent rate (m/s)
19     tanker TAS (m/s)
20     bow wave on (1/0)
21     forebody R_eq (m)
22     nose ahead of the CG (m)
23-25  rotor hub from the CG, FRD (m)
26     rotor radius (m)
27     rotor horseshoe core (m)
28     bow-wave scale
29     air density (kg/m^3)
30     bound-vortex core (m)
31     hold of the wake and bow wave in :func:`wind_at_held` (s; 0: none)
32-34  tanker reference point's deviation from its nominal path, NED (m): written by the
       plant before each call for a dynamic tanker (plant_sim.tanker), so the wake moves
       with it; zeros otherwise
=====  ================================================================
"""

W_STEADY, W_TURB_ON, W_XI0, W_DX, W_HC = 0, 3, 4, 5, 6
W_WAKE_ON, W_TP0, W_TV, W_GAM, W_B0, W_RC, W_DESC, W_TAS = 8, 9, 12, 15, 16, 17, 18, 19
W_BOW_ON, W_REQ, W_NOSE, W_HUB, W_RR, W_RCORE, W_BSCALE, W_RHO = 20, 21, 22, 23, 26, 27, 28, 29
W_RCB = 30
W_HOLD = 31
W_TDEV = 32
N_WP = 35

"""State and input layout of the UH-60 plant (the one place that defines it).

State vector ``x`` (SI, body axes FRD, NED position, angles in rad):

====  =========  ==============================================================
idx   name       meaning
====  =========  ==============================================================
0-2   u v w      body-axis velocity of the CG relative to the earth (m/s)
3-5   p q r      body angular rates (rad/s)
6-8   phi theta psi  Euler angles 3-2-1 (rad)
9-11  X Y Z      NED position of the CG (m), Z down
12-15 beta0 beta1c beta1s betad   flap, multiblade coordinates (rad)
16-19 beta0_dot beta1c_dot beta1s_dot betad_dot  their rates (rad/s)
20-22 lambda0 lambda1s lambda1c   Pitt-Peters inflow (normalised by Omega*R)
23    lambda_tr  tail-rotor inflow (normalised by Omega_TR*R_TR)
24    Omega      main-rotor speed (rad/s)
25    fuel_flow  engine fuel flow / governor state (kg/s)
26    Q_engine   engine output torque at the main-rotor shaft (N m)
27    psi_rotor  azimuth of blade 1 (rad); bookkeeping, integrated as dpsi/dt = Omega,
                 kept in [0, 2 pi); not a dynamic state for trim or linearisation
====  =========  ==============================================================

Inputs ``u`` (percent of travel, the stick convention of the reference mixing chain,
docs/uh60.md §2.7; collective 0 = full down; throttle 100 = governor reference):

  0 lat, 1 lon, 2 col, 3 ped, 4 throttle
"""

from __future__ import annotations

STATE_NAMES: tuple[str, ...] = (
    "u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "X", "Y", "Z",
    "beta0", "beta1c", "beta1s", "betad",
    "beta0_dot", "beta1c_dot", "beta1s_dot", "betad_dot",
    "lambda0", "lambda1s", "lambda1c", "lambda_tr",
    "Omega", "fuel_flow", "Q_engine",
    "psi_rotor",
)  # fmt: skip
INPUT_NAMES: tuple[str, ...] = ("lat", "lon", "col", "ped", "throttle")

N_DYN = 27  # dynamic states (the paper's 27); x has N_DYN + 1 entries (azimuth last)
N_X = len(STATE_NAMES)
N_U = len(INPUT_NAMES)

IU, IV, IW, IP, IQ, IR, IPHI, ITHETA, IPSI, IX, IY, IZ = range(12)
IB0, IB1C, IB1S, IBD = 12, 13, 14, 15
IB0D, IB1CD, IB1SD, IBDD = 16, 17, 18, 19
IL0, IL1S, IL1C = 20, 21, 22
ILTR = 23
IOMEGA, IFUEL, IQENG = 24, 25, 26
IAZ = 27

ULAT, ULON, UCOL, UPED, UTHR = range(5)

# wind input: rows = points where the airframe samples the air, columns = NED (m/s)
WIND_HUB, WIND_FUS, WIND_TAIL = 0, 1, 2
N_WIND_PTS = 3

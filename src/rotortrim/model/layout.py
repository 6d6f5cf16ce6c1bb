"""Column layout of the packed float64 arrays that the compiled kernels read.

One place defines every index: :mod:`rotortrim.model.pack` writes with these names and the kernels in
:mod:`rotortrim.model` read with them (numba freezes module-level integers as compile-time constants).

State vector ``x`` (SI, rad):
    0..11   body: u, v, w [m/s], p, q, r [rad/s], phi, theta, psi [rad], x_n, y_e, z_d [m] (NED)
    12, 13  drivetrain azimuth [rad] and speed [rad/s] (reference shaft, gear ratio 1)
    then per rotor, from its ``R_SOFF``: the ``R_NI`` inflow states [m/s] (mean induced velocity v_0; with
            Pitt-Peters also its sine and cosine gradients v_1s, v_1c in the shaft frame; with Peters-He the
            velocity sqrt(3) alpha_1^0 of its uniform mode, then its other cosine states alpha_j^r and its sine
            states beta_j^r, wind axes, model/inflow.py), then (dynamic
            rotors) the ``R_NQ`` flap degrees of freedom [rad] followed by their rates [rad/s], then (dynamic
            rotors with lead-lag, ``R_LAG``) one lag angle per blade [rad] followed by their rates [rad/s], then
            (quasi-steady rotors with flapping, ``R_QSF``) the three quasi-static flap harmonics beta_0,
            beta_1c, beta_1s [rad] about the precone

Output vector ``y`` (what a step reports; averaged over whole revolutions by the runner):
    0..5    body accelerations du, dv, dw [m/s^2], dp, dq, dr [rad/s^2]
    6       drivetrain acceleration [rad/s^2]
    then per rotor, from its ``R_OOFF``: the ``RO_*`` block (``N_RO`` outputs; a rotor with lead-lag adds the
            ``RL_*`` block of ``N_RL`` after it); then fuselage, then each surface (``CO_*``).
"""

from rotortrim.limits import SCHEDULE_POINTS

# --- state -------------------------------------------------------------------------------------------
X_U, X_V, X_W, X_P, X_Q, X_R, X_PHI, X_THETA, X_PSI, X_N, X_E, X_D = range(12)
X_AZ = 12
X_OMEGA = 13
N_BODY_STATES = 12
N_FIXED_STATES = 14

# --- outputs -----------------------------------------------------------------------------------------
Y_ACC = 0  # six accelerations
Y_OMEGA_DOT = 6
N_FIXED_OUTPUTS = 7

# per-rotor output block
RO_THRUST = 0  # N, along the thrust direction (-z of the shaft frame)
RO_TORQUE = 1  # N m, aerodynamic torque opposing rotation
RO_POWER = 2  # W
RO_VI = 3  # m/s, induced velocity
RO_BETA0 = 4  # rad, coning (mean flap of the blades)
RO_BETA1C = 5  # rad, cos(psi) flap harmonic (psi from aft; > 0 tilts the disc forward, docs/conventions.md)
RO_BETA1S = 6  # rad, sin(psi) flap harmonic
RO_F = 7  # 7..9 force on the body [N], body axes
RO_M = 10  # 10..12 moment about the CG [N m], body axes
RO_VIS = 13  # m/s, sine gradient of the induced velocity (Pitt-Peters; Peters-He: its (r, j) = (1, 2) mode at the
# tip, shaft frame; 0 for uniform inflow)
RO_VIC = 14  # m/s, cosine gradient of the induced velocity
RO_CHI = 15  # rad, wake skew angle from the shaft axis
RO_STOP = 16  # rad, largest flap angle beyond a flap/teeter stop over the blades (0: on no stop)
N_RO = 17
# after the RO_* block of a rotor with lead-lag (R_LAG): its lag outputs, zeta = zeta0 + zeta1c cos psi + zeta1s sin psi
RL_ZETA0 = N_RO  # rad, mean lag of the blades (lag positive against the rotation)
RL_ZETA1C = N_RO + 1  # rad, cos(psi) lag harmonic (multiblade)
RL_ZETA1S = N_RO + 2  # rad, sin(psi) lag harmonic
N_RL = 3

# component (fuselage, surface) output block
CO_F = 0
CO_M = 3
N_CO = 6

# --- rotor parameters RP[n_rotors, N_RP] --------------------------------------------------------------
R_POS = 0  # 0..2 hub position relative to the CG, body axes [m]
R_C = 3  # 3..11 C_bs row-major: v_body = C_bs @ v_shaft
R_DIR = 12  # +1 ccw, -1 cw (seen from the thrust side)
R_GEAR = 13
R_PHASE = 14  # rad
R_E = 15  # hinge offset [m]
R_NB = 16  # blade count
R_QS = 17  # 1: quasi-steady disc average, 0: dynamic flap
R_NAZ = 18  # azimuth samples (quasi-steady)
R_SOFF = 19  # first state index
R_NQ = 20  # flap degrees of freedom
R_OOFF = 21  # first output index
R_RADIUS = 22  # m
R_AREA = 23  # disc area [m^2]
R_MAPP = 24  # apparent-mass volume of the uniform inflow mode, 8 R^3 / 3 [m^3] (Pitt & Peters 1981)
R_NST = 25  # stations
R_IWASH = 26  # rotor whose wake washes this rotor's disc (-1: none; inflow.rotor_wash at the hub)
R_IWASHK = 27  # fraction of that rotor's induced velocity felt here (coaxial / tandem interference)
R_NI = 28  # inflow states: 1 (uniform), 3 (Pitt-Peters) or the Peters-He count (R_PHNC + R_PHNS)
R_KAPPA = 29  # induced-power factor kappa of the uniform model
R_PRANDTL = 30  # 1: Prandtl tip-loss function per station, 0: constant factor (S_WLIFT)
R_SWC = 31  # cos of the swashplate phase angle
R_SWS = 32  # sin of the swashplate phase angle
R_KP = 33  # pitch-flap coupling tan(delta_3)
R_NIN = 34  # stations inboard of the flap hinge (on the hub arm, they do not flap)
R_QSF = 35  # 1: quasi-steady rotor whose flapping is solved quasi-statically (three harmonic states)
R_QSTAU = 36  # s, relaxation time of the quasi-static flap harmonics (one main-rotor radian)
R_QSNU2 = 37  # nu^2 - 1 of the blade's flap frequency (quasi-static Newton matrix)
R_QSG = 38  # Lock number per unit density gamma/rho [m^3/kg] (quasi-static Newton matrix)
R_TEETER = 39  # 1 for a teetering hub (no coning freedom)
R_USL = 40  # undersling [m]: the blades' plane below the teeter pin, along the blade normal
R_DRIVE = 41  # 1: driven by the engine at gear x the reference speed D_OMEGA (a propeller), its torque outside the
# drivetrain balance; 0: on the drivetrain shaft (speed X_OMEGA x gear)
# control mixing: the blade-pitch inputs (collective, lateral cyclic, longitudinal cyclic) [rad] = offset + M @ u
# (u the pilot controls U_*), M's nonzero entries only (an identity row costs one product): R_MIX0..+2 the offsets
# [rad], R_MIXN..+2 the number of terms of each row, then per row k its terms t at R_MIXT + 2 (k N_U + t):
# (control index, gain [rad/rad]); pack.packed_mixing rebuilds M
R_MIX0 = 42
R_MIXN = 45
R_MIXT = 48
# lead-lag (model/rotor.py lag_blade): a lag hinge per blade at R_EZ outboard of the flap hinge R_E, lag states after
# the flap rates (one angle per blade, then the rates)
R_LAG = 72  # 1: the blades lag (dynamic rotors, articulated or hingeless hubs), 0: no lag freedom (as before)
R_EZ = 73  # lag hinge (or equivalent lag hinge) distance from the shaft axis [m], >= R_E
# the wash of rotor R_IWASH's wake at this hub: 1 for its vortex wake (wash_model = "vortex"), whose table of the
# induced velocity per unit v_0 (model/wake.py: N_WAKE_TABLE floats) follows at R_WTAB; 0 for the wake cylinder
R_WVORTEX = 74  # = R_MIXT + 2 * 3 * N_U + 2 (tests/test_mixing.py)
R_WTAB = 75
N_WAKE_TABLE = 19 * 37  # = rotortrim.model.wake.N_TABLE (skew, the wind's azimuth; the normal component)
# fin blockage (model/aircraft.py fin_blockage): the thrust along the shaft times
# K_BLK = R_BLK + (1 - R_BLK) (V / R_BLKV)^2 below the airspeed R_BLKV, 1 above (GenHel, NASA CR-166309 p. 5.4-8)
R_BLK = R_WTAB + N_WAKE_TABLE  # hover blockage factor K (1: no blockage, the default)
R_BLKV = R_BLK + 1  # airspeed [m/s] from which the blockage has gone
# Peters-He finite-state inflow (inflow = "peters_he"; model/inflow.py peters_he_rates, model/peters_he.py): the
# highest harmonic M (0: another inflow model), the numbers of cosine and sine states and of the harmonic-0 ones;
# per cosine state (harmonic-major, model/peters_he.py states) its harmonic r, its apparent mass K_j^r and the
# PH_NPOLY coefficients of its radial shape function phi_j^r(r/R) (numpy order); the hover matrices Gamma of the
# cosine and of the sine states (row-major, PH_MAXC and PH_MAXS wide). Sine state b is cosine state R_PHN0 + b.
PH_MAXM = 5  # = rotortrim.model.peters_he.MAX_HARMONICS (tested)
PH_MAXC = 12  # cosine states at M = 5 (harmonics 0..5: 3 + 3 + 2 + 2 + 1 + 1)
PH_MAXS = 9
PH_NPOLY = PH_MAXM + 1  # phi_j^r has powers up to j - 1 <= M
R_PHM = R_BLKV + 1
R_PHNC = R_PHM + 1
R_PHNS = R_PHM + 2
R_PHN0 = R_PHM + 3
R_PHR = R_PHM + 4
R_PHK = R_PHR + PH_MAXC
R_PHP = R_PHK + PH_MAXC
R_PHGC = R_PHP + PH_MAXC * PH_NPOLY
R_PHGS = R_PHGC + PH_MAXC * PH_MAXC
# the quasi-static flap relaxation's stop stiffness (model/rotor.py quasi_static_flap_rates): 0 the stops' stiffness
# in harmonic coordinates (the default), 1 its mean on every harmonic (the quasi-steady twin of
# problems/predictor.py, whose implicit settling needs rates that stay bounded as a sample reaches a stop)
R_QSISO = R_PHGS + PH_MAXS * PH_MAXS
N_RP = R_QSISO + 1

# --- per-blade parameters BP[n_rotors, max_blades, N_BP] ------------------------------------------------
B_I = 0  # flap inertia about the hinge [kg m^2]
B_S = 1  # first mass moment about the hinge [kg m]
B_M = 2  # mass outboard of the hinge [kg]
B_K = 3  # flap spring [N m/rad]
B_PRECONE = 4  # rad
B_PITCH0 = 5  # rigging pitch offset [rad]
B_DOF = 6  # which flap degree of freedom moves this blade
B_SIGN = 7  # blade flap = precone + sign * q[dof]
B_STOPUP = 8  # up-stop flap angle [rad]
B_STOPDN = 9  # down-stop flap angle [rad]
B_KSTOP = 10  # stop spring past either stop [N m/rad]
B_KZ = 11  # lag spring about the lag hinge [N m/rad] (rotors with R_LAG)
B_CZ = 12  # lag damper, linear viscous, about the lag hinge [N m s/rad]
B_Z0 = 13  # lag angle at which the lag spring is relaxed [rad]
N_BP = 14

# --- per-station parameters ST[n_rotors, max_blades, max_stations, N_ST] --------------------------------
S_R = 0  # radius from the shaft axis [m]
S_DR = 1  # annulus width [m]
S_CHORD = 2  # m
S_TWIST = 3  # built-in twist relative to 0.75 R [rad]
S_WLIFT = 4  # fraction of the annulus inboard of the tip-loss radius B R
S_AF = 5  # airfoil table index
S_DCM = 6  # incompressible quarter-chord moment-coefficient increment of a trim tab (pack.tab_increments;
# 0 without one); the tab's lift is a zero-lift angle shift folded into S_TWIST
N_ST = 7

# --- surfaces SP[n_surfaces, N_SP] ---------------------------------------------------------------------
P_POS = 0  # 0..2 relative to the CG [m]
P_C = 3  # 3..11 C_bs row-major (surface frame: x chord forward, y span, z lift-negative)
P_AREA = 12
P_KALPHA = 13  # induced angle per unit lift coefficient [rad]: alpha_eff = alpha - P_KALPHA C_L (surface.py)
P_KIND = 14  # induced-drag factor 1 / (pi e AR)
P_AF = 15
P_WASH = 16  # rotor index (-1: none)
P_WASHK = 17  # fraction of that rotor's induced velocity
P_CHORD = 18  # mean chord S/b [m] (pitching moment)
P_MIXM = 19  # 19..22: deflection [rad] = m @ u (rad/rad, the pilot controls U_*), nose up about the span (the
P_MIXN = 23  # incidence, in P_C, is its offset); P_MIXN: the number of nonzero entries of m (0: never deflected)
# scheduled incidence (a stabilator's schedule; surface.py scheduled_incidence): the incidence turns by
# clamp(T(V_eq, collective) + P_SCHQ q, P_SCHLO, P_SCHHI) more, T bilinear in the equivalent airspeed and the
# collective control, constant beyond its breakpoints
P_SCHN = 24  # number of airspeed breakpoints (0: no schedule)
P_SCHM = 25  # number of collective breakpoints (0: the airspeed alone)
P_SCHQ = 26  # incidence per pitch rate [rad per rad/s = s]
P_SCHLO = 27  # clamp of the scheduled incidence [rad] (+-10 rad: none)
P_SCHHI = 28
P_SCHV = 29  # SCHEDULE_POINTS equivalent airspeeds [m/s]
P_SCHC = P_SCHV + SCHEDULE_POINTS  # SCHEDULE_POINTS collective values [rad]
P_SCHT = P_SCHC + SCHEDULE_POINTS  # the table [rad], speed-major: T[i, j] at P_SCHT + i * max(P_SCHM, 1) + j
P_WVORTEX = P_SCHT + SCHEDULE_POINTS * SCHEDULE_POINTS  # = 109; 1: washed by the vortex wake of rotor P_WASH
P_WTAB = P_WVORTEX + 1  # (its table at P_WTAB), 0: by the wake cylinder
N_SP = P_WTAB + N_WAKE_TABLE
# (wash: the point is washed only while the skewed wake of rotor P_WASH reaches it, inflow.rotor_wash)

# --- fuselage FP[n_fuselage (0 or 1), N_FP] --------------------------------------------------------------
F_POS = 0  # 0..2 reference point relative to the CG, body axes [m]
F_FX = 3  # drag areas f along body x, y, z [m^2]
F_FY = 4
F_FZ = 5
F_VOLM = 6  # pitching-moment volume [m^3]
F_VOLN = 7  # yawing-moment volume [m^3]
F_WASH = 8  # rotor index (-1: none)
F_WASHK = 9  # fraction of that rotor's induced velocity
F_MODEL = 10  # 0: drag areas (F_FX..F_VOLN), 1: coefficient tables (F_TA, F_TB)
F_TA = 11  # airfoil-table index of the alpha table: (cx, cz, cm) per unit q S (cm per unit q S l)
F_TB = 12  # airfoil-table index of the beta table: (cy, cl, cn)
F_S = 13  # reference area S [m^2]
F_L = 14  # reference length l [m]
F_HUB = 15  # hub-and-mast drag area f [m^2] (0: none)
F_HUBP = 16  # 16..18 where it acts, relative to the CG, body axes [m]
F_GEAR = 19  # landing-gear drag area f [m^2] (0: none)
F_GEARP = 20  # 20..22 where it acts, relative to the CG [m]
F_WVORTEX = 23  # 1: washed by the vortex wake of rotor F_WASH (its table at F_WTAB), 0: by the wake cylinder
F_WTAB = 24
N_FP = F_WTAB + N_WAKE_TABLE

# --- mass MP[N_MP] -----------------------------------------------------------------------------------------
M_MASS = 0
M_I = 1  # 1..9 inertia tensor row-major [kg m^2]
M_IINV = 10  # 10..18 its inverse
N_MP = 19

# --- drivetrain DP[N_DP] --------------------------------------------------------------------------------
D_FREE = 0  # 0 governed, 1 free
D_INERTIA = 1
D_TORQUE = 2
D_OMEGA = 3  # reference speed [rad/s]
N_DP = 4

# --- environment EN[N_EN] (per run) ----------------------------------------------------------------------
E_RHO = 0  # kg/m^3
E_SOUND = 1  # m/s
E_G = 2  # m/s^2
N_EN = 3

# --- pilot controls U[N_U] (rad) ---------------------------------------------------------------------------
U_COLL = 0
U_LAT = 1  # lateral cyclic: + tilts the disc to the right
U_LON = 2  # longitudinal cyclic: + tilts the disc forward (stick forward)
U_PED = 3  # tail-rotor collective (pedal): + more tail-rotor thrust
N_U = 4
CONTROL_NAMES = ("collective", "lateral_cyclic", "longitudinal_cyclic", "pedal")  # = rotortrim.signals.CONTROLS (tested)

# --- per-blade scratch in the rotor kernel -----------------------------------------------------------
W_BLADE = 8  # per blade: dof, sign, S*w (3), (e S e_r x w + I h) (3)
# rotor_loads' Peters-He scratch after its tip-loss weights: cos and sin of the harmonics, the induced velocity's
# polynomial in r/R, the loads' moments, the forcing (cosine, sine states), the L matrix and its right-hand side
N_W_PH = 4 * PH_NPOLY + PH_MAXC + PH_MAXS + PH_MAXC * PH_MAXC + PH_MAXC
# the free-flight solve of the body-acceleration loop (aircraft.aircraft_rhs): the last floats of the scratch
N_W_COUPLING = 144  # a, g, f, f_prev, g_prev (6 each), Q, R, dG (6 x 6 each), gamma (6)

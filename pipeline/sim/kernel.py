"""The time-stepping loop of the mission simulation (backward simulation with forward elements).

The loop owns time, distance, speed, gear, shift timers, traction interruption, stop state, look-ahead
coasting state and the PT1 state of the engine; it calls small physics functions for the powertrain
(road loads -> axle -> retarder -> gearbox -> clutch -> engine).  Everything is plain floats and numpy
arrays so that :func:`pipeline.sim.jit.jit` can compile it (and ``NUMBA_DISABLE_JIT=1`` runs the same
code as Python).  Tables are 2-D float arrays, looked up by linear interpolation clamped at the ends.

Within a step of length ``dt`` the acceleration is constant, so speed and engine speed change linearly.
All powers are step averages defined so that each step's energy balance closes exactly:

- air drag work ``1/2 rho CdA (v1^2 + v2^2)/2 * ds`` (exact integral of ``F_air v dt`` for linear v);
- rolling, grade and inertia forces times ``ds``; inertia ``m_eff a ds = 1/2 m_eff (v2^2 - v1^2)``;
- shaft powers = torque x average angular speed; rotating inertias ``I w_avg dw/dt = 1/2 I (w2^2 - w1^2)/dt``;
- transmission components ``T_in = T_out / i + T_loss(w_in, T_in)`` (VTLM.md convention, both directions).

See ``docs/simulation.md`` for the driver, shift and engine rules applied per step.
"""
from __future__ import annotations

import math

from .components import components_advance, components_power
from .jit import jit, jit_inline
from .lookup import bracket_at

# --- groups of arrays handed to the loop (tuples; numba passes them as one argument) ---------------------
# pt, the powertrain: its flat table (scalar parameters and every powertrain table in one array, see below)
PT_TAB = 0
# ... and the components (pipeline.sim.components): parameter rows, flat tables, state rows (updated in place)
PT_CPAR = 1
PT_CTAB = 2
PT_CST = 3
# ... and the waste heat recovery unit's tables in one flat array (pipeline.sim.whr_step.pack_whr; null tables without one)
PT_WHR = 4
# sh, the shift polygons: downshift lines (gear, point, torque/speed), their point counts, upshift lines, counts
SH_PD = 0
SH_PDN = 1
SH_PU = 2
SH_PUN = 3
# road, the cycle and the driver: cycle rows, stops, speed drops, acceleration limits, braking distances,
# look-ahead decision-factor tables over target speed and speed drop
RD_CYC = 0
RD_STOPS = 1
RD_DROPS = 2
RD_ACC = 3
RD_BRK = 4
RD_DFV = 5
RD_DFD = 6

# --- scalar parameter indices (par array) ---------------------------------------------------------------
P_DT = 0
P_MASS = 1
P_MEFF = 2          # mass + reduced wheel mass
P_RRC = 3
P_RHO = 4
P_G = 5
P_RDYN = 6
P_AXLE = 7
P_I_GBX = 8
P_I_ENG = 9
P_IDLE = 10         # rad/s
P_WUP_MAX = 11      # forced upshift speed min(n95h, gearbox max input speed), rad/s
P_TI = 12
P_RESERVE = 13
P_SKIP = 14
P_EARLY = 15
P_UP_AFTER_DOWN = 16
P_DOWN_AFTER_UP = 17
P_UP_MIN_ACC = 18
P_START_RESERVE = 19
P_START_SPEED = 20
P_START_ACC = 21
P_MIN_SHIFT = 22
P_LAC_ON = 23
P_LAC_FACTOR = 24
P_LAC_OFFSET = 25
P_LAC_SCALING = 26
P_LAC_MIN_V = 27    # m/s
P_OS_MODE = 28      # 0 off, 1 overspeed, 2 eco-roll
P_OS_MIN_V = 29     # m/s
P_OS_OVER = 30      # m/s
P_OS_UNDER = 31     # m/s
P_RET_TYPE = 32     # 0 none, 1 primary, 2 secondary
P_RET_RATIO = 33
P_S_END = 34
P_SS_ON = 35
P_SS_DELAY = 36
P_SS_MIN_TIME = 37
P_NGEAR = 38
P_WMAX_ENG = 39     # highest full-load speed, rad/s
P_EVENT_ITER = 40   # bisection steps locating a gear-shift decision within a step (0 = off)
P_LAC_MODEL = 41    # look-ahead coasting: 0 decision factor (current VECTO), 1 fixed deceleration (LAC.Dec)
P_LAC_DEC = 42      # fixed-deceleration model: target retardation, m/s2 (< 0)
P_PIDLE = 43        # stationary full-load power at idle speed, W (set by the loop at its start)
P_START_MODEL = 44  # launch gear: 0 start-gear rule at every launch (current VECTO), 1 VECTO 3.0.1 (launch_gear)
N_PAR = 45

# --- the powertrain's flat table (``pt[PT_TAB]``, built by ``pipeline.sim.mission.pack_powertrain``) -------
# A compiled call receives every array of its arguments as a dozen machine words and updates each array's
# reference count on entry and return; one flat array instead of one array per table makes the calls of the
# hot functions cheap.  Layout: the N_PAR scalar parameters (``P_*``, so the table is also the parameter
# vector), a header of offsets and sizes (``T_*``, stored as floats), then the tables, each row-major as in its
# 2-D/3-D array.  A 2-D table's header entry is (offset, rows, columns): CdA over speed (speed, CdA), the full
# load (speed, full-load torque, motoring torque, PT1 time constant), the auxiliaries over engine speed
# (speed, power), the gears (ratio, input-torque limit; gear g in row g - 1), the retarder loss (speed, torque).
T_CDA = N_PAR
T_FL = N_PAR + 3
T_AUX = N_PAR + 6
T_GEARS = N_PAR + 9
T_RET = N_PAR + 12
# the loss maps (index 0 the axle, g the gear g): offsets of the speed axes [n_maps, S], torque axes
# [n_maps, T], losses [n_maps, S, T] and point counts [n_maps, 2] (speeds, torques used), then S and T
T_LM_W = N_PAR + 15
T_LM_T = N_PAR + 16
T_LM_L = N_PAR + 17
T_LM_N = N_PAR + 18
T_LM_S = N_PAR + 19
T_LM_TN = N_PAR + 20
N_TAB_HEADER = 21

# --- output columns -------------------------------------------------------------------------------------
C_T = 0
C_DT = 1
C_S1 = 2
C_S2 = 3
C_V1 = 4
C_V2 = 5
C_A = 6
C_VT = 7
C_GRAD = 8
C_GEAR = 9
C_WE1 = 10
C_WE2 = 11
C_TFC = 12
C_TFULL = 13
C_TDRAG = 14
C_TOUT = 15
C_PWHEEL = 16
C_PAIR = 17
C_PROLL = 18
C_PGRAD = 19
C_PINV = 20     # vehicle + wheel inertia
C_PBRAKE = 21
C_PGBX = 22
C_PAXLE = 23
C_PRET = 24
C_PCLUTCH = 25
C_PAUX = 26
C_PINE = 27     # engine inertia
C_PING = 28     # gearbox inertia
C_PFC = 29
C_ACTION = 30
C_FLAG_FL = 31
C_FLAG_DRAG = 32
C_ENG_ON = 33
C_AUX_OFF = 34
C_SLIP = 35
C_TI = 36
C_WG2 = 37
C_PCOMP = 38    # crankshaft power of the components (as used in the powertrain evaluation)
N_COL = 39      # the components' modal outputs follow from column N_COL on

# --- driver actions --------------------------------------------------------------------------------------
A_STOP = 0
A_ACCELERATE = 1
A_CRUISE = 2
A_DECELERATE = 3
A_BRAKE = 4
A_COAST = 5
A_OVERSPEED = 6
A_ECOROLL = 7
A_SHIFT = 8
A_FULL_LOAD = 9
A_ROLL = 10
ACTION_NAMES = ("stop", "accelerate", "cruise", "decelerate", "brake", "coast", "overspeed", "eco-roll",
                "shift", "full-load", "roll")

# --- status codes ---------------------------------------------------------------------------------------
S_OK = 0
S_CAPACITY = 1
S_STALL = 2
S_NO_PROGRESS = 3
S_SPIN = 4            # the loop turned SPIN_LIMIT times without writing a step (no decision advances time)

#: Loop iterations without a written step after which the loop gives up (a normal step takes 1-3).
SPIN_LIMIT = 10000

BIG = 1e30


@jit
def interp_tab(x, tab, xc, yc):
    """Linear interpolation in column ``yc`` over column ``xc`` of a 2-D table, clamped at the ends."""
    n = tab.shape[0]
    if x <= tab[0, xc]:
        return tab[0, yc]
    if x >= tab[n - 1, xc]:
        return tab[n - 1, yc]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[mid, xc] <= x:
            lo = mid
        else:
            hi = mid
    x0 = tab[lo, xc]
    x1 = tab[hi, xc]
    if x1 <= x0:
        return tab[hi, yc]
    return tab[lo, yc] + (tab[hi, yc] - tab[lo, yc]) * (x - x0) / (x1 - x0)


@jit_inline
def tab_interp(x, tab, h, xc, yc):
    """:func:`interp_tab` on the 2-D table of header entry ``h`` of the powertrain's flat table ``tab``
    (``T_CDA``, ``T_FL``, ...): linear in column ``yc`` over column ``xc``, clamped at the ends."""
    o = int(tab[h])
    n = int(tab[h + 1])
    nc = int(tab[h + 2])
    if x <= tab[o + xc]:
        return tab[o + yc]
    last = o + (n - 1) * nc
    if x >= tab[last + xc]:
        return tab[last + yc]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[o + mid * nc + xc] <= x:
            lo = mid
        else:
            hi = mid
    x0 = tab[o + lo * nc + xc]
    x1 = tab[o + hi * nc + xc]
    if x1 <= x0:
        return tab[o + hi * nc + yc]
    return tab[o + lo * nc + yc] + (tab[o + hi * nc + yc] - tab[o + lo * nc + yc]) * (x - x0) / (x1 - x0)


@jit
def gear_ratio(tab, g):
    """Ratio of gear ``g`` (1-based) from the powertrain's flat table."""
    return tab[int(tab[T_GEARS]) + (g - 1) * int(tab[T_GEARS + 2])]


@jit
def gear_torque_limit(tab, g):
    """Input-torque limit of gear ``g`` (1-based) from the powertrain's flat table. [N m]"""
    return tab[int(tab[T_GEARS]) + (g - 1) * int(tab[T_GEARS + 2]) + 1]


@jit_inline
def full_load_at(w, tab):
    """Stationary full-load torque, motoring torque and PT1 time constant at engine speed ``w`` (one search in
    the full-load table of the powertrain's flat table ``tab``)."""
    o = int(tab[T_FL])
    n = int(tab[T_FL + 1])
    nc = int(tab[T_FL + 2])
    if w <= tab[o]:
        return tab[o + 1], tab[o + 2], tab[o + 3]
    last = o + (n - 1) * nc
    if w >= tab[last]:
        return tab[last + 1], tab[last + 2], tab[last + 3]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[o + mid * nc] <= w:
            lo = mid
        else:
            hi = mid
    a = o + lo * nc
    b = o + hi * nc
    f = (w - tab[a]) / (tab[b] - tab[a])
    return (tab[a + 1] + (tab[b + 1] - tab[a + 1]) * f, tab[a + 2] + (tab[b + 2] - tab[a + 2]) * f,
            tab[a + 3] + (tab[b + 3] - tab[a + 3]) * f)


@jit
def loss_torque(g, w, t, tab):
    """Torque loss of gear ``g`` (0 = axle) at input speed ``w`` [rad/s] and input torque ``t`` [N m] (loss maps
    of the powertrain's flat table ``tab``).

    Bilinear on the regular grid, clamped at the grid edges (the LossMap contract of the LAB stage).
    """
    on = int(tab[T_LM_N]) + 2 * g
    ns = int(tab[on])
    nt = int(tab[on + 1])
    if ns == 0 or nt == 0:
        return 0.0
    s_max = int(tab[T_LM_S])
    t_max = int(tab[T_LM_TN])
    ol = int(tab[T_LM_L]) + g * s_max * t_max
    if ns == 1 and nt == 1:
        return tab[ol]
    i, fx = bracket_at(tab, int(tab[T_LM_W]) + g * s_max, ns, w)
    j, fy = bracket_at(tab, int(tab[T_LM_T]) + g * t_max, nt, t)
    if ns == 1:
        return tab[ol + j] * (1.0 - fy) + tab[ol + j + 1] * fy
    if nt == 1:
        return tab[ol + i * t_max] * (1.0 - fx) + tab[ol + (i + 1) * t_max] * fx
    l00 = tab[ol + i * t_max + j]
    l10 = tab[ol + (i + 1) * t_max + j]
    l01 = tab[ol + i * t_max + j + 1]
    l11 = tab[ol + (i + 1) * t_max + j + 1]
    return (l00 * (1.0 - fx) * (1.0 - fy) + l10 * fx * (1.0 - fy) + l01 * (1.0 - fx) * fy + l11 * fx * fy)


@jit_inline
def input_torque(g, w, t_out_reduced, tab):
    """Input torque ``T_in = T_out/i + T_loss(w, T_in)`` (VTLM.md convention, drive and drag alike; loss maps of
    the powertrain's flat table ``tab``).

    At fixed speed the bilinear loss is linear in torque within a grid cell (constant beyond the grid edges),
    so the equation is solved exactly cell by cell: ``T_in = (x + L_j - s T_j) / (1 - s)``; the cell is
    re-selected until the solution lies in it (one or two passes in practice).
    """
    on = int(tab[T_LM_N]) + 2 * g
    ns = int(tab[on])
    nt = int(tab[on + 1])
    if ns == 0 or nt == 0:
        return t_out_reduced
    s_max = int(tab[T_LM_S])
    t_max = int(tab[T_LM_TN])
    ol = int(tab[T_LM_L]) + g * s_max * t_max
    ot = int(tab[T_LM_T]) + g * t_max
    i, fx = bracket_at(tab, int(tab[T_LM_W]) + g * s_max, ns, w)
    i1 = i + 1 if ns > 1 else i
    r0 = ol + i * t_max       # loss row of speed node i
    r1 = ol + i1 * t_max      # ... and of node i1
    x = t_out_reduced
    if nt == 1:
        return x + tab[r0] * (1.0 - fx) + tab[r1] * fx
    t = x
    for _ in range(6):
        if t <= tab[ot]:
            loss = tab[r0] * (1.0 - fx) + tab[r1] * fx
            t_new = x + loss
            if t_new <= tab[ot]:
                return t_new
        elif t >= tab[ot + nt - 1]:
            loss = tab[r0 + nt - 1] * (1.0 - fx) + tab[r1 + nt - 1] * fx
            t_new = x + loss
            if t_new >= tab[ot + nt - 1]:
                return t_new
        else:
            j, fy = bracket_at(tab, ot, nt, t)
            l0 = tab[r0 + j] * (1.0 - fx) + tab[r1 + j] * fx
            l1 = tab[r0 + j + 1] * (1.0 - fx) + tab[r1 + j + 1] * fx
            slope = (l1 - l0) / (tab[ot + j + 1] - tab[ot + j])
            t_new = (x + l0 - slope * tab[ot + j]) / (1.0 - slope)
            if tab[ot + j] - 1e-12 <= t_new <= tab[ot + j + 1] + 1e-12:
                return t_new
        t = t_new
    # fall back to the plain fixed point (cell hopping at a kink)
    for _ in range(3):
        t = x + loss_torque(g, w, t, tab)
    return t


@jit
def pt1_full_load_power(p_st, p_prev, pt1, dt, p_idle):
    """Transient (PT1) full-load power reached at the end of a step. [W]

    VECTO user manual, *Engine: Transient Full Load* (``Engine_DynamicFullLoad.md``, VECTO 3 form):
    ``P_dyn = P_stat (1 - exp(-t*/PT1))`` with ``t* = t*_prev + dt`` and
    ``t*_prev = PT1 ln(1 / (1 - P_prev / P_stat))``, i.e. ``P_dyn = P_stat - (P_stat - P_prev) exp(-dt/PT1)``:
    the power the PT1 build-up reaches at the end of the step from the engine power ``P_prev`` of the previous
    step (negative powers count as 0).  The result is never below the full-load power at idle speed
    ``p_idle`` (VECTO limits the dynamic full load from below by it; capped at ``P_stat``).

    Parameters
    ----------
    p_st : float
        Stationary full-load power at the step's engine speed. [W]
    p_prev : float
        Engine power of the previous step. [W]
    pt1 : float
        PT1 time constant at the step's engine speed. [s]
    dt : float
        Step length. [s]
    p_idle : float
        Stationary full-load power at idle speed. [W]
    """
    if p_st <= 0.0:
        return p_st
    if pt1 <= 0.0 or p_prev >= p_st:
        return p_st
    r = p_prev / p_st if p_prev > 0.0 else 0.0
    p_dyn = p_st * (1.0 - (1.0 - r) * math.exp(-dt / pt1))
    floor = p_idle if p_idle < p_st else p_st
    return p_dyn if p_dyn > floor else floor


#: VECTO's nominal simulation interval [s]: the end-of-step PT1 value of ``pt1_full_load_power`` is the limit
#: VECTO applies over an interval of this length (``Engine_DynamicFullLoad.md``)
PT1_REFERENCE_STEP_S = 0.5


@jit
def pt1_step_full_load_power(p_st, p_prev, pt1, dt, p_idle):
    """Transient full-load power limiting a step of length ``dt`` and the PT1 state at its end. [W]

    VECTO limits an interval by the PT1 value reached at its end (:func:`pt1_full_load_power`); over its
    nominal interval ``PT1_REFERENCE_STEP_S`` = 0.5 s that is the build-up curve read 0.25 s after the interval's
    mid-time.  The limit of a step of any length is that same curve read 0.25 s after the step's mid-time
    (``dt/2 + PT1_REFERENCE_STEP_S/2`` after its start), so that a 0.5 s step reproduces VECTO exactly and a
    shorter step gives the same build-up over the same time (halving the step does not slow down every
    launch and every pull after a gear shift by a quarter of the step).  The state carried to the next step is
    the curve at the step's end (``dt`` after its start), equal to the limit for a 0.5 s step.

    Returns
    -------
    p_limit, p_end : float
        Full-load power limiting the step and PT1 state at its end. [W]
    """
    p_limit = pt1_full_load_power(p_st, p_prev, pt1, 0.5 * (dt + PT1_REFERENCE_STEP_S), p_idle)
    p_end = pt1_full_load_power(p_st, p_prev, pt1, dt, p_idle)
    return p_limit, p_end


@jit
def idle_full_load_power(par):
    """Stationary full-load power at idle speed, the floor of the transient full load (evaluated once per run
    by :func:`run_kernel` into ``par[P_PIDLE]``; ``par`` the powertrain's flat table). [W]"""
    return par[P_PIDLE]


@jit
def road_forces(a, v1, dt, sinb, cosb, par):
    """Step-average air, roll, grade and inertia forces [N] and the end speed [m/s] (``par``: the powertrain's
    flat table, parameters and CdA over speed)."""
    v2 = v1 + a * dt
    if v2 < 0.0:
        v2 = 0.0
    vavg = 0.5 * (v1 + v2)
    c = tab_interp(vavg, par, T_CDA, 0, 1)
    f_air = 0.5 * par[P_RHO] * c * 0.5 * (v1 * v1 + v2 * v2)
    f_roll = par[P_RRC] * par[P_MASS] * par[P_G] * cosb
    f_grad = par[P_MASS] * par[P_G] * sinb
    f_inert = par[P_MEFF] * (v2 - v1) / dt
    return v2, f_air, f_roll, f_grad, f_inert


@jit
def eval_engaged(a, v1, dt, g, sinb, cosb, f_brake, p_prev, pt, motoring_solve):
    """Powertrain backwards from the wheels to the engine for acceleration ``a`` in gear ``g`` (clutch engaged
    or slipping at idle).  Returns the operating point and all step-average loss powers.  ``motoring_solve``
    (1.0 inside :func:`solve_acceleration` mode 1, else 0.0) is handed to the components (``OP_MOTORING_SOLVE``
    of :data:`pipeline.sim.components.OP_FIELDS`).
    """
    par = pt[PT_TAB]
    v2, f_air, f_roll, f_grad, f_inert = road_forces(a, v1, dt, sinb, cosb, par)
    r = par[P_RDYN]
    ia = par[P_AXLE]
    ig = gear_ratio(par, g)
    vavg = 0.5 * (v1 + v2)
    f_dt = f_air + f_roll + f_grad + f_inert + f_brake
    w_wheel = vavg / r
    t_wheel = f_dt * r
    w_ax = w_wheel * ia
    t_ax_in = input_torque(0, w_ax, t_wheel / ia, par)
    p_ax = (t_ax_in - t_wheel / ia) * w_ax
    p_ret = 0.0
    t_gout = t_ax_in
    if par[P_RET_TYPE] == 2.0:
        w_r = w_ax * par[P_RET_RATIO]
        tl = tab_interp(w_r, par, T_RET, 0, 1)
        t_gout += tl * par[P_RET_RATIO]
        p_ret = tl * w_r
    w_g1 = v1 / r * ia * ig
    w_g2 = v2 / r * ia * ig
    w_g = 0.5 * (w_g1 + w_g2)
    t_gin = input_torque(g, w_g, t_gout / ig, par)
    p_gbx = (t_gin - t_gout / ig) * w_g
    t_ing = par[P_I_GBX] * (w_g2 - w_g1) / dt
    p_ing = t_ing * w_g
    t_gin += t_ing
    if par[P_RET_TYPE] == 1.0:
        w_r = w_g * par[P_RET_RATIO]
        tl = tab_interp(w_r, par, T_RET, 0, 1)
        t_gin += tl * par[P_RET_RATIO]
        p_ret = tl * w_r
    idle = par[P_IDLE]
    w_e1 = w_g1 if w_g1 > idle else idle
    w_e2 = w_g2 if w_g2 > idle else idle
    w_e = 0.5 * (w_e1 + w_e2)
    p_clutch = t_gin * (w_e - w_g)
    p_aux = tab_interp(w_e, par, T_AUX, 0, 1)
    p_comp = 0.0
    p_aux_all = p_aux
    t_ine = par[P_I_ENG] * (w_e2 - w_e1) / dt
    t_st, t_drag, pt1 = full_load_at(w_e, par)
    if pt[PT_CPAR].shape[0] > 0:
        # the motoring margin as components_update forms it from the step row (same operations, same bits)
        op = (dt, vavg, (v2 - v1) / dt, w_e, t_gin, 1.0, 1.0, math.nan,
              t_drag - t_gin - p_aux / w_e - (t_ine * w_e) / w_e, f_brake * vavg, motoring_solve)
        p_comp = components_power(pt[PT_CPAR], pt[PT_CTAB], pt[PT_CST], pt[PT_WHR], op)
        p_aux_all = p_aux + p_comp
    t_fc = t_gin + p_aux_all / w_e + t_ine
    p_lim, p_dyn = pt1_step_full_load_power(t_st * w_e, p_prev, pt1, dt, idle_full_load_power(par))
    t_full = p_lim / w_e
    return (v2, t_fc, t_full, t_drag, t_gin, w_e1, w_e2, f_air, f_roll, f_grad, f_inert, p_ax, p_gbx, p_ret,
            p_clutch, p_aux, t_ine * w_e, p_ing, f_dt, w_g2, p_dyn, p_comp)


@jit
def excess(mode, res, t_gin_max):
    """Excess torque of the operating point ``res`` of :func:`eval_engaged` [N m]: mode 0 (full load)
    ``max(T_fc - T_full, T_gin - T_limit)`` with ``T_limit = t_gin_max`` the gear's input-torque limit; mode 1
    (motoring) ``T_fc - T_drag``.  Increasing in the acceleration (and in the brake force)."""
    if mode == 0:
        e1 = res[1] - res[2]
        e2 = res[4] - t_gin_max
        return e1 if e1 > e2 else e2
    return res[1] - res[3]


#: Stand-in for an operating point not evaluated yet (a bracket end of :func:`solve_acceleration`).
NOT_EVALUATED = (math.nan,) * 22


@jit
def solve_acceleration(mode, lo, hi, step, p_prev, pt):
    """Acceleration where the (increasing) excess of ``mode`` (:func:`excess`) crosses zero, on its feasible
    side, and its operating point.

    Mode 0 (full load): largest ``a`` in ``[a_lo, a_hi]`` with excess <= 0 (``a_lo`` returned if none).
    Mode 1 (motoring): smallest ``a`` with ``T_fc >= T_drag``; its evaluations carry ``motoring_solve = 1``
    (the smart alternators at capacity while the motoring margin is positive,
    :func:`pipeline.sim.components.electrical_step`), so callers use its acceleration and evaluate the
    operating point there themselves.  Illinois-modified regula falsi.

    ``lo``, ``hi``: the bracket ends ``(a, res)``, ``res`` the operating point of :func:`eval_engaged` at ``a``
    when the caller has evaluated it already, else :data:`NOT_EVALUATED`; ``step = (v1, dt, g, sinb, cosb)``.
    Returns ``(a, res)``: the acceleration and its operating point (evaluated at most once each).
    """
    v1, dt, g, sinb, cosb = step
    t_max = gear_torque_limit(pt[PT_TAB], g)
    solve = 1.0 if mode == 1 else 0.0
    a_lo, r_lo = lo
    a_hi, r_hi = hi
    if math.isnan(r_lo[0]):
        r_lo = eval_engaged(a_lo, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, solve)
    if math.isnan(r_hi[0]):
        r_hi = eval_engaged(a_hi, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, solve)
    f_lo = excess(mode, r_lo, t_max)
    f_hi = excess(mode, r_hi, t_max)
    if mode == 0:
        if f_lo > 0.0:
            return a_lo, r_lo
        if f_hi <= 0.0:
            return a_hi, r_hi
    else:
        if f_lo >= 0.0:
            return a_lo, r_lo
        if f_hi < 0.0:
            return a_hi, r_hi
    side = 0
    for _ in range(60):
        a_m = (a_lo * f_hi - a_hi * f_lo) / (f_hi - f_lo)
        if not (a_m > a_lo and a_m < a_hi):
            a_m = 0.5 * (a_lo + a_hi)
        r_m = eval_engaged(a_m, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, solve)
        f_m = excess(mode, r_m, t_max)
        if abs(f_m) < 1e-7:
            if mode == 0 and f_m <= 0.0:
                return a_m, r_m
            if mode == 1 and f_m >= 0.0:
                return a_m, r_m
        if f_m > 0.0:
            a_hi = a_m
            f_hi = f_m
            r_hi = r_m
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            a_lo = a_m
            f_lo = f_m
            r_lo = r_m
            if side == -1:
                f_hi *= 0.5
            side = -1
        if a_hi - a_lo < 1e-9 or (f_hi - f_lo) < 1e-7:
            break
    if mode == 0:
        return a_lo, r_lo
    return a_hi, r_hi


@jit
def solve_brake_force(a, step, res0, p_prev, pt):
    """Brake force [N] >= 0 with which the engine runs exactly on its motoring curve at acceleration ``a``, and
    the operating point with it.  ``step = (v1, dt, g, sinb, cosb)``; ``res0`` the operating point of
    :func:`eval_engaged` at ``a`` without brake force (the caller's)."""
    v1, dt, g, sinb, cosb = step
    v2, f_air, f_roll, f_grad, f_inert = road_forces(a, v1, dt, sinb, cosb, pt[PT_TAB])
    f_tot = f_air + f_roll + f_grad + f_inert
    b_lo = 0.0
    b_hi = -f_tot if f_tot < 0.0 else 0.0
    r_hi = eval_engaged(a, v1, dt, g, sinb, cosb, b_hi, p_prev, pt, 0.0)
    if r_hi[1] - r_hi[3] <= 0.0:
        return b_hi, r_hi
    f_lo = excess(1, res0, 0.0)
    if f_lo >= 0.0:
        return 0.0, res0
    f_hi = r_hi[1] - r_hi[3]
    side = 0
    for _ in range(60):
        b_m = (b_lo * f_hi - b_hi * f_lo) / (f_hi - f_lo)
        if not (b_m > b_lo and b_m < b_hi):
            b_m = 0.5 * (b_lo + b_hi)
        r_m = eval_engaged(a, v1, dt, g, sinb, cosb, b_m, p_prev, pt, 0.0)
        f_m = excess(1, r_m, 0.0)
        if f_m >= 0.0 and f_m < 1e-7:
            return b_m, r_m
        if f_m >= 0.0:
            b_hi = b_m
            f_hi = f_m
            r_hi = r_m
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            b_lo = b_m
            f_lo = f_m
            if side == -1:
                f_hi *= 0.5
            side = -1
        if b_hi - b_lo < 1e-6:
            break
    return b_hi, r_hi


@jit
def polygon_speed(poly, npts, t):
    """Shift-line engine speed [rad/s] at torque ``t``: ``poly[k] = (torque, speed)`` sorted by torque;
    constant below the first point, last segment extrapolated above the last."""
    n = int(npts)
    if t <= poly[0, 0]:
        return poly[0, 1]
    if t >= poly[n - 1, 0]:
        t0 = poly[n - 2, 0]
        t1 = poly[n - 1, 0]
        if t1 > t0:
            return poly[n - 1, 1] + (poly[n - 1, 1] - poly[n - 2, 1]) * (t - t1) / (t1 - t0)
        return poly[n - 1, 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if poly[mid, 0] <= t:
            lo = mid
        else:
            hi = mid
    return poly[lo, 1] + (poly[hi, 1] - poly[lo, 1]) * (t - poly[lo, 0]) / (poly[hi, 0] - poly[lo, 0])

@jit
def fixed_deceleration_curve_acceleration(v1, dt, d_k, v_k, a_lac):
    """Acceleration that brings the vehicle at the end of a step onto the fixed-deceleration coasting curve
    into a lower target ``v_k`` at distance ``d_k`` ahead.

    The curve of the fixed-deceleration look-ahead model (manual *Driver: Look-Ahead Coasting*, VECTO 2 text:
    coasting starts ``(v² − v_k²) / (2 |a_lookahead|)`` before the target) is
    ``v_c(s) = sqrt(v_k² + 2 |a_lookahead| (s_k − s))``; it is read at the point reached after the step at the
    start speed (``d_k − v1 dt``, at least 0).

    Parameters
    ----------
    v1 : float
        Speed at the start of the step. [m/s]
    dt : float
        Step length. [s]
    d_k : float
        Distance to the lower target's point. [m]
    v_k : float
        Lower target speed. [m/s]
    a_lac : float
        Target retardation of the model (``LAC.Dec``, < 0). [m/s²]
    """
    d_end = d_k - v1 * dt
    if d_end < 0.0:
        d_end = 0.0
    v_c = math.sqrt(v_k * v_k - 2.0 * a_lac * d_end)
    return (v_c - v1) / dt



@jit
def braking_limit(s, v1, dt, a_max, drops, dptr, brk):
    """Largest acceleration that keeps the end speed on or below every braking trajectory ahead.

    For a drop to ``v_k`` at ``s_k`` the highest admissible speed at distance ``x`` is
    ``V_k(x) = D^-1(D(v_k) + s_k - x)`` with ``D`` the braking-distance table (deceleration limit).
    Returns ``(a_allow, k)``: ``a_allow = BIG`` and ``k = -1`` if nothing limits.
    """
    a_allow = BIG
    kmin = -1
    horizon = interp_tab(v1 + max(a_max, 0.0) * dt, brk, 0, 1) + (v1 + max(a_max, 0.0) * dt) * dt + 1.0
    nd = drops.shape[0]
    k = dptr
    while k < nd and drops[k, 0] - s <= horizon:
        sk = drops[k, 0]
        vk = drops[k, 1]
        dk = interp_tab(vk, brk, 0, 1)
        a_hi = a_max if a_max < a_allow else a_allow
        s2 = s + v1 * dt + 0.5 * a_hi * dt * dt
        v2 = v1 + a_hi * dt
        vlim = interp_tab(dk + max(sk - s2, 0.0), brk, 1, 0)
        if v2 > vlim:
            a_lo = -v1 / dt
            g_lo = -interp_tab(dk + max(sk - (s + 0.5 * v1 * dt), 0.0), brk, 1, 0)
            g_hi = v2 - vlim
            if g_lo >= 0.0:
                a_k = a_lo
            else:
                side = 0
                for _ in range(50):
                    a_m = (a_lo * g_hi - a_hi * g_lo) / (g_hi - g_lo)
                    if not (a_m > a_lo and a_m < a_hi):
                        a_m = 0.5 * (a_lo + a_hi)
                    s_m = s + v1 * dt + 0.5 * a_m * dt * dt
                    g_m = v1 + a_m * dt - interp_tab(dk + max(sk - s_m, 0.0), brk, 1, 0)
                    if g_m > 0.0:
                        a_hi = a_m
                        g_hi = g_m
                        if side == 1:
                            g_lo *= 0.5
                        side = 1
                    else:
                        a_lo = a_m
                        g_lo = g_m
                        if side == -1:
                            g_hi *= 0.5
                        side = -1
                    if a_hi - a_lo < 1e-10:
                        break
                a_k = a_lo
            if sk > s and s + v1 * dt + 0.5 * a_k * dt * dt > sk:
                # the step passes the drop point: the speed there must not exceed v_k
                a_c = (vk * vk - v1 * v1) / (2.0 * (sk - s))
                if a_c < a_k:
                    a_k = a_c
            if a_k < a_allow:
                a_allow = a_k
                kmin = k
        k += 1
    return a_allow, kmin


@jit
def _write(out, n, kin, eng, pw, flags):
    """Write step row ``n``: ``kin = (t, dt, s1, s2, v1, v2, v_target, gradient, gear)``, ``eng = (w_e1, w_e2,
    T_fcmap, T_full, T_drag, T_out)``, ``pw = (P_wheel, P_air, P_roll, P_grad, P_inertia, P_brake, P_gbx,
    P_axle, P_ret, P_clutch, P_aux, P_eng_inertia, P_gbx_inertia, P_components)``, ``flags = (action,
    engine_on, P_aux_off, clutch_slip, traction_interruption, w_g2)``."""
    t, dt, s1, s2, v1, v2, vt, grad, gear = kin
    we1, we2, tfc, tfull, tdrag, tout = eng
    pwheel, pair, proll, pgrad, pinv, pbrake, pgbx, paxle, pret, pclutch, paux, pine, ping, pcomp = pw
    action, eng_on, aux_off, slip, ti, wg2 = flags
    out[n, C_T] = t
    out[n, C_DT] = dt
    out[n, C_S1] = s1
    out[n, C_S2] = s2
    out[n, C_V1] = v1
    out[n, C_V2] = v2
    out[n, C_A] = (v2 - v1) / dt
    out[n, C_VT] = vt
    out[n, C_GRAD] = grad
    out[n, C_GEAR] = gear
    out[n, C_WE1] = we1
    out[n, C_WE2] = we2
    out[n, C_TFC] = tfc
    out[n, C_TFULL] = tfull
    out[n, C_TDRAG] = tdrag
    out[n, C_TOUT] = tout
    out[n, C_PWHEEL] = pwheel
    out[n, C_PAIR] = pair
    out[n, C_PROLL] = proll
    out[n, C_PGRAD] = pgrad
    out[n, C_PINV] = pinv
    out[n, C_PBRAKE] = pbrake
    out[n, C_PGBX] = pgbx
    out[n, C_PAXLE] = paxle
    out[n, C_PRET] = pret
    out[n, C_PCLUTCH] = pclutch
    out[n, C_PAUX] = paux
    out[n, C_PINE] = pine
    out[n, C_PING] = ping
    out[n, C_PCOMP] = pcomp
    we = 0.5 * (we1 + we2)
    out[n, C_PFC] = tfc * we
    out[n, C_ACTION] = action
    out[n, C_FLAG_FL] = 1.0 if (eng_on > 0.5 and tfc > tfull + 1e-6 * (1.0 + abs(tfull))) else 0.0
    out[n, C_FLAG_DRAG] = 1.0 if (eng_on > 0.5 and tfc < tdrag - 1e-6 * (1.0 + abs(tdrag))) else 0.0
    out[n, C_ENG_ON] = eng_on
    out[n, C_AUX_OFF] = aux_off
    out[n, C_SLIP] = slip
    out[n, C_TI] = ti
    out[n, C_WG2] = wg2


@jit
def _record_engaged(out, n, kin, res, f_brake, action, slip):
    """Write step row ``n`` of an engaged step from ``kin = (t, dt, s1, s2, v1, v_target, gradient, gear)`` and
    the operating point ``res`` of :func:`eval_engaged`."""
    t, dt, s1, s2, v1, vt, grad, gear = kin
    v2 = res[0]
    ds = s2 - s1
    _write(out, n, (t, dt, s1, s2, v1, v2, vt, grad, gear), (res[5], res[6], res[1], res[2], res[3], res[4]),
           (res[18] * ds / dt, res[7] * ds / dt, res[8] * ds / dt, res[9] * ds / dt, res[10] * ds / dt,
            f_brake * ds / dt, res[12], res[11], res[13], res[14], res[15], res[16], res[17], res[21]),
           (action, 1.0, 0.0, slip, 0.0, res[19]))
    return v2


@jit
def components_update(pt, out, n):
    """After step row ``n`` is written: the components' new state and modal outputs, at the operating point of
    the row (the one their power was evaluated at in the powertrain evaluation of the step), plus the step's
    engine torque for the fuel map (``OP_T_ENG``, for state updates only)."""
    cpar = pt[PT_CPAR]
    if cpar.shape[0] == 0:
        return
    row = out[n]
    w_e = 0.5 * (row[C_WE1] + row[C_WE2])
    op = (row[C_DT], 0.5 * (row[C_V1] + row[C_V2]), row[C_A], w_e, row[C_TOUT],
          row[C_ENG_ON], 1.0 if row[C_GEAR] > 0.5 else 0.0, row[C_TFC],
          row[C_TDRAG] - row[C_TOUT] - row[C_PAUX] / w_e - row[C_PINE] / w_e, row[C_PBRAKE], 0.0)
    components_advance(cpar, pt[PT_CTAB], pt[PT_CST], pt[PT_WHR], op, row)


@jit
def _neutral_step(a, v1, dt, sinb, cosb, w_e1, w_e2, p_prev, pt):
    """Vehicle rolling with the drivetrain open; engine turns from ``w_e1`` to ``w_e2`` on its own.

    Returns end speed, forces, brake force, engine torque for the map, drag/full torque, clutch
    (synchroniser) loss, aux and engine-inertia powers, components' crank power.
    """
    par = pt[PT_TAB]
    v2, f_air, f_roll, f_grad, f_inert = road_forces(a, v1, dt, sinb, cosb, par)
    f_brake = -(f_air + f_roll + f_grad + f_inert)
    if f_brake < 1e-9 * par[P_MASS]:
        f_brake = 0.0  # free rolling (round-off of the quadratic root)
    w_e = 0.5 * (w_e1 + w_e2)
    p_aux = tab_interp(w_e, par, T_AUX, 0, 1)
    p_comp = 0.0
    p_aux_all = p_aux
    if pt[PT_CPAR].shape[0] > 0:
        op = (dt, 0.5 * (v1 + v2), (v2 - v1) / dt, w_e, 0.0, 1.0, 0.0, math.nan, 0.0, 0.0, 0.0)
        p_comp = components_power(pt[PT_CPAR], pt[PT_CTAB], pt[PT_CST], pt[PT_WHR], op)
        p_aux_all = p_aux + p_comp
    t_ine = par[P_I_ENG] * (w_e2 - w_e1) / dt
    t_fc = p_aux_all / w_e + t_ine
    t_drag = tab_interp(w_e, par, T_FL, 0, 2)
    t_st = tab_interp(w_e, par, T_FL, 0, 1)
    pt1 = tab_interp(w_e, par, T_FL, 0, 3)
    t_full = pt1_step_full_load_power(t_st * w_e, p_prev, pt1, dt, idle_full_load_power(par))[0] / w_e
    p_clutch = 0.0
    if t_fc < t_drag:
        p_clutch = (t_drag - t_fc) * w_e
        t_fc = t_drag
    return v2, f_air, f_roll, f_grad, f_inert, f_brake, t_fc, t_full, t_drag, p_clutch, p_aux, t_ine * w_e, p_comp


@jit
def free_roll_acceleration(v1, dt, sinb, cosb, pt):
    """Acceleration with the drivetrain open and no brake: root of
    ``m_eff a + F_roll + F_grad + 1/2 rho CdA (v1^2 + (v1 + a dt)^2)/2 = 0`` (CdA at the step's mean speed)."""
    par = pt[PT_TAB]
    f0 = par[P_RRC] * par[P_MASS] * par[P_G] * cosb + par[P_MASS] * par[P_G] * sinb
    m = par[P_MEFF]
    a = -f0 / m
    for _ in range(3):
        v2 = v1 + a * dt
        if v2 < 0.0:
            v2 = 0.0
        c = 0.5 * par[P_RHO] * tab_interp(0.5 * (v1 + v2), par, T_CDA, 0, 1)
        qa = 0.5 * c * dt * dt
        qb = m + c * v1 * dt
        qc = f0 + c * v1 * v1
        disc = qb * qb - 4.0 * qa * qc
        if qa > 0.0 and disc >= 0.0:
            a = (-qb + math.sqrt(disc)) / (2.0 * qa)
        else:
            a = -qc / qb
    return a


@jit
def static_fcmap_torque(a, v, g, sinb, cosb, pt):
    """Engine torque for the map and stationary full-load torque at speed ``v`` and acceleration ``a`` in ``g``."""
    res = eval_engaged(a, v, 1e-3, g, sinb, cosb, 0.0, BIG, pt, 0.0)
    return res[1], res[2], 0.5 * (res[5] + res[6])


@jit
def start_gear(sinb, cosb, pt, sh):
    """Drive-off gear (manual *Gearbox Editor: Start Gear*): a fictional load case at the reference speed
    ``StartSpeed`` and reference acceleration ``StartAcc`` on the actual gradient, with the transmission
    losses and the auxiliary power; the highest gear whose engine speed at the start speed is at least idle
    and which provides the start torque reserve ``StartTqReserve`` there.

    The launch itself runs with the clutch slipping and the engine at idle speed until the gear's speed
    reaches idle, so the start torque reserve must also hold there: at standstill, with the full-load torque
    at idle speed (on the flat this never binds for a heavy truck; on a steep grade it selects the gear that
    can pull away instead of one that creeps and must downshift during the traction interruption).  The
    downshift line plays no part (a start gear left of it at the start speed, e.g. gear 2 of the VECTO 3.0.1
    12 t truck at 676 rpm, is what VECTO 3.0.1 launches in).
    """
    par = pt[PT_TAB]
    ng = int(par[P_NGEAR])
    vs = par[P_START_SPEED]
    for g in range(ng, 0, -1):
        w = vs / par[P_RDYN] * par[P_AXLE] * gear_ratio(par, g)
        if w < par[P_IDLE]:
            continue
        t_fc, t_full, w_e = static_fcmap_torque(par[P_START_ACC], vs, g, sinb, cosb, pt)
        if t_fc > (1.0 - par[P_START_RESERVE]) * t_full:
            continue
        t_fc0, t_full0, w_e0 = static_fcmap_torque(par[P_START_ACC], 0.0, g, sinb, cosb, pt)
        if t_fc0 > (1.0 - par[P_START_RESERVE]) * t_full0:
            continue
        return g
    return 1


@jit
def launch_gear(g_rule, g_drive, launched):
    """Launch gear of VECTO 3.0.1 (``shift.start_gear_model: vecto-3.0.1``), read from its modal results.

    The first launch of a cycle takes the start-gear rule's gear ``g_rule``.  A later launch takes the last
    drive gear ``g_drive`` engaged before the vehicle came to rest when that gear is not above ``g_rule``,
    otherwise gear 1: in VECTO 3.0.1's UrbanDelivery and RegionalDelivery traces of its 12 t truck (rule gear
    2) every launch after a stop reached in gear 2 is in gear 2, every launch after a stop reached from gear
    3, 4 or 5 (clutch open for the last metres) or in gear 1 is in gear 1 (31 of 31 launches).  The manual
    (*Gearbox: Start Gear*) describes the rule only, which current VECTO applies at every launch.
    """
    if not launched:
        return g_rule
    if 0 < g_drive <= g_rule:
        return g_drive
    return 1


@jit
def holds_after_interruption(gc, v1, dt, sinb, cosb, pt, sh):
    """Whether gear ``gc`` can carry on after the traction interruption of an upshift into it.

    During the interruption the vehicle rolls freely (``free_roll_acceleration``); on a steep climb it loses
    several km/h per second.  At the speed expected at the end of the interruption, holding that speed in
    ``gc`` must put the engine at or above idle (no clutch slip in a drive gear), not left of the downshift
    line of ``gc`` (no immediate downshift back) and within its stationary full load; otherwise the shift
    ends in a downshift during which the vehicle loses more speed, and on a steep grade in a stall.
    """
    par = pt[PT_TAB]
    pd = sh[SH_PD]
    pdn = sh[SH_PDN]
    ti = par[P_TI]
    if ti <= 0.0:
        return True
    v_post = v1 + free_roll_acceleration(v1, dt, sinb, cosb, pt) * ti
    if v_post <= 0.0:
        return False
    w_post = v_post / par[P_RDYN] * par[P_AXLE] * gear_ratio(par, gc)
    if w_post < par[P_IDLE]:
        return False
    t_fc, t_full, w_e = static_fcmap_torque(0.0, v_post, gc, sinb, cosb, pt)
    return t_fc <= t_full and w_post >= polygon_speed(pd[gc - 1], pdn[gc - 1], t_fc)


@jit
def gear_for_speed(v, sinb, cosb, pt, sh):
    """Gear to engage while rolling (after eco-roll or a disengaged phase): the highest gear whose operating
    point at constant speed lies inside its shift polygon."""
    par = pt[PT_TAB]
    pd = sh[SH_PD]
    pdn = sh[SH_PDN]
    pu = sh[SH_PU]
    pun = sh[SH_PUN]
    ng = int(par[P_NGEAR])
    for g in range(ng, 0, -1):
        w = v / par[P_RDYN] * par[P_AXLE] * gear_ratio(par, g)
        if w < par[P_IDLE] or w > par[P_WUP_MAX]:
            continue
        t_fc, t_full, w_e = static_fcmap_torque(0.0, v, g, sinb, cosb, pt)
        if w >= polygon_speed(pd[g - 1], pdn[g - 1], t_fc) and w <= polygon_speed(pu[g - 1], pun[g - 1], t_fc):
            return g
    return 1


@jit
def choose_upshift(g, forced, early, mot, p_prev, w_g2, pt, sh):
    """Target gear of an upshift from ``g`` (0 = none).

    Candidates from the highest allowed gear (skip gears) down to ``g+1``: engine speed in the candidate
    at least idle and not left of its downshift line, required torque within the torque reserve, and - while
    the driver accelerates - the acceleration possible in the candidate above
    ``min(upshift_min_acceleration, a_driver)`` (GearShift.md, GearShift_AMT.md).  A regular (polygon) or
    forced upshift falls back to ``g+1`` when no candidate keeps the reserve.  ``mot = (a, a_des, v1, dt, sinb,
    cosb)``: the step's acceleration, the driver's desired one, start speed, length and road angle.
    """
    a, a_des, v1, dt, sinb, cosb = mot
    par = pt[PT_TAB]
    pd = sh[SH_PD]
    pdn = sh[SH_PDN]
    ng = int(par[P_NGEAR])
    top = ng if par[P_SKIP] > 0.5 else min(g + 1, ng)
    for gc in range(top, g, -1):
        w_c = w_g2 * gear_ratio(par, gc) / gear_ratio(par, g)
        if w_c < par[P_IDLE]:
            continue
        res = eval_engaged(a, v1, dt, gc, sinb, cosb, 0.0, BIG, pt, 0.0)
        t_fc = res[1]
        if t_fc > (1.0 - par[P_RESERVE]) * res[2]:
            continue
        if w_c < polygon_speed(pd[gc - 1], pdn[gc - 1], t_fc):
            continue
        if a_des > 0.0 and not forced:
            a_thr = par[P_UP_MIN_ACC] if par[P_UP_MIN_ACC] < a_des else a_des
            a_next = solve_acceleration(0, (-5.0, NOT_EVALUATED), (5.0, NOT_EVALUATED), (v1, dt, gc, sinb, cosb),
                                        BIG, pt)[0]
            if a_next < a_thr:
                continue
        if not holds_after_interruption(gc, v1, dt, sinb, cosb, pt, sh):
            continue
        return gc
    if early:
        return 0
    gc = g + 1
    if gc > ng:
        return 0
    if not holds_after_interruption(gc, v1, dt, sinb, cosb, pt, sh):
        return 0  # stay in g (at its full-load/governor limit) rather than stall after the interruption
    if forced:
        return gc
    if a_des > 0.0:
        a_thr = par[P_UP_MIN_ACC] if par[P_UP_MIN_ACC] < a_des else a_des
        a_next = solve_acceleration(0, (-5.0, NOT_EVALUATED), (5.0, NOT_EVALUATED), (v1, dt, gc, sinb, cosb), BIG,
                                    pt)[0]
        if a_next < a_thr:
            return 0
    return gc


@jit
def choose_downshift(g, forced, a, v1, dt, sinb, cosb, w_g2, pt, sh):
    """Target gear of a downshift from ``g``: the highest lower gear whose operating point is not left of its
    downshift line and whose engine speed stays below the forced-upshift speed (skip gears); ``g-1`` otherwise.
    A forced downshift (engine below idle) takes the highest gear that carries on after the traction
    interruption (:func:`holds_after_interruption`: at the speed left after rolling freely through it, engine
    at or above idle, within the full load at constant speed, not left of the downshift line) - on a steep
    climb the vehicle loses several km/h during the interruption, and a gear chosen at the speed before it
    would fall below idle again after it, one forced downshift after the other - or else the highest gear with
    engine speed >= idle after the interruption."""
    par = pt[PT_TAB]
    pd = sh[SH_PD]
    pdn = sh[SH_PDN]
    bottom = 1 if par[P_SKIP] > 0.5 else max(g - 1, 1)
    ratio_post = 1.0
    if forced and par[P_TI] > 0.0:
        v_end = w_g2 * par[P_RDYN] / (par[P_AXLE] * gear_ratio(par, g))
        v_post = v_end + free_roll_acceleration(v_end, dt, sinb, cosb, pt) * par[P_TI]
        ratio_post = v_post / v_end if v_end > 0.0 and v_post > 0.0 else 0.0
        for gc in range(g - 1, bottom - 1, -1):
            if w_g2 * gear_ratio(par, gc) / gear_ratio(par, g) > par[P_WUP_MAX]:
                break
            if holds_after_interruption(gc, v_end, dt, sinb, cosb, pt, sh):
                return gc
    for gc in range(g - 1, bottom - 1, -1):
        w_c = w_g2 * gear_ratio(par, gc) / gear_ratio(par, g)
        if w_c > par[P_WUP_MAX]:
            break
        if forced:
            if w_c * ratio_post >= par[P_IDLE]:
                return gc
            continue
        res = eval_engaged(a, v1, dt, gc, sinb, cosb, 0.0, BIG, pt, 0.0)
        if w_c >= polygon_speed(pd[gc - 1], pdn[gc - 1], res[1]):
            return gc
    if forced:
        return bottom
    return g - 1


@jit
def engaged_step(dt, g, pos, lac_k, dptr, p_prev, pt, road, a_allow_given):
    """Driver decision and powertrain operating point of one step of length ``dt`` in gear ``g``.

    Order (seed §3.3.1-3.3.2, Driver_AccLimit.md, Driver_LAC.md, ADAS_EcoRoll.md): desired acceleration
    towards the (look-ahead capped) target within the acceleration table; braking trajectories ahead cap
    it; look-ahead coasting runs the engine on its motoring curve; if the engine cannot deliver the torque
    (PT1-limited full load or gearbox limit) the acceleration is reduced until it can; if it cannot absorb
    the negative torque the vehicle overspeeds (engine motoring), declutches (eco-roll) or brakes.

    ``pos = (s, v1, vt_seg, sinb, cosb)``: position, start speed, target speed and road angle of the step.
    Returns ``(a, res, f_brake, action, flag, a_des)``; ``flag = 1`` asks the loop to enter eco-roll.
    """
    s, v1, vt_seg, sinb, cosb = pos
    par = pt[PT_TAB]
    drops = road[RD_DROPS]
    acc = road[RD_ACC]
    brk = road[RD_BRK]
    acc_max = interp_tab(v1, acc, 0, 1)
    acc_max = interp_tab(v1 + 0.5 * acc_max * dt, acc, 0, 1)
    dec_max = interp_tab(v1, acc, 0, 2)
    v_mid = v1 + 0.5 * dec_max * dt
    dec_max = interp_tab(v_mid if v_mid > 0.0 else 0.0, acc, 0, 2)
    vt = vt_seg
    if lac_k >= 0 and drops[lac_k, 1] < vt:
        vt = drops[lac_k, 1]
    a_des = (vt - v1) / dt
    if v1 < vt:
        if a_des > acc_max:
            a_des = acc_max
    elif a_des < dec_max:
        a_des = dec_max
    if a_allow_given > -BIG:
        a_allow = a_allow_given  # computed by the caller for this dt
    else:
        a_allow, k_lim = braking_limit(s, v1, dt, acc_max, drops, dptr, brk)
    a_cmd = a_des if a_des < a_allow else a_allow
    braking_required = a_allow < a_des
    if v1 + a_cmd * dt < 0.0:
        a_cmd = -v1 / dt
    f_brake = 0.0
    flag = 0
    a = a_cmd
    action = A_CRUISE
    res = eval_engaged(a, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, 0.0)
    coasting = lac_k >= 0 and v1 > drops[lac_k, 1] + 1e-9
    if coasting:
        a_mot = solve_acceleration(1, (-10.0, NOT_EVALUATED), (10.0, NOT_EVALUATED), (v1, dt, g, sinb, cosb),
                                   p_prev, pt)[0]
        over = 0.0
        if par[P_OS_MODE] == 1.0 and v1 >= par[P_OS_MIN_V]:
            over = par[P_OS_OVER]
        a_os = (vt_seg + over - v1) / dt
        if a_mot > a_allow:
            a = a_allow
            action = A_BRAKE
        elif a_mot > a_os and a_mot > 0.0:
            a = a_os if a_os > 0.0 else 0.0
            action = A_BRAKE
        else:
            a = a_mot
            action = A_COAST
            d_k = drops[lac_k, 0] - s
            if d_k > 0.0:
                # coasting ends at the lower target's point: where the engine's drag would slow the vehicle
                # more than reaching v_k there needs (a climb; a stop ahead would halt it on the road), the
                # driver decelerates at that rate with the engine driving (VECTO 3.0.1's fixed-deceleration
                # look-ahead runs at LAC.Dec with positive engine torque on the climbs of UrbanDelivery)
                a_need = -(v1 * v1 - drops[lac_k, 1] * drops[lac_k, 1]) / (2.0 * d_k)
                if a < a_need and a_need < 0.0:
                    a = a_need
                    action = A_DECELERATE
                    if par[P_LAC_MODEL] > 0.5 and a_need > par[P_LAC_DEC]:
                        # below the fixed-deceleration curve into the lower target (the vehicle lost more
                        # speed, e.g. rolling freely on a climb during a gear shift): the driver drives
                        # back onto the curve instead of creeping towards the point at a_need
                        a_c = fixed_deceleration_curve_acceleration(v1, dt, d_k, drops[lac_k, 1],
                                                                    par[P_LAC_DEC])
                        if a_c > acc_max:
                            a_c = acc_max
                        if a_c > a_allow:
                            a_c = a_allow
                        if a_c > a:
                            a = a_c
                            action = A_ACCELERATE if a_c > 1e-3 else A_DECELERATE
        if v1 + a * dt < drops[lac_k, 1] and a < a_des:
            coasting = False  # coasting would fall below the lower target: drive at the lower target instead
        else:
            if v1 + a * dt < 0.0:
                a = -v1 / dt
            res = eval_engaged(a, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, 0.0)
            if res[1] > res[2] or res[4] > gear_torque_limit(par, g):
                a, res = solve_acceleration(0, (-v1 / dt, NOT_EVALUATED), (a, res), (v1, dt, g, sinb, cosb), p_prev,
                                            pt)
                action = A_FULL_LOAD
            elif res[1] < res[3]:
                f_brake, res = solve_brake_force(a, (v1, dt, g, sinb, cosb), res, p_prev, pt)
    if not coasting:
        if a != a_cmd or f_brake != 0.0:
            a = a_cmd
            f_brake = 0.0
            res = eval_engaged(a, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, 0.0)
        # eco-roll activates whenever the wheel power at constant speed is negative, i.e. the vehicle would roll
        # without losing speed (seed §4.10.3: P_wheel < 0; ADAS_EcoRoll.md: a_veh,est from F_grad + F_roll +
        # F_aero), not only when the engine's motoring torque is insufficient; the driver must be at least at
        # target - underspeed (the exit condition), so that eco-roll does not chatter while accelerating
        if (par[P_OS_MODE] == 2.0 and (not braking_required) and v1 >= par[P_OS_MIN_V] and vt_seg > 0.0
                and v1 >= vt_seg - par[P_OS_UNDER]):
            _v2c, fa0, fr0, fg0, _fi0 = road_forces(0.0, v1, dt, sinb, cosb, par)
            if fa0 + fr0 + fg0 < 0.0:
                return a, res, 0.0, A_ECOROLL, 1, a_des
        if res[1] > res[2] or res[4] > gear_torque_limit(par, g):
            a, res = solve_acceleration(0, (-v1 / dt, NOT_EVALUATED), (a, res), (v1, dt, g, sinb, cosb), p_prev, pt)
            action = A_FULL_LOAD
        elif res[1] >= res[3]:
            if braking_required:
                action = A_DECELERATE
            elif a > 1e-3:
                action = A_ACCELERATE
            elif a < -1e-3:
                action = A_DECELERATE
            else:
                action = A_CRUISE
        else:
            a_eval = a  # res is the operating point at this acceleration
            mode = par[P_OS_MODE]
            if (not braking_required) and mode == 2.0 and v1 >= par[P_OS_MIN_V] and vt_seg > 0.0:
                return a, res, 0.0, A_ECOROLL, 1, a_des
            if (not braking_required) and mode == 1.0 and v1 >= par[P_OS_MIN_V] and vt_seg > 0.0:
                a_mot = solve_acceleration(1, (a, res), (10.0, NOT_EVALUATED), (v1, dt, g, sinb, cosb), p_prev,
                                           pt)[0]
                a_lim = (vt_seg + par[P_OS_OVER] - v1) / dt
                if a_mot <= a_lim:
                    a = a_mot
                    action = A_OVERSPEED
                else:
                    if a_lim > a:
                        a = a_lim
                    action = A_BRAKE
            else:
                action = A_BRAKE
            if a != a_eval:
                res = eval_engaged(a, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, 0.0)
            if res[1] < res[3]:
                f_brake, res = solve_brake_force(a, (v1, dt, g, sinb, cosb), res, p_prev, pt)
    return a, res, f_brake, action, flag, a_des


@jit
def shift_decision(g, t_end, mot, p_prev, res, timers, pt, sh):
    """Target gear at the end of a step (0 = stay), MT/AMT rules of GearShift_AMT.md / GearShift_MT.md.

    Forced upshift above ``min(n95h, gearbox limit)``, forced downshift below idle; otherwise, with the time
    since the last shift >= the minimum shift time and the up-after-down / down-after-up delays elapsed:
    upshift when the operating point lies right of the upshift line (vehicle not decelerating), AMT early
    upshift when a higher gear keeps the torque reserve, downshift when left of the downshift line.
    ``mot = (a, a_des, v1, dt, sinb, cosb)`` as in :func:`choose_upshift`; ``timers = (t_last_shift,
    t_last_up, t_last_down)``.
    """
    a, a_des, v1, dt, sinb, cosb = mot
    t_last_shift, t_last_up, t_last_down = timers
    par = pt[PT_TAB]
    pd = sh[SH_PD]
    pdn = sh[SH_PDN]
    pu = sh[SH_PU]
    pun = sh[SH_PUN]
    ng = int(par[P_NGEAR])
    idle = par[P_IDLE]
    w_g2 = res[19]
    t_fc = res[1]
    if w_g2 > par[P_WUP_MAX] and g < ng:
        return choose_upshift(g, True, False, mot, p_prev, w_g2, pt, sh)
    if w_g2 < idle and g > 1:
        return choose_downshift(g, True, a, v1, dt, sinb, cosb, w_g2, pt, sh)
    since = t_end - t_last_shift
    up_ok = since >= par[P_MIN_SHIFT] - 1e-9 and t_end - t_last_down >= par[P_UP_AFTER_DOWN] - 1e-9
    down_ok = since >= par[P_MIN_SHIFT] - 1e-9 and t_end - t_last_up >= par[P_DOWN_AFTER_UP] - 1e-9
    target = 0
    if up_ok and g < ng and a >= -1e-6:
        if w_g2 > polygon_speed(pu[g - 1], pun[g - 1], t_fc):
            target = choose_upshift(g, False, False, mot, p_prev, w_g2, pt, sh)
        elif par[P_EARLY] > 0.5:
            target = choose_upshift(g, False, True, mot, p_prev, w_g2, pt, sh)
    if target == 0 and down_ok and g > 1 and w_g2 < polygon_speed(pd[g - 1], pdn[g - 1], t_fc):
        target = choose_downshift(g, False, a, v1, dt, sinb, cosb, w_g2, pt, sh)
    return target


@jit
def lac_preview(v1, par):
    """Distance ahead [m] within which look-ahead coasting looks for a lower target at speed ``v1`` [m/s]: the
    preview ``LAC_FACTOR v[km/h]`` of the decision-factor model, or the fixed-deceleration model's coasting
    distance ``v1^2 / (2 |a_lookahead|)`` (see :func:`lac_start`)."""
    if par[P_LAC_MODEL] > 0.5:
        a_la = -par[P_LAC_DEC] if par[P_LAC_DEC] < 0.0 else 1e-9
        return v1 * v1 / (2.0 * a_la)
    return par[P_LAC_FACTOR] * v1 * 3.6


@jit
def lower_target_ahead(s, v1, preview, drops, dptr):
    """Whether a target-speed drop below ``v1`` lies ahead of ``s`` within ``preview`` (from drop ``dptr`` on).

    Those are the only drops :func:`lac_start` examines: without one it returns -1, so the loop asks this
    cheap question first (most cruising steps have no lower target in view).
    """
    k = dptr
    nd = drops.shape[0]
    while k < nd and drops[k, 0] - s <= preview:
        if drops[k, 1] < v1 - 1e-6 and drops[k, 0] > s:
            return True
        k += 1
    return False


@jit
def lac_start(s, v1, seg, sinb, cosb, gear, ti_rem, dptr, pt, road):
    """Index of the target-speed drop for which look-ahead coasting starts at position ``s`` [m] driving at
    ``v1`` [m/s] in ``gear`` (-1 if none).  ``seg`` is the cycle row holding ``s``, ``sinb``/``cosb`` the road
    angle there.

    Decision-factor model (current VECTO, ``Driver_LAC.md``): within the preview distance ``10 v[km/h]`` the
    first lower target whose mean deceleration force ``(m_eff (v1^2 - v_k^2)/2 + m g (h - h_k)) / d_k`` exceeds
    ``DF`` times the coasting resistance (rolling, air at the mean speed, engine motoring and auxiliaries);
    ``DF = offset - scaling DF_vel(v_k) DF_vdrop(v1 - v_k)``.  Fixed-deceleration model (older VECTO,
    ``LAC.Dec``): coasting starts where decelerating at ``|a_lookahead|`` from ``v1`` would just reach the lower
    target, ``d_k <= (v1^2 - v_k^2) / (2 |a_lookahead|)``.
    """
    par = pt[PT_TAB]
    cyc = road[RD_CYC]
    drops = road[RD_DROPS]
    dfv = road[RD_DFV]
    dfd = road[RD_DFD]
    nseg = cyc.shape[0]
    ndrop = drops.shape[0]
    idle = par[P_IDLE]
    fixed_dec = par[P_LAC_MODEL] > 0.5
    a_la = -par[P_LAC_DEC] if par[P_LAC_DEC] < 0.0 else 1e-9
    preview = lac_preview(v1, par)
    h_now = cyc[seg, 4] + (s - cyc[seg, 0]) * sinb
    ig = gear_ratio(par, gear)
    w_now = v1 / par[P_RDYN] * par[P_AXLE] * ig
    if w_now < idle:
        w_now = idle
    t_eng = -tab_interp(w_now, par, T_FL, 0, 2) + tab_interp(w_now, par, T_AUX, 0, 1) / w_now
    if ti_rem > 0.0:
        t_eng = 0.0
    f_eng = t_eng * ig * par[P_AXLE] / par[P_RDYN]
    k = dptr
    while k < ndrop and drops[k, 0] - s <= preview:
        vk = drops[k, 1]
        if fixed_dec and vk < v1 - 1e-6 and drops[k, 0] > s:
            if drops[k, 0] - s <= (v1 * v1 - vk * vk) / (2.0 * a_la):
                return k
        elif vk < v1 - 1e-6 and drops[k, 0] > s:
            dk = drops[k, 0] - s
            sk_seg = last_row_at(cyc, seg, drops[k, 0])
            h_k = cyc[sk_seg, 4] + (drops[k, 0] - cyc[sk_seg, 0]) * cyc[sk_seg, 2]
            f_dec = (0.5 * par[P_MEFF] * (v1 * v1 - vk * vk) + par[P_MASS] * par[P_G] * (h_now - h_k)) / dk
            vm = 0.5 * (v1 + vk)
            f_coast = (par[P_RRC] * par[P_MASS] * par[P_G] * cosb
                       + 0.5 * par[P_RHO] * tab_interp(vm, par, T_CDA, 0, 1) * vm * vm + f_eng)
            df = (par[P_LAC_OFFSET] - par[P_LAC_SCALING] * interp_tab(vk * 3.6, dfv, 0, 1)
                  * interp_tab((v1 - vk) * 3.6, dfd, 0, 1))
            if df * f_coast < f_dec:
                return k
        k += 1
    return -1


@jit
def last_row_at(cyc, seg, x):
    """Last cycle row at or before distance ``x`` from row ``seg`` on (``cyc[seg, 0] <= x``; rows strictly
    increasing in distance): binary search, the cycles have a row per metre."""
    nseg = cyc.shape[0]
    if seg + 1 >= nseg or cyc[seg + 1, 0] > x:
        return seg
    lo = seg + 1
    hi = nseg
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if cyc[mid, 0] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@jit
def segment_average(cyc, seg, s, ds):
    """Mean ``sin(alpha)`` and ``cos(alpha)`` of the road between ``s`` and ``s + ds`` (piecewise-constant
    gradient per cycle row)."""
    nseg = cyc.shape[0]
    if ds <= 1e-9:
        return cyc[seg, 2], cyc[seg, 3]
    s_end = s + ds
    k = seg
    pos = s
    acc_s = 0.0
    acc_c = 0.0
    while pos < s_end - 1e-12:
        nxt = cyc[k + 1, 0] if k + 1 < nseg else s_end
        if nxt > s_end or k + 1 >= nseg:
            nxt = s_end
        acc_s += cyc[k, 2] * (nxt - pos)
        acc_c += cyc[k, 3] * (nxt - pos)
        pos = nxt
        if k + 1 < nseg and pos >= cyc[k + 1, 0] - 1e-12:
            k += 1
    return acc_s / ds, acc_c / ds


@jit
def run_kernel(pt, sh, road, out):
    """Simulate the whole cycle; fills ``out`` row by row.

    ``pt``, ``sh``, ``road``: the powertrain, shift-polygon and cycle/driver groups of arrays (``PT_*``,
    ``SH_*``, ``RD_*`` indices); ``out``: the step rows (``C_*`` columns).

    Returns
    -------
    n_rows, status, status_distance_m
    """
    par = pt[PT_TAB]
    cyc = road[RD_CYC]
    stops = road[RD_STOPS]
    drops = road[RD_DROPS]
    acc = road[RD_ACC]
    brk = road[RD_BRK]
    dt0 = par[P_DT]
    cap = out.shape[0]
    nseg = cyc.shape[0]
    nstop = stops.shape[0]
    ndrop = drops.shape[0]
    s_end = par[P_S_END]
    idle = par[P_IDLE]
    ti_dur = par[P_TI]
    par[P_PIDLE] = tab_interp(par[P_IDLE], par, T_FL, 0, 1) * par[P_IDLE]

    t = 0.0
    s = 0.0
    v = 0.0
    gear = 0
    ti_rem = 0.0
    next_gear = 0
    t_last_shift = -BIG
    t_last_up = -BIG
    t_last_down = -BIG
    p_prev = 0.0
    w_eng = idle
    seg = 0
    sptr = 0
    dptr = 0
    stop_rem = -1.0
    stop_elapsed = 0.0
    stop_total = 0.0
    lac_k = -1
    eco = False
    n = 0
    stall_count = 0
    a_last = 0.0
    t_clutch_open = -BIG
    g_drive = 0           # last drive gear engaged while moving (VECTO 3.0.1 launch gear)
    launched = False
    n_seen = 0
    spin = 0

    while True:
        if n >= cap:
            return n, S_CAPACITY, s
        if n == n_seen:
            spin += 1
            if spin > SPIN_LIMIT:
                return n, S_SPIN, s
        else:
            n_seen = n
            spin = 0
        while seg + 1 < nseg and cyc[seg + 1, 0] <= s + 1e-9:
            seg += 1
        while dptr < ndrop and drops[dptr, 0] <= s + 1e-9:
            dptr += 1
        if gear > 0 and v > 0.0:
            g_drive = gear
        grad = cyc[seg, 5]
        vt_seg = cyc[seg, 1]
        # road angle averaged over the distance this step is expected to cover (segment boundaries inside a
        # step); keeps the grade work equal to m g dh
        ds_est = v * dt0 + 0.5 * a_last * dt0 * dt0
        sinb, cosb = segment_average(cyc, seg, s, ds_est)

        # ---------------- standstill ---------------------------------------------------------------------
        if v <= 1e-9:
            v = 0.0
            if sptr < nstop and abs(s - stops[sptr, 0]) < 1e-6:
                if stop_rem < 0.0:
                    stop_rem = stops[sptr, 1]
                    stop_total = stop_rem
                    stop_elapsed = 0.0
                if stop_rem > 1e-9:
                    dt = dt0 if dt0 < stop_rem else stop_rem
                    eng_off = (par[P_SS_ON] > 0.5 and stop_total >= par[P_SS_MIN_TIME]
                               and stop_elapsed >= par[P_SS_DELAY] - 1e-9)
                    # engine idles (or is off); ramp from the previous engine speed to idle
                    if eng_off:
                        p_aux_off = tab_interp(idle, par, T_AUX, 0, 1)
                        _write(out, n, (t, dt, s, s, 0.0, 0.0, 0.0, grad, 0), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                               (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                               (A_STOP, 0.0, p_aux_off, 0.0, 0.0, 0.0))
                        components_update(pt, out, n)
                        p_prev = 0.0
                        w_eng = idle
                    else:
                        w1 = w_eng
                        r = _neutral_step(0.0, 0.0, dt, sinb, cosb, w1, idle, p_prev, pt)
                        _write(out, n, (t, dt, s, s, 0.0, 0.0, 0.0, grad, 0), (w1, idle, r[6], r[7], r[8], 0.0),
                               (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, r[9], r[10], r[11], 0.0, r[12]),
                               (A_STOP, 1.0, 0.0, 0.0, 0.0, 0.0))
                        components_update(pt, out, n)
                        p_prev = r[6] * 0.5 * (w1 + idle)
                        w_eng = idle
                    n += 1
                    t += dt
                    stop_rem -= dt
                    stop_elapsed += dt
                    gear = 0
                    ti_rem = 0.0
                    continue
                sptr += 1
                stop_rem = -1.0
            if s >= s_end - 1e-6:
                break
            g_start = start_gear(sinb, cosb, pt, sh)
            if par[P_START_MODEL] > 0.5:
                g_start = launch_gear(g_start, g_drive, launched)
            if gear == 0 or ti_rem > 0.0 or gear > g_start:
                # (re)launch: also after the vehicle came to rest on the road in a drive gear
                gear = g_start
                launched = True
                ti_rem = 0.0
                eco = False
                # engaging the start gear counts as a gear change for the shift timers
                t_last_shift = t
                t_last_up = t
            w_eng = idle

        if s >= s_end - 1e-6:
            break

        # ---------------- targets and braking trajectory ---------------------------------------------------
        dt = dt0
        v1 = v
        # driver limits at the step's mid speed (second-order in dt)
        acc_max = interp_tab(v1, acc, 0, 1)
        acc_max = interp_tab(v1 + 0.5 * acc_max * dt, acc, 0, 1)
        dec_max = interp_tab(v1, acc, 0, 2)
        v_mid = v1 + 0.5 * dec_max * dt
        dec_max = interp_tab(v_mid if v_mid > 0.0 else 0.0, acc, 0, 2)
        if lac_k >= 0 and s >= drops[lac_k, 0] - 1e-6:
            lac_k = -1
        vt = vt_seg
        if lac_k >= 0 and drops[lac_k, 1] < vt:
            vt = drops[lac_k, 1]
        if v1 < vt:
            a_des = (vt - v1) / dt
            if a_des > acc_max:
                a_des = acc_max
        else:
            a_des = (vt - v1) / dt
            if a_des < dec_max:
                a_des = dec_max
        a_allow, k_lim = braking_limit(s, v1, dt, acc_max, drops, dptr, brk)

        # final approach to a stop: stop exactly at the stop point
        if k_lim >= 0 and drops[k_lim, 1] <= 0.0 and v1 > 0.0:
            d_rem = drops[k_lim, 0] - s
            if d_rem <= 0.5 * v1 * dt * (1.0 + 1e-9):
                tau = 2.0 * d_rem / v1 if d_rem > 0.0 else 1e-6
                if tau < 1e-6:
                    tau = 1e-6
                a_stop = -v1 / tau
                # the clutch is open for the last metres (engine idles)
                w1 = w_eng
                r = _neutral_step(a_stop, v1, tau, sinb, cosb, w1, idle, p_prev, pt)
                ds = drops[k_lim, 0] - s
                _write(out, n, (t, tau, s, drops[k_lim, 0], v1, 0.0, vt_seg, grad, 0),
                       (w1, idle, r[6], r[7], r[8], 0.0),
                       (0.0, r[1] * ds / tau, r[2] * ds / tau, r[3] * ds / tau, r[4] * ds / tau, r[5] * ds / tau,
                        0.0, 0.0, 0.0, r[9], r[10], r[11], 0.0, r[12]),
                       (A_BRAKE, 1.0, 0.0, 0.0, 0.0, 0.0))
                components_update(pt, out, n)
                p_prev = out[n, C_PFC]
                w_eng = idle
                gear = 0
                ti_rem = 0.0
                n += 1
                t += tau
                s = drops[k_lim, 0]
                v = 0.0
                lac_k = -1
                continue
        if (k_lim >= 0 and drops[k_lim, 1] > 0.0 and v1 > drops[k_lim, 1] and a_allow < a_des
                and s + v1 * dt + 0.5 * a_allow * dt * dt > drops[k_lim, 0]):
            # braking towards a lower target passes its point within the step: the step ends at the point
            # (reaching v_k there at constant deceleration) instead of decelerating below v_k for the rest of
            # the step and accelerating back (an undershoot that grows with the step length)
            d_rem = drops[k_lim, 0] - s
            tau = 2.0 * d_rem / (v1 + drops[k_lim, 1])
            if tau > 1e-6 and tau < dt:
                dt = tau
                a_allow, k_lim = braking_limit(s, v1, dt, acc_max, drops, dptr, brk)

        # ---------------- look-ahead coasting decision ------------------------------------------------------
        if par[P_LAC_ON] > 0.5 and lac_k < 0 and v1 >= par[P_LAC_MIN_V] and gear > 0 and not eco:
            preview = lac_preview(v1, par)
            lac_k = -1
            if lower_target_ahead(s, v1, preview, drops, dptr):
                lac_k = lac_start(s, v1, seg, sinb, cosb, gear, ti_rem, dptr, pt, road)
            if lac_k < 0 and ti_rem <= 0.0:
                # the coasting start point lies within this step (cruising at v1): the step ends there, so that
                # coasting starts at the point and not up to one step length after it
                s2 = s + v1 * dt
                if lower_target_ahead(s2, v1, preview, drops, dptr):
                    seg2 = seg
                    while seg2 + 1 < nseg and cyc[seg2 + 1, 0] <= s2:
                        seg2 += 1
                    if lac_start(s2, v1, seg2, cyc[seg2, 2], cyc[seg2, 3], gear, ti_rem, dptr, pt, road) >= 0:
                        lo = s
                        hi = s2
                        for _ in range(30):
                            mid = 0.5 * (lo + hi)
                            seg2 = seg
                            while seg2 + 1 < nseg and cyc[seg2 + 1, 0] <= mid:
                                seg2 += 1
                            if lac_start(mid, v1, seg2, cyc[seg2, 2], cyc[seg2, 3], gear, ti_rem, dptr, pt, road) >= 0:
                                hi = mid
                            else:
                                lo = mid
                        if hi - s > 1e-3 * v1 * dt:
                            dt = (hi - s) / v1
                            a_allow, k_lim = braking_limit(s, v1, dt, acc_max, drops, dptr, brk)

        # ---------------- traction interruption / neutral -------------------------------------------------
        if (gear == 0 and ti_rem <= 0.0 and not eco and v1 > 0.0 and a_des > 0.0 and a_allow > 0.0
                and t > t_clutch_open):
            # disengaged rolling at low speed (clutch opened while braking below the gear's idle speed): the
            # driver wants to accelerate from the start of this step, so the drivetrain engages now - the start
            # gear with the clutch slipping if its speed is still at most idle, otherwise the gear for the speed
            # after the traction interruption - instead of rolling for one more step (a delay of one step length)
            gc = start_gear(sinb, cosb, pt, sh)
            w_c = v1 / par[P_RDYN] * par[P_AXLE] * gear_ratio(par, gc)
            if w_c <= idle * 1.001:
                gear = gc
            else:
                next_gear = gear_for_speed(v1, sinb, cosb, pt, sh)
                ti_rem = ti_dur if ti_dur > 0.0 else 1e-3
        if ti_rem > 0.0 or gear == 0 or eco:
            in_ti = ti_rem > 0.0
            if in_ti and ti_rem < dt:
                dt = ti_rem
            a_free = free_roll_acceleration(v1, dt, sinb, cosb, pt)
            a = a_free
            action = A_SHIFT if in_ti else (A_ECOROLL if eco else A_ROLL)
            v_lim = vt_seg + par[P_OS_OVER] if par[P_OS_MODE] > 0.5 else vt_seg
            if v1 + a * dt > v_lim and a > (v_lim - v1) / dt and not in_ti:
                a = (v_lim - v1) / dt if (v_lim - v1) / dt > dec_max else dec_max
                action = A_BRAKE
            if a > a_allow:
                a = a_allow
                action = A_BRAKE
            if v1 + a * dt < 0.0:
                a = -v1 / dt
            v2 = v1 + a * dt
            if in_ti:
                w_target = v2 / par[P_RDYN] * par[P_AXLE] * gear_ratio(par, next_gear)
                if w_target < idle:
                    w_target = idle
                if ti_rem <= dt + 1e-12:
                    w2 = w_target
                else:
                    w2 = w_eng + (w_target - w_eng) * dt / ti_rem
            else:
                w2 = idle
            w1 = w_eng
            r = _neutral_step(a, v1, dt, sinb, cosb, w1, w2, p_prev, pt)
            ds = v1 * dt + 0.5 * a * dt * dt
            if s + ds > s_end:
                ds = s_end - s
            ti_flag = 1.0 if in_ti else 0.0
            _write(out, n, (t, dt, s, s + ds, v1, r[0], vt_seg, grad, 0), (w1, w2, r[6], r[7], r[8], 0.0),
                   (0.0, r[1] * ds / dt, r[2] * ds / dt, r[3] * ds / dt, r[4] * ds / dt, r[5] * ds / dt, 0.0, 0.0,
                    0.0, r[9], r[10], r[11], 0.0, r[12]),
                   (action, 1.0, 0.0, 0.0, ti_flag, 0.0))
            components_update(pt, out, n)
            p_prev = out[n, C_PFC]
            n += 1
            t += dt
            s += ds
            v = r[0]
            a_last = a
            w_eng = w2
            if in_ti:
                ti_rem -= dt
                if ti_rem <= 1e-12:
                    ti_rem = 0.0
                    gear = next_gear
            elif eco:
                if v < vt_seg - par[P_OS_UNDER] or v < par[P_OS_MIN_V]:
                    eco = False
                    gc = gear_for_speed(v, sinb, cosb, pt, sh)
                    next_gear = gc
                    ti_rem = ti_dur if ti_dur > 0.0 else 1e-3
            if v <= 1e-9 and not (sptr < nstop and abs(s - stops[sptr, 0]) < 1e-6):
                stall_count += 1
                if stall_count > 1000:
                    return n, S_NO_PROGRESS, s
            continue

        # ---------------- engaged gear: driver decision ---------------------------------------------------
        g = gear
        a, res, f_brake, action, flag, a_des = engaged_step(dt, g, (s, v1, vt_seg, sinb, cosb), lac_k, dptr,
                                                            p_prev, pt, road, a_allow)
        if flag == 1:
            eco = True
            gear = 0
            continue
        if v1 > 1e-9 and a <= -v1 / dt + 1e-9 and res[1] > res[2]:
            # a climb stops the vehicle within the step although the engine runs at its full load: the step ends
            # when the vehicle comes to rest (bisection on the step length; stopping in ``lo`` is feasible)
            lo = 1e-6 * dt
            hi = dt
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                r_m = eval_engaged(-v1 / mid, v1, mid, g, sinb, cosb, 0.0, p_prev, pt, 0.0)
                if r_m[1] > r_m[2]:
                    hi = mid
                else:
                    lo = mid
            dt = lo
            a = -v1 / dt
            res = eval_engaged(a, v1, dt, g, sinb, cosb, 0.0, p_prev, pt, 0.0)
        if v1 <= 1e-9 and a <= 1e-12 and res[1] > res[2]:
            # standing start on a grade while the full load builds up (PT1): the brake holds the vehicle (hill
            # holder, brake force < 0 = uphill, no work at standstill) and the engine delivers its transient
            # full load instead of a torque above it; regula falsi on the holding force
            b_lo = 0.0
            e_lo = res[1] - res[2]
            b_hi = -(res[8] + res[9])
            r_hi = eval_engaged(a, v1, dt, g, sinb, cosb, b_hi, p_prev, pt, 0.0)
            e_hi = r_hi[1] - r_hi[2]
            if e_hi <= 0.0:
                for _ in range(40):
                    b_m = b_lo - e_lo * (b_hi - b_lo) / (e_hi - e_lo)
                    r_m = eval_engaged(a, v1, dt, g, sinb, cosb, b_m, p_prev, pt, 0.0)
                    e_m = r_m[1] - r_m[2]
                    if e_m > 0.0:
                        b_lo = b_m
                        e_lo = e_m
                    else:
                        b_hi = b_m
                        e_hi = e_m
                        r_hi = r_m
                    if abs(e_m) < 1e-9:
                        break
                res = r_hi
                f_brake = b_hi
        # clutch: below idle the clutch slips while driving, opens otherwise
        w_g1 = v1 / par[P_RDYN] * par[P_AXLE] * gear_ratio(par, g)
        slip = 1.0 if (w_g1 < idle - 1e-9 or res[19] < idle - 1e-9) else 0.0
        if slip > 0.5 and res[4] <= 0.0:
            gear = 0
            ti_rem = 0.0
            t_clutch_open = t  # the open drivetrain rolls this step (no re-engagement before it)
            continue

        last = False
        ds = v1 * dt + 0.5 * a * dt * dt
        if s + ds >= s_end - 1e-9 and ds > 0.0:
            # last step: end exactly at the cycle end
            ds_rem = s_end - s
            if abs(a) > 1e-12:
                disc = v1 * v1 + 2.0 * a * ds_rem
                if disc < 0.0:
                    disc = 0.0
                tau = (-v1 + math.sqrt(disc)) / a
            else:
                tau = ds_rem / v1
            if tau <= 1e-9:
                tau = 1e-9
            dt = tau
            res = eval_engaged(a, v1, dt, g, sinb, cosb, f_brake, p_prev, pt, 0.0)
            last = True

        # ---------------- gear-shift decision (located within the step) ---------------------------------
        target = 0
        if slip > 0.5 and not last and g > 1 and res[4] > 0.0:
            # the clutch slips in a drive gear above the launch gear (its speed fell below idle, e.g. on a
            # climb): forced downshift (GearShift_AMT.md, engine speed below idle), to the launch gear at most
            g_start = start_gear(sinb, cosb, pt, sh)
            if g_start < g:
                target = choose_downshift(g, True, a, v1, dt, sinb, cosb, res[19], pt, sh)
                if target < g_start:
                    target = g_start
        if slip < 0.5 and not last:
            target = shift_decision(g, t + dt, (a, a_des, v1, dt, sinb, cosb), p_prev, res,
                                    (t_last_shift, t_last_up, t_last_down), pt, sh)
            if target > 0 and target != g and par[P_EVENT_ITER] > 0.0:
                lo = 0.0
                hi = dt
                for _ in range(int(par[P_EVENT_ITER])):
                    mid = 0.5 * (lo + hi)
                    am, rm, fbm, actm, flm, adm = engaged_step(mid, g, (s, v1, vt_seg, sinb, cosb), lac_k, dptr,
                                                              p_prev, pt, road, -2.0 * BIG)
                    if flm != 0 or rm[19] < idle - 1e-9:
                        lo = mid
                        continue
                    tg = shift_decision(g, t + mid, (am, adm, v1, mid, sinb, cosb), p_prev, rm,
                                        (t_last_shift, t_last_up, t_last_down), pt, sh)
                    if tg > 0 and tg != g:
                        hi = mid
                        a = am
                        res = rm
                        f_brake = fbm
                        action = actm
                        a_des = adm
                        target = tg
                    else:
                        lo = mid
                dt = hi
        ds = v1 * dt + 0.5 * a * dt * dt
        if last:
            ds = s_end - s
        if res[0] <= 0.0 and v1 <= 1e-9:
            stall_count += 1
            if stall_count > 10:
                return n, S_STALL, s
        else:
            stall_count = 0
        _record_engaged(out, n, (t, dt, s, s + ds, v1, vt_seg, grad, g), res, f_brake, action, slip)
        components_update(pt, out, n)
        if res[1] >= res[2] * (1.0 - 1e-6) and res[1] > 0.0:
            p_prev = res[20]          # at full load: PT1 state at the end of the step
        else:
            p_prev = out[n, C_PFC]
            if p_prev > res[20]:
                p_prev = res[20]      # between the end state and the limit of a step shorter than 0.5 s
        n += 1
        t += dt
        s += ds
        v = res[0]
        a_last = a
        w_eng = res[6]
        if v <= 1e-9:
            v = 0.0
            if not (sptr < nstop and abs(s - stops[sptr, 0]) < 1e-6) and s < s_end - 1e-6:
                # stalled on the road (e.g. a climb beyond the lowest gear)
                stall_count += 1
                if stall_count > 10:
                    return n, S_STALL, s
        if target > 0 and target != g:
            t_last_shift = t
            if target > g:
                t_last_up = t
            else:
                t_last_down = t
            if ti_dur > 0.0:
                ti_rem = ti_dur
                next_gear = target
            else:
                gear = target
    return n, S_OK, s

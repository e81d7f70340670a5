"""Components with state in the step loop: their parameter layout and compiled per-step functions.

A *component* is a powertrain or auxiliary element that reacts to what the vehicle does and may carry state
from step to step (a battery's state of charge, the thermal lag of an exhaust line).  It is three things:

- its **parameters**: one row of the loop's component parameter array ``cpar`` (``N_CPAR`` floats; columns
  ``CP_KIND``, ``CP_COL``, ``CP_NOUT`` are common, the rest belong to the kind) plus any tables, stored flat
  in the one table array ``ctab`` and addressed by offsets in the row (:func:`curve`, :func:`grid`);
- its **state**: one row of the state array ``cst`` (``N_STATE`` floats), carried from step to step;
- its **step function** ``step(cp, tab, st, op, bus) -> (p_crank_w, p_bus_w, outs, new_state)``: pure (it
  writes nothing), compiled with :func:`pipeline.sim.jit.jit`.  ``op`` is the operating point of the step
  (:data:`OP_FIELDS`), ``bus`` the electrical power fed into the vehicle's electrical bus by the components
  before it in the list.  It returns the mechanical power drawn at the crankshaft (negative: supplied to it),
  the electrical power it feeds into the bus (negative: draws from it), its ``N_OUT`` modal outputs (the first
  ``CP_NOUT`` are written to the modal columns starting at ``CP_COL``) and its new state.

The loop calls every component twice per step with the same operating point, so both calls return the same
power: inside the powertrain evaluation (:func:`pipeline.sim.kernel.eval_engaged` and the neutral step),
where their crank power is added to the engine torque like the auxiliaries' (``T_fcmap = T_out + (P_aux +
P_comp)/omega + I domega/dt``) and so enters the full-load, motoring and brake solves; and once the step is
accepted (:func:`pipeline.sim.kernel.components_update`), when the new state is kept and the outputs are
written.  Within a step the state is the one at its start (explicit Euler).

The operating point a step function sees is the engine side of the step: length, mean vehicle speed and
acceleration, mean engine speed, the drivetrain torque at the crankshaft ``T_out`` (before auxiliaries and
engine inertia: ``T_out < 0`` means the wheels drive the engine - braking, coasting, motoring), engine on/off,
whether the drivetrain is engaged, the motoring margin ``T_drag - (T_out + P_aux/omega + T_inertia)`` (engaged:
the torque the components may draw with the engine staying on its motoring curve, in fuel cut-off; > 0 when
the wheels deliver more than the engine's drag, its inertia and the mechanical auxiliaries absorb) and the
friction brakes' power (> 0: the driver brakes because the engine and the components absorb too little) and
whether the evaluation belongs to the driver's solve for the engine's motoring point (``OP_MOTORING_SOLVE``;
that solve returns only the acceleration, whose operating point is then evaluated with the flag 0, like every
other evaluation and the update call).  Fuel flow is computed after the loop (it does not feed back), so a
component that needs the exhaust state tabulates it over engine speed and torque.  The engine torque itself
(``OP_T_ENG``, which includes the components' own power) is only known once the step is accepted: the update
call passes it, the powertrain evaluation passes NaN.  A component may use it for its new state (e.g. the
exhaust line's thermal lag, whose lagged enthalpy then sets the power of the next step), never for its power,
so that both calls return the same power (the energy-closure check compares them).

Adding a kind: give it a ``KIND_*`` number and its parameter columns (from ``CP_FIRST`` on), write its step
function here, add a branch to :func:`component_step`, and write the Python side that fills its row, tables
and initial state and names its modal columns (``pipeline/sim/component_setup.py``).  The loop's signature
(``pipeline.sim.aot.ENTRY_ARGS``) does not change.

The waste heat recovery unit (``KIND_WHR``) is a component whose step function lives in
:mod:`pipeline.sim.whr_step`; its tables travel in the loop's ``pt`` group as one flat array (``PT_WHR``,
:func:`pipeline.sim.whr_step.pack_whr`), handed to every step function as ``whr``.

This module imports only ``math``, :mod:`pipeline.sim.jit`, :mod:`pipeline.sim.lookup` and
:mod:`pipeline.sim.whr_step` (``setup.py`` compiles them with the loop).
"""
from __future__ import annotations

import math

from .jit import jit, jit_inline
from .lookup import bracket_at
from .whr_step import whr_component_step

# --- common parameter columns ----------------------------------------------------------------------------
CP_KIND = 0       # component kind (KIND_*)
CP_COL = 1        # first column of its modal outputs in the step rows
CP_NOUT = 2       # number of modal outputs written (<= N_OUT)
CP_FIRST = 3      # first kind-specific column
N_CPAR = 32       # columns of the parameter array
N_STATE = 4       # state values per component
N_OUT = 8         # outputs returned per component

# --- kinds -----------------------------------------------------------------------------------------------
KIND_NONE = 0
KIND_ELECTRICAL = 1
KIND_WHR = 2      # waste heat recovery unit (pipeline.sim.whr_step.whr_component_step; tables in ``whr``)

# --- operating point handed to every step function -------------------------------------------------------
OP_FIELDS = ("dt_s", "vehicle_speed_m_per_s", "acceleration_m_per_s2", "engine_speed_rad_per_s",
             "drivetrain_torque_nm", "engine_on", "engaged", "engine_torque_nm", "motoring_margin_nm",
             "brake_power_w", "motoring_solve")
OP_DT = 0
OP_V = 1
OP_A = 2
OP_W = 3
OP_T_OUT = 4
OP_ENG_ON = 5
OP_ENGAGED = 6
OP_T_ENG = 7      # engine torque for the fuel map of the accepted step; NaN inside the powertrain evaluation
OP_MARGIN = 8     # motoring margin T_drag - (T_out + P_aux/omega + T_inertia) [N m] (engaged steps; 0 disengaged)
OP_P_BRAKE = 9    # power of the friction brakes [W] (>= 0)
OP_MOTORING_SOLVE = 10  # 1 inside the driver's solve for the engine's motoring point, else 0

# --- electrical system: parameter columns ----------------------------------------------------------------
E_DEMAND = 3      # electrical demand of the consumers and engine systems [W]
E_PULLEY = 4      # alternator speed / engine speed [-]
E_BELT = 5        # belt-drive efficiency [-]
E_MAP = 6         # offset of the alternator loss grid (speed [rpm] x electrical power [W] -> loss [W]), -1 none
E_MAP_NS = 7
E_MAP_NP = 8
E_CAP = 9         # offset of the output capacity curve (alternator speed [rpm] -> W), -1 unlimited
E_CAP_N = 10
E_ETA = 11        # alternator efficiency without a map [-]
E_SMART = 12      # 0 conventional (voltage-regulated), 1 smart strategy
E_BATT = 13       # 1 with a battery
E_Q_AH = 14       # battery capacity [A h]
E_SOC_MIN = 15    # SOC window [-]
E_SOC_MAX = 16
E_SOC_REF = 17    # conventional: recharge below this SOC; smart: recharge in traction below it
E_OCV = 18        # offset of the open-circuit voltage curve (SOC -> V)
E_OCV_N = 19
E_RI = 20         # offset of the internal-resistance curve (SOC -> ohm)
E_RI_N = 21
E_PCH = 22        # charge power limit at the terminals [W]
E_PDIS = 23       # discharge power limit at the terminals [W]
E_TR_LO = 24      # smart, traction: battery share of the demand 0 at this SOC ...
E_TR_HI = 25      # ... rising linearly to 1 at this SOC
E_RECH_P = 26     # recharge power (conventional below E_SOC_REF; smart in traction below E_SOC_REF) [W]
E_CLUTCH = 27     # 1: alternator clutch, the alternators are decoupled while they deliver no current

#: Modal outputs of the electrical system, in the order of its ``outs``.
ELECTRICAL_OUTPUTS = ("p_crank_w", "p_alternator_w", "p_battery_w", "i_battery_a", "p_battery_loss_w", "soc",
                      "p_unsupplied_w", "p_curtailed_w")

RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)
BIG = 1e30


@jit_inline
def curve(tab, o, n, x):
    """Piecewise-linear curve stored flat at ``tab[o:o+2n]`` (``n`` abscissae, then ``n`` values), clamped."""
    if n == 1 or x <= tab[o]:
        return tab[o + n]
    if x >= tab[o + n - 1]:
        return tab[o + 2 * n - 1]
    lo = bracket_at(tab, o, n, x)[0]
    hi = lo + 1
    x0 = tab[o + lo]
    x1 = tab[o + hi]
    return tab[o + n + lo] + (tab[o + n + hi] - tab[o + n + lo]) * (x - x0) / (x1 - x0)


@jit_inline
def grid(tab, o, nx, ny, x, y):
    """Bilinear interpolation, clamped at the edges, on a grid stored flat at ``tab[o:]``: ``nx`` x-axis values,
    ``ny`` y-axis values, then the ``nx * ny`` values row by row (x major)."""
    i, fx = bracket_at(tab, o, nx, x)
    j, fy = bracket_at(tab, o + nx, ny, y)
    i1 = i + 1 if nx > 1 else i
    j1 = j + 1 if ny > 1 else j
    z = o + nx + ny
    return ((1.0 - fx) * (1.0 - fy) * tab[z + i * ny + j] + fx * (1.0 - fy) * tab[z + i1 * ny + j]
            + (1.0 - fx) * fy * tab[z + i * ny + j1] + fx * fy * tab[z + i1 * ny + j1])


@jit
def alternator_output_for_input(tab, o, ns, npw, n_alt, p_in):
    """Electrical output [W] of an alternator at speed ``n_alt`` [rpm] whose shaft takes ``p_in`` [W]: the
    inverse of ``P_in = P_el + P_loss(n, P_el)`` on the ISO 8854 loss grid at ``tab[o:]`` (:func:`grid`;
    seed §4.3.4.1).  At a fixed speed the bilinear loss is piecewise linear in ``P_el`` between the grid's power
    nodes and constant beyond the last one, so the inverse is exact segment by segment.  0 when ``p_in`` does not
    cover the loss at zero current."""
    i, fx = bracket_at(tab, o, ns, n_alt)
    i1 = i + 1 if ns > 1 else i
    z = o + ns + npw
    p0 = tab[o + ns]
    f0 = p0 + (1.0 - fx) * tab[z + i * npw] + fx * tab[z + i1 * npw]
    if p_in <= f0:
        return 0.0
    for j in range(1, npw):
        p1 = tab[o + ns + j]
        f1 = p1 + (1.0 - fx) * tab[z + i * npw + j] + fx * tab[z + i1 * npw + j]
        if p_in < f1 and f1 > f0:
            return p0 + (p_in - f0) * (p1 - p0) / (f1 - f0)
        p0 = p1
        f0 = f1
    return p0 + (p_in - f0)


@jit_inline
def alternator_crank_power(cp, tab, n_alt, p_el):
    """Crankshaft power [W] of the alternators delivering ``p_el`` [W] at alternator speed ``n_alt`` [rpm]:
    ``(P_el + P_loss(n, P_el)) / eta_belt`` with the ISO 8854 loss map, else ``P_el / eta / eta_belt``
    (seed §4.3.4.1)."""
    if cp[E_MAP] >= 0.0:
        return (p_el + grid(tab, int(cp[E_MAP]), int(cp[E_MAP_NS]), int(cp[E_MAP_NP]), n_alt, p_el)) / cp[E_BELT]
    return p_el / cp[E_ETA] / cp[E_BELT]


@jit
def alternator_output_for_crank_power(cp, tab, n_alt, p_crank):
    """Inverse of :func:`alternator_crank_power`: the electrical output [W] the alternators deliver from the
    crankshaft power ``p_crank`` [W] (0 when it does not cover their zero-current loss)."""
    p_in = p_crank * cp[E_BELT]
    if cp[E_MAP] >= 0.0:
        return alternator_output_for_input(tab, int(cp[E_MAP]), int(cp[E_MAP_NS]), int(cp[E_MAP_NP]), n_alt, p_in)
    return p_in * cp[E_ETA] if p_in > 0.0 else 0.0


#: Torque [N m] by which the alternators charging with part of the motoring margin leave the engine above its
#: motoring curve: ten times the driver solves' torque tolerance (``pipeline.sim.kernel.solve_acceleration``),
#: so that a solve for the engine's motoring point (coasting, braking) finds the alternators at capacity rather
#: than any point of the partial range, where the engine would sit on the curve whatever the load; 1e-6 N m
#: costs no measurable fuel.
PARTIAL_CHARGE_MARGIN_NM = 1e-6


@jit
def battery_current(p_term, u0, ri):
    """Battery current [A] (+ charging) for a terminal power ``p_term`` [W] (+ charging), seed Eq. 12.

    Open-circuit voltage ``U0`` behind the internal resistance ``R``: charging ``P_term = U0 I + R I^2``,
    discharging ``P_term,out = U0 I - R I^2``, so that the cell power ``U0 I`` is ``P_term -/+ I^2 R``
    (seed §4.3.4.3, Equation 12).  Discharge beyond the maximum-power point ``U0^2 / (4 R)`` is not asked
    for by the caller (:func:`battery_limits`).
    """
    if p_term == 0.0:
        return 0.0
    if ri <= 0.0:
        return p_term / u0
    if p_term > 0.0:
        return (-u0 + math.sqrt(u0 * u0 + 4.0 * ri * p_term)) / (2.0 * ri)
    disc = u0 * u0 + 4.0 * ri * p_term
    if disc < 0.0:
        disc = 0.0
    return -(u0 - math.sqrt(disc)) / (2.0 * ri)


@jit
def battery_limits(soc, dt, q_as, soc_min, soc_max, u0, ri, p_ch_lim, p_dis_lim):
    """Largest terminal charge and discharge powers [W] of a step of length ``dt`` that keep the SOC within
    ``[soc_min, soc_max]`` at its end and respect the power limits (seed Eq. 12 for the terminal power of a
    current ``I``: ``U0 I + R I^2`` charging, ``U0 I - R I^2`` discharging, the latter at most its maximum
    ``U0^2 / (4 R)``)."""
    i_ch = (soc_max - soc) * q_as / dt
    i_dis = (soc - soc_min) * q_as / dt
    p_ch = 0.0
    if i_ch > 0.0:
        p_ch = u0 * i_ch + ri * i_ch * i_ch
        if p_ch > p_ch_lim:
            p_ch = p_ch_lim
    p_dis = 0.0
    if i_dis > 0.0:
        if ri > 0.0 and i_dis > 0.5 * u0 / ri:
            i_dis = 0.5 * u0 / ri
        p_dis = u0 * i_dis - ri * i_dis * i_dis
        if p_dis > p_dis_lim:
            p_dis = p_dis_lim
    return p_ch, p_dis


@jit
def electrical_step(cp, tab, st, op, bus):
    """The vehicle electrical system for one step (seed §4.3.4): consumers, alternator, battery, strategy.

    The consumers' demand (less the power other components feed into the bus) is met by the alternator and
    the battery.  Alternator: output at most its capacity at the alternator speed (ISO 8854 maximum current
    x voltage; nothing with the engine off); mechanical input ``P_el + P_loss(n_alt, P_el)`` from the
    ISO 8854 map (or ``P_el / eta``), divided by the belt efficiency.  Battery: terminal power within its
    limits and SOC window (:func:`battery_limits`), current and losses by seed Eq. 12
    (:func:`battery_current`), ``SOC_end = SOC + I dt / Q``.  Strategy (seed §4.3.4.3):

    - conventional (voltage-regulated): the alternator supplies the demand and recharges the battery with up
      to ``E_RECH_P`` while the SOC is below ``E_SOC_REF``; the battery covers what the alternator cannot;
    - smart: the alternator charges with braking energy only, i.e. only as far as the engine stays in fuel
      cut-off (seed §4.3.4.3: charging "during coasting or braking").  Drivetrain engaged, with the motoring
      margin ``m = T_drag - (T_out + P_aux/omega + T_inertia)`` (``OP_MARGIN``): while the friction brakes
      work (``OP_P_BRAKE > 0``) or ``m omega`` covers the alternators' crank power at capacity, they run at
      capacity; for ``0 < m omega`` below that they deliver what ``(m + PARTIAL_CHARGE_MARGIN_NM) omega`` at
      the crankshaft gives through the belt and the ISO 8854 loss map (:func:`alternator_output_for_input`),
      unless the traction rule asks for more.  Inside the driver's solve for the engine's motoring point
      (``OP_MOTORING_SOLVE``) they run at capacity whenever ``m > 0`` (their output then limited, as always,
      to the demand plus what the battery takes): that solve's root is where ``m omega`` just covers their
      crank power at this output limit, within ``PARTIAL_CHARGE_MARGIN_NM`` of it both rules give the limit,
      and the capacity rule's excess torque is smooth there where the partial rule's is a plateau
      ``PARTIAL_CHARGE_MARGIN_NM`` above the motoring curve; otherwise (``m <= 0``, the engine fires) the
      traction rule: the battery supplies a share of the demand rising linearly from 0 at ``E_TR_LO`` to 1 at
      ``E_TR_HI`` (relieving the engine), and below ``E_SOC_REF`` the alternator recharges with ``E_RECH_P`` in
      addition.
      With the engine running disengaged (idling, eco-roll, gear shifts: no power from the wheels) the
      battery supplies the demand as long as the SOC is above ``E_SOC_REF``;
    - engine off: the battery supplies what it can.

    Alternator clutch (``E_CLUTCH``, seed §4.3.4.3): while the alternators deliver no current they are
    decoupled and draw nothing (without it they draw their zero-current loss from the map); with the margin
    too small for any current they stay coupled, so that the engine's excess torque does not jump.

    Demand neither source can meet is reported (``p_unsupplied_w``), never dropped silently; power fed into
    the bus beyond what the battery accepts is reported as curtailed.  Outputs: :data:`ELECTRICAL_OUTPUTS`.
    """
    dt = op[OP_DT]
    w_e = op[OP_W]
    soc = st[0]
    demand = cp[E_DEMAND] - bus
    running = op[OP_ENG_ON] > 0.5 and w_e > 0.0
    n_alt = w_e * RAD_S_TO_RPM * cp[E_PULLEY]
    cap = 0.0
    if running:
        cap = BIG if cp[E_CAP] < 0.0 else curve(tab, int(cp[E_CAP]), int(cp[E_CAP_N]), n_alt)
    has_batt = cp[E_BATT] > 0.5
    u0 = 1.0
    ri = 0.0
    p_ch = 0.0
    p_dis = 0.0
    q_as = 1.0
    if has_batt:
        u0 = curve(tab, int(cp[E_OCV]), int(cp[E_OCV_N]), soc)
        ri = curve(tab, int(cp[E_RI]), int(cp[E_RI_N]), soc)
        q_as = cp[E_Q_AH] * 3600.0
        p_ch, p_dis = battery_limits(soc, dt, q_as, cp[E_SOC_MIN], cp[E_SOC_MAX], u0, ri, cp[E_PCH], cp[E_PDIS])
    d_pos = demand if demand > 0.0 else 0.0
    coupled = False
    recharge = cp[E_RECH_P] if cp[E_RECH_P] < p_ch else p_ch
    if not running:
        p_alt = 0.0
    elif cp[E_SMART] > 0.5:
        if op[OP_ENGAGED] > 0.5:
            lo = cp[E_TR_LO]
            hi = cp[E_TR_HI]
            share = 1.0 if soc >= hi else (0.0 if soc <= lo else (soc - lo) / (hi - lo))
            from_batt = share * d_pos
            if from_batt > p_dis:
                from_batt = p_dis
            p_alt = demand - from_batt
            if soc < cp[E_SOC_REF]:
                p_alt = demand + recharge
            margin = op[OP_MARGIN]
            if op[OP_P_BRAKE] > 0.0:
                p_alt = cap
            elif margin > 0.0:
                p_avail = margin * w_e
                at_cap = op[OP_MOTORING_SOLVE] > 0.5 or (cap < BIG and
                                                         p_avail >= alternator_crank_power(cp, tab, n_alt, cap))
                if at_cap:
                    p_alt = cap
                else:
                    p_sur = alternator_output_for_crank_power(cp, tab, n_alt,
                                                              (margin + PARTIAL_CHARGE_MARGIN_NM) * w_e)
                    if p_sur > p_alt:
                        p_alt = p_sur
                    if p_sur <= 0.0:
                        coupled = True
        else:
            p_alt = demand - (d_pos if d_pos < p_dis else p_dis)
            if soc < cp[E_SOC_REF]:
                p_alt = demand
    else:
        p_alt = demand + (recharge if soc < cp[E_SOC_REF] else 0.0)
    if p_alt > cap:
        p_alt = cap
    if p_alt < 0.0:
        p_alt = 0.0
    net = p_alt - demand
    curtailed = 0.0
    if net > p_ch:
        p_alt = demand + p_ch
        if p_alt < 0.0:
            p_alt = 0.0
        net = p_alt - demand
        if net > p_ch:
            curtailed = net - p_ch
            net = p_ch
    unsupplied = 0.0
    if net < -p_dis:
        unsupplied = -p_dis - net
        net = -p_dis
    p_batt = net if has_batt else 0.0
    i_b = 0.0
    loss_b = 0.0
    soc_new = soc
    if has_batt and p_batt != 0.0:
        i_b = battery_current(p_batt, u0, ri)
        loss_b = ri * i_b * i_b
        soc_new = soc + i_b * dt / q_as
    p_crank = 0.0
    if running and (p_alt > 0.0 or coupled or cp[E_CLUTCH] < 0.5):
        p_crank = alternator_crank_power(cp, tab, n_alt, p_alt)
    outs = (p_crank, p_alt, p_batt, i_b, loss_b, soc_new, unsupplied, curtailed)
    return p_crank, 0.0, outs, (soc_new, st[1], st[2], st[3])


@jit_inline
def component_step(cpar, i, tab, cst, whr, op, bus):
    """Dispatch component ``i`` (row ``i`` of ``cpar`` and ``cst``) to its step function by its kind
    (``CP_KIND``); an unknown kind does nothing.  ``whr`` holds the WHR unit's tables in one flat array
    (:func:`pipeline.sim.whr_step.pack_whr`; the null tables without a unit).  The one dispatch of
    :func:`components_power` and :func:`components_advance`, compiled into both: the electrical system's step
    is then one call, the WHR unit's delivery inside the powertrain evaluation none, and a row is viewed only
    by the kind that reads it."""
    kind = int(cpar[i, CP_KIND])
    if kind == KIND_ELECTRICAL:
        return electrical_step(cpar[i], tab, cst[i], op, bus)
    if kind == KIND_WHR:
        return whr_component_step(cst[i], op, whr)
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return 0.0, 0.0, zero, (cst[i, 0], cst[i, 1], cst[i, 2], cst[i, 3])


@jit_inline
def components_power(cpar, ctab, cst, whr, op):
    """Total crankshaft power [W] of all components at operating point ``op`` (their state unchanged)."""
    p = 0.0
    bus = 0.0
    for i in range(cpar.shape[0]):
        pc, pb, outs, new = component_step(cpar, i, ctab, cst, whr, op, bus)
        p += pc
        bus += pb
    return p


@jit_inline
def components_advance(cpar, ctab, cst, whr, op, row):
    """Accept a step: every component's new state into ``cst`` and its outputs into the step row ``row``."""
    bus = 0.0
    for i in range(cpar.shape[0]):
        pc, pb, outs, new = component_step(cpar, i, ctab, cst, whr, op, bus)
        bus += pb
        c0 = int(cpar[i, CP_COL])
        for k in range(int(cpar[i, CP_NOUT])):
            row[c0 + k] = outs[k]
        for k in range(N_STATE):
            cst[i, k] = new[k]

"""Per-step functions of the waste-heat-recovery (WHR) unit in the mission loop (seed §4.2, §4.2.4, Eq. 1).

A stand-alone WHR unit (ORC with generator, thermoelectric generator, or an exhaust turbine coupled to the
crankshaft) sits in the exhaust line downstream of the after-treatment.  Per simulation step it sees

* the **exhaust state of the engine's operating point** at steady state, from the engine's stationary exhaust
  map (``exhaust_map.csv``): volume flow V̇_ss at exhaust temperature and 1 atm, temperature T_ss, λ
  (:func:`whr_exhaust_state`, bilinear on a grid precomputed from the map);
* the **inlet temperature** T_in of the unit, which lags T_ss because the engine block, pipes and
  after-treatment store heat (seed §4.2.4, Fig. 12 and the two "limit cases"): a first-order element
  τ·dT_in/dt = T_ss − T_in (:func:`whr_lag_step`), with one time constant while the line heats up and one
  while it cools down (the seed's limit cases heat at +0.5 K/s and cool at −0.3 K/s over the same 350 K);
  T_in is the state the unit carries from step to step;
* the exhaust **molar flow** of the operating point, ṅ = p·V̇_ss / (R·T_ss), unchanged by the lag (the
  gas is transported in a fraction of a second; only its temperature is damped), so the volume flow at the
  unit's inlet is V̇_in = ṅ·R·T_in / p;
* its **enthalpy flow** between T_in and the heat-sink temperature by seed Eq. 1, with the composition of
  complete lean combustion at λ (:func:`whr_enthalpy_flow_w`);
* its **power** from the burner-bench map over (V̇_in, T_in) (:func:`whr_unit_power_w`): with the
  burner-to-engine enthalpy correction (seed Fig. 14, footnote 16) the bench efficiency η = P_bench / ΔḢ_burner
  at (V̇_in, T_in) times the engine exhaust's own ΔḢ, i.e. P = P_bench · ΔḢ_engine / ΔḢ_burner; without it the
  bench power P_bench(V̇_in, T_in) itself; times the declared delivery efficiency.

Everything is plain floats and float64 arrays so that :func:`pipeline.sim.jit.jit` compiles it (and
``NUMBA_DISABLE_JIT=1`` runs the same code as Python).  This module imports only :mod:`math`,
:mod:`pipeline.sim.jit` and :mod:`pipeline.sim.lookup`, like the kernel, so the ahead-of-time build can load
it without the package's other dependencies.  The tables are built outside the loop by :func:`pipeline.models.whr_mission.build_whr_tables`
as a tuple of arrays indexed by the ``W_*`` constants below; the step functions take them packed in one flat
array ``whr`` (:func:`pack_whr`, the form in which the loop carries them), read through its header:

``W_PAR``           1-D parameters, indices ``WP_*``
``W_EX_W``        engine speed axis of the exhaust grid [rad/s] (strictly increasing)
``W_EX_T``        engine torque axis of the exhaust grid [N·m] (strictly increasing)
``W_EX_Q``        3-D ``[3, n_w, n_t]``: V̇_ss [m³/s], T_ss [K], λ [-] at the grid nodes
``W_BN_V``        volume-flow axis of the bench grid [m³/s]
``W_BN_T``        temperature axis of the bench grid [K]
``W_BN_Q``        3-D ``[2, n_v, n_T]``: bench efficiency η = P/ΔḢ_burner [-], bench power [W]
``W_H``           2-D ``[2, n_h]``: HA(T), HB(T) [kJ per mol of fuel carbon] on a uniform temperature grid

HA and HB split the exhaust enthalpy per mole of fuel carbon into the part independent of λ and the part
proportional to it: the exhaust of CH_y burnt at λ holds n_j = a_j + b_j·λ moles of species j per mole of
carbon (:func:`pipeline.models.whr.combustion_products`), so Σ_j n_j·h_j(T) = HA(T) + λ·HB(T) with
HA = Σ a_j h_j and HB = Σ b_j h_j, and the exhaust has N(λ) = N0 + N1·λ moles per mole of carbon.
"""
from __future__ import annotations

import math

from .jit import jit, jit_inline
from .lookup import bracket_at

# --- the tables (members of the tuple, order of pack_whr) ---------------------------------------------------
W_PAR = 0
W_EX_W = 1
W_EX_T = 2
W_EX_Q = 3
W_BN_V = 4
W_BN_T = 5
W_BN_Q = 6
W_H = 7
N_W = 8

# --- parameter indices (table ``W_PAR``) ----------------------------------------------------------------
WP_TAU_HEAT = 0     # exhaust-line time constant while the inlet heats up (T_ss > T_in) [s]; 0 = no lag
WP_T_SINK = 1       # heat-sink temperature [K]
WP_DELIVERY = 2     # 0 = electrical system, 1 = crankshaft (mechanical)
WP_EFF = 3          # delivery efficiency [-] (power delivered / map power)
WP_CORR = 4         # 1 = burner-to-engine enthalpy correction (seed Fig. 14, fn 16), 0 = bench power as is
WP_N0 = 5           # exhaust moles per mole of fuel carbon: N0 + N1 * lambda
WP_N1 = 6
WP_H_T0 = 7         # first temperature of the HA/HB grid [K]
WP_H_DT = 8         # spacing of the HA/HB grid [K]
WP_HA_SINK = 9      # HA(T_sink), HB(T_sink) [kJ/mol C]
WP_HB_SINK = 10
WP_P = 11           # exhaust pressure of the volume flows [Pa]
WP_T_INIT = 12      # inlet temperature at the start of the mission [K]; <= 0: steady state of the first step
WP_KIND = 13        # 0 orc, 1 teg, 2 turbo-compound (for the records; the physics is the same)
WP_TAU_COOL = 14    # exhaust-line time constant while the inlet cools down (T_ss < T_in) [s]; 0 = no lag
N_WP = 15

# --- delivery codes -----------------------------------------------------------------------------------------
DELIVERY_ELECTRICAL = 0
DELIVERY_MECHANICAL = 1

#: Molar gas constant (CODATA 2018, exact), as :data:`pipeline.models.thermo.R_J_PER_MOL_K`. [J/(mol·K)]
R_GAS = 8.314462618


@jit_inline
def _par(whr, k):
    """Parameter ``k`` (``WP_*``) of the flat tables ``whr``."""
    return whr[int(whr[4 * W_PAR]) + k]


@jit_inline
def _cell(whr, k, x):
    """``(i, f)``: lower node index and fraction of ``x`` in the axis ``k`` (``W_EX_W`` ...; strictly
    increasing) of the flat tables ``whr``, clamped to [0, 1] (the loop's table search,
    :func:`pipeline.sim.lookup.bracket_at`)."""
    return bracket_at(whr, int(whr[4 * k]), int(whr[4 * k + 1]), x)


@jit_inline
def _bilinear(whr, g, layer, i, fi, j, fj):
    """Bilinear value of layer ``layer`` of the 3-D grid ``g`` (``W_EX_Q`` or ``W_BN_Q``) of the flat tables
    ``whr`` in cell (i, j) at fractions (fi, fj)."""
    n1 = int(whr[4 * g + 2])
    n2 = int(whr[4 * g + 3])
    i1 = i if n1 < 2 else i + 1
    j1 = j if n2 < 2 else j + 1
    b = int(whr[4 * g]) + layer * n1 * n2
    a = whr[b + i * n2 + j] + (whr[b + i * n2 + j1] - whr[b + i * n2 + j]) * fj
    c = whr[b + i1 * n2 + j] + (whr[b + i1 * n2 + j1] - whr[b + i1 * n2 + j]) * fj
    return a + (c - a) * fi


@jit_inline
def whr_exhaust_state(w, t, whr):
    """Steady-state exhaust of the operating point, bilinear on the precomputed exhaust grid, clamped.

    Parameters
    ----------
    w : float
        Engine speed. [rad/s]
    t : float
        Engine torque. [N·m]  Below the lowest mapped torque (motoring) the lowest mapped torque's exhaust
        is used, above the highest the highest's (clamped, as the grid's Delaunay source, see
        :func:`pipeline.models.whr_mission.build_whr_tables`).
    whr : numpy.ndarray
        WHR tables, flat (:func:`pack_whr`).

    Returns
    -------
    tuple of float
        ``(vdot_m3_per_s, temperature_k, lambda_)``: volume flow at exhaust temperature and ``WP_P``,
        temperature (turbocharger outlet) and λ at steady state.
    """
    i, fi = _cell(whr, W_EX_W, w)
    j, fj = _cell(whr, W_EX_T, t)
    return (_bilinear(whr, W_EX_Q, 0, i, fi, j, fj), _bilinear(whr, W_EX_Q, 1, i, fi, j, fj),
            _bilinear(whr, W_EX_Q, 2, i, fi, j, fj))


@jit_inline
def whr_lag_step(temp_k, temp_ss_k, dt, tau):
    """One step of the exhaust line's first-order thermal lag, τ·dT/dt = T_ss − T (exact for constant T_ss).

    The exhaust tract stores heat, so the temperature at the WHR unit follows the engine's steady-state exhaust
    temperature with a delay (seed §4.2.4, Fig. 12); over a step with constant target the first-order ODE has
    the closed-form solution T(t) = T_ss + (T_0 − T_ss)·exp(−t/τ).

    Parameters
    ----------
    temp_k : float
        Inlet temperature at the start of the step. [K]
    temp_ss_k : float
        Steady-state exhaust temperature of the step's operating point. [K]
    dt : float
        Step length. [s]
    tau : float
        Time constant; ``<= 0`` means no lag (the inlet temperature is the steady-state temperature). [s]

    Returns
    -------
    tuple of float
        ``(temp_end_k, temp_mean_k)``: temperature at the end of the step and its average over the step,
        T_ss + (T_0 − T_ss)·(τ/dt)·(1 − exp(−dt/τ)). [K]
    """
    if tau <= 0.0:
        return temp_ss_k, temp_ss_k
    d = temp_k - temp_ss_k
    if dt <= 0.0:
        return temp_k, temp_k
    x = dt / tau
    e = math.exp(-x)
    if x > 1e-8:
        mean_factor = (1.0 - e) / x
    else:
        mean_factor = 1.0 - 0.5 * x
    return temp_ss_k + d * e, temp_ss_k + d * mean_factor


@jit_inline
def _h_tab(whr, layer, temp_k):
    """Linear interpolation of row ``layer`` of the uniform-grid table ``W_H`` (first temperature ``WP_H_T0``,
    spacing ``WP_H_DT``) of the flat tables ``whr`` at ``temp_k``, clamped at the ends."""
    n = int(whr[4 * W_H + 2])
    o = int(whr[4 * W_H]) + layer * n
    x = (temp_k - _par(whr, WP_H_T0)) / _par(whr, WP_H_DT)
    if x <= 0.0:
        return whr[o]
    if x >= n - 1:
        return whr[o + n - 1]
    i = int(x)
    f = x - i
    return whr[o + i] + (whr[o + i + 1] - whr[o + i]) * f


@jit_inline
def whr_enthalpy_flow_w(ndot_mol_per_s, lam, temp_k, whr):
    """Exhaust enthalpy flow between ``temp_k`` and the heat-sink temperature (seed §4.2.4, Eq. 1). [W]

    ΔḢ = ṅ_exh · (h_n,exh(T) − h_n,exh(T_sink)) with h_n,exh = Σ_j X_j h_n,j and X_j = n_j(λ)/N(λ), written per
    mole of fuel carbon: ΔḢ = ṅ_exh / N(λ) · [HA(T) − HA(T_sink) + λ·(HB(T) − HB(T_sink))] (module docstring).
    Zero at or below the sink temperature (no heat to recover).
    """
    if temp_k <= _par(whr, WP_T_SINK) or ndot_mol_per_s <= 0.0:
        return 0.0
    ha = _h_tab(whr, 0, temp_k) - _par(whr, WP_HA_SINK)
    hb = _h_tab(whr, 1, temp_k) - _par(whr, WP_HB_SINK)
    n_c = ndot_mol_per_s / (_par(whr, WP_N0) + _par(whr, WP_N1) * lam)
    return n_c * (ha + lam * hb) * 1000.0


@jit_inline
def whr_unit_power_w(vdot_in, temp_in_k, enthalpy_w, whr):
    """Delivered power of the WHR unit at inlet volume flow and temperature (seed §4.2.4, Fig. 14, fn 16). [W]

    With the enthalpy correction (``WP_CORR`` = 1): η_bench(V̇_in, T_in) · ΔḢ_engine, where η_bench = P/ΔḢ of
    the burner bench (``whr_efficiency`` of ``whr_map.parquet``) and ΔḢ_engine = ``enthalpy_w`` (Eq. 1 for the
    engine's exhaust); this equals P_bench · ΔḢ_engine/ΔḢ_burner, the bench power divided by the seed's
    burner-to-engine enthalpy ratio.  Without it: the bench power P_bench(V̇_in, T_in).  Both bilinear on the
    bench grid and clamped at its edges; times the delivery efficiency ``WP_EFF``; never negative.
    """
    i, fi = _cell(whr, W_BN_V, vdot_in)
    j, fj = _cell(whr, W_BN_T, temp_in_k)
    if _par(whr, WP_CORR) > 0.5:
        p = _bilinear(whr, W_BN_Q, 0, i, fi, j, fj) * enthalpy_w
    else:
        p = _bilinear(whr, W_BN_Q, 1, i, fi, j, fj)
    if temp_in_k <= _par(whr, WP_T_SINK) or p < 0.0:
        return 0.0
    return p * _par(whr, WP_EFF)


@jit_inline
def _power_of_state(vdot, temp_ss, lam, temp_in_k, whr):
    """Power [W] of the unit for the steady-state exhaust ``(vdot, temp_ss, lam)`` of an operating point
    (:func:`whr_exhaust_state`) at the inlet temperature ``temp_in_k`` (:func:`whr_power_at`)."""
    if vdot <= 0.0 or temp_ss <= 0.0 or temp_in_k <= _par(whr, WP_T_SINK):
        return 0.0
    # molar flow of the operating point (ideal gas at T_ss), volume flow at the inlet temperature
    p_ex = _par(whr, WP_P)
    ndot = p_ex * vdot / (R_GAS * temp_ss)
    vdot_in = ndot * R_GAS * temp_in_k / p_ex
    enthalpy_w = whr_enthalpy_flow_w(ndot, lam, temp_in_k, whr) if _par(whr, WP_CORR) > 0.5 else 0.0
    return whr_unit_power_w(vdot_in, temp_in_k, enthalpy_w, whr)


@jit
def whr_power_at(w, t, temp_in_k, whr):
    """Power of the unit at an operating point with a given inlet temperature, no state change. [W]

    :func:`whr_exhaust_state`, ṅ = p·V̇_ss/(R·T_ss), V̇_in = ṅ·R·T_in/p, :func:`whr_enthalpy_flow_w` and
    :func:`whr_unit_power_w`.  ``temp_in_k`` is the step's mean inlet temperature in the loop
    (:func:`whr_lag_step`).
    """
    vdot, temp_ss, lam = whr_exhaust_state(w, t, whr)
    return _power_of_state(vdot, temp_ss, lam, temp_in_k, whr)


@jit
def whr_initial_temperature(w, t, whr):
    """Inlet temperature at the start of a mission [K]: the declared one, else the steady state at (w, t)."""
    t0 = _par(whr, WP_T_INIT)
    if t0 > 0.0:
        return t0
    return whr_exhaust_state(w, t, whr)[1]


@jit
def whr_step(w, t, engine_on, dt, temp_k, whr):
    """One simulation step of the WHR unit: its power over the step and its new state.

    Parameters
    ----------
    w : float
        Engine speed, step average. [rad/s]
    t : float
        Engine torque (the fuel-map torque: output + auxiliaries + inertia), step average. [N·m]
    engine_on : float
        Engine running in the step: 1.0, off: 0.0.  With the engine off (stop-start) there is no exhaust flow
        and no power; the inlet temperature is held (the heat loss of a standing exhaust line is neglected
        against the time constant, module docs in ``docs/simulation.md``).
    dt : float
        Step length. [s]
    temp_k : float
        State: inlet temperature at the start of the step. [K]
    whr : numpy.ndarray
        WHR tables, flat (:func:`pack_whr`).

    Returns
    -------
    tuple of float
        ``(power_w, temp_end_k, temp_mean_k, temp_ss_k)``: delivered power averaged over the step (evaluated at
        the step's mean inlet temperature) [W]; the state at the end of the step [K]; the step's mean inlet
        temperature [K] (for the modal output); the steady-state exhaust temperature of the operating point [K]
        (with the engine off the held inlet temperature).
    """
    if engine_on < 0.5:
        return 0.0, temp_k, temp_k, temp_k
    vdot, temp_ss, lam = whr_exhaust_state(w, t, whr)
    tau = _par(whr, WP_TAU_HEAT) if temp_ss > temp_k else _par(whr, WP_TAU_COOL)
    temp_end, temp_mean = whr_lag_step(temp_k, temp_ss, dt, tau)
    return _power_of_state(vdot, temp_ss, lam, temp_mean, whr), temp_end, temp_mean, temp_ss


@jit
def whr_trace(dt, w, t, engine_on, whr, out):
    """The WHR unit over a given operating-point trace (steps in order); reference loop for tests and reports.

    ``dt, w, t, engine_on`` are 1-D arrays of one length (engine speed in rad/s, torque in N·m, engine on as
    1.0/0.0); ``whr`` the flat tables (:func:`pack_whr`); ``out`` is a 2-D ``[n, 3]`` array receiving power [W],
    mean inlet temperature [K] and the state at the end of each step [K].  The initial state is
    :func:`whr_initial_temperature` of the first step.  Returns the final state [K].
    """
    n = dt.shape[0]
    if n == 0:
        return 0.0
    temp = whr_initial_temperature(w[0], t[0], whr)
    for k in range(n):
        p, temp_end, temp_mean, _temp_ss = whr_step(w[k], t[k], engine_on[k], dt[k], temp, whr)
        out[k, 0] = p
        out[k, 1] = temp_mean
        out[k, 2] = temp_end
        temp = temp_end
    return temp


# --- the tables as one flat array (how the loop carries them: ``pt[PT_WHR]`` of pipeline.sim.kernel) -------
# A compiled call receives each array of a tuple as a dozen machine words and updates its reference count, so
# the loop hands the eight tables down its hot functions as one array: a header of four numbers per table
# (offset, then its three sizes, 1 for missing dimensions), then the tables, each row-major.  The step
# functions above read them there through the header (``_par``, ``_cell``, ``_bilinear``, ``_h_tab``).

#: Number of dimensions of the tables ``W_PAR`` ... ``W_H``.
W_NDIM = (1, 1, 1, 3, 1, 1, 3, 2)
#: Length of the flat array's header.
N_WHR_HEADER = 4 * N_W


def pack_whr(whr):
    """The flat array of the WHR tables ``whr`` (the tuple indexed by ``W_*``; layout above)."""
    import numpy as np

    if len(whr) != N_W:
        raise ValueError(f"WHR tables: {len(whr)} arrays, expected {N_W}")
    header = np.zeros(N_WHR_HEADER)
    parts = [header]
    pos = N_WHR_HEADER
    for k, (a, nd) in enumerate(zip(whr, W_NDIM)):
        a = np.ascontiguousarray(a, dtype=float)
        if a.ndim != nd:
            raise ValueError(f"WHR table {k}: {a.ndim}-D, expected {nd}-D")
        shape = a.shape + (1,) * (3 - nd)
        header[4 * k:4 * k + 4] = (pos,) + shape
        parts.append(a.ravel())
        pos += a.size
    return np.concatenate(parts)


# --- the unit as a component of the loop (pipeline.sim.components, kind KIND_WHR) -------------------------
#: Modal outputs of the WHR component, in the order of its ``outs``.
WHR_OUTPUTS = ("p_crank_w", "p_whr_w", "p_bus_w", "temperature_mean_k", "temperature_ss_k")


@jit_inline
def whr_delivery(st, op, whr):
    """``(p_crank, p, p_bus)`` [W] of a step: the power ``p`` the unit delivers (``st[1]``; 0 with the engine
    off), to the crankshaft (``p_crank = -p``) or into the electrical bus (``p_bus = p``) as declared
    (``WP_DELIVERY`` of the flat tables ``whr``).  What the powertrain evaluation needs of the unit, whose
    power is fixed within a step (:func:`whr_component_step`)."""
    p = st[1] if op[5] > 0.5 else 0.0
    p_crank = 0.0
    p_bus = 0.0
    if _par(whr, WP_DELIVERY) > 0.5:
        p_crank = -p
    else:
        p_bus = p
    return p_crank, p, p_bus


@jit_inline
def whr_component_step(st, op, whr):
    """The WHR unit as a component of the loop for one step (``docs/simulation.md``, *Waste heat recovery*).

    State ``st``: ``st[0]`` inlet temperature at the start of the step [K] (``<= 0``: not yet known, the
    steady state of the first accepted step, :func:`whr_initial_temperature`), ``st[1]`` the power the unit
    delivers in this step [W], ``st[2]``, ``st[3]`` the mean and steady-state inlet temperatures of the
    previous step [K].  ``whr``: the unit's tables, flat (:func:`pack_whr`).

    The power of a step is the one :func:`whr_step` gave for the operating point of the step before (explicit
    in time, like the components' state): the exhaust state follows from the engine torque of the fuel map,
    which includes the unit's own power when it drives the crankshaft, and is only known once a step is
    accepted (``OP_T_ENG``, NaN inside the powertrain evaluation).  So both calls of a step return the same
    power and the full-load, motoring and brake solves see a fixed WHR power; at a steady operating point the
    power is the map value of that point after the exhaust line's lag has settled.  With the engine off the
    unit delivers nothing.

    Delivery (``WP_DELIVERY``): into the electrical bus (ORC with generator, TEG: it relieves the alternator
    or charges the battery, :func:`pipeline.sim.components.electrical_step`) or to the crankshaft (mechanical
    expander or turbo-compound: negative crank power, lowering the engine torque demand).

    Returns ``(p_crank_w, p_bus_w, outs, new_state)`` (the component step contract of
    :mod:`pipeline.sim.components`); ``outs`` are :data:`WHR_OUTPUTS` (the mean and steady-state inlet
    temperatures of the accepted step; the previous step's inside the powertrain evaluation).  Compiled into
    its caller, so that inside the powertrain evaluation it costs the delivery's few operations, not a call.
    """
    p_crank, p, p_bus = whr_delivery(st, op, whr)
    t_eng = op[7]
    if t_eng != t_eng:   # NaN: powertrain evaluation, state unchanged
        return p_crank, p_bus, (p_crank, p, p_bus, st[2], st[3], 0.0, 0.0, 0.0), (st[0], st[1], st[2], st[3])
    w = op[3]
    temp = st[0]
    if temp <= 0.0:
        temp = whr_initial_temperature(w, t_eng, whr)
    p_next, temp_end, temp_mean, temp_ss = whr_step(w, t_eng, op[5], op[0], temp, whr)
    outs = (p_crank, p, p_bus, temp_mean, temp_ss, 0.0, 0.0, 0.0)
    return p_crank, p_bus, outs, (temp_end, p_next, temp_mean, temp_ss)

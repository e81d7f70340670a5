"""Assembly of the loop parameters from the component models (vehicle, engine, gearbox, driver, auxiliaries).

:func:`build_setup` turns validated inputs (vehicle.yaml dict, engine.yaml dict from the full-load artifact,
gearbox.yaml dict from the loss-map artifact, :class:`~pipeline.models.full_load.FullLoadCurve`, loss maps
per gear, auxiliary objects) into a :class:`SimulationSetup`: the scalar parameter vector and the tables the
kernel reads, in SI units (angular speeds in rad/s).  Physics stays in ``pipeline.models``; this module only
evaluates and packs.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from ..errors import Collector
from ..models import driver as drv
from ..models import vehicle as veh
from ..models.auxiliaries import total_speed_table
from ..models.engine import RPM_TO_RAD_PER_S, n95h_speed
from ..models.shift import ShiftParams, ShiftPolygon, declaration_shift_polygons
from . import kernel as K

RETARDER_TYPES = {"none": 0.0, "primary": 1.0, "secondary": 2.0}
OVERSPEED_MODES = {"off": 0.0, "overspeed": 1.0, "eco-roll": 2.0}
LAC_MODELS = {"decision-factor": 0.0, "fixed-deceleration": 1.0}
#: Launch-gear semantics (``shift.start_gear_model``): the start-gear rule at every launch (current VECTO) or
#: VECTO 3.0.1's launch gear (:func:`pipeline.sim.kernel.launch_gear`).
START_GEAR_MODELS = {"vecto": 0.0, "vecto-3.0.1": 1.0}
#: Bisection steps that locate a gear-shift decision inside a time step (resolution dt / 2**n); this makes
#: shift instants - and so fuel - nearly independent of the step size.
SHIFT_EVENT_BISECTIONS = 4


@dataclass
class SimulationSetup:
    """Everything the kernel needs for one vehicle at one loading (plus the models for post-processing)."""

    par: np.ndarray
    acc: np.ndarray
    brk: np.ndarray
    dfv: np.ndarray
    dfd: np.ndarray
    cda: np.ndarray
    fl: np.ndarray
    aux: np.ndarray
    gears: np.ndarray
    lm_w: np.ndarray
    lm_t: np.ndarray
    lm_l: np.ndarray
    lm_n: np.ndarray
    ret: np.ndarray
    pd: np.ndarray
    pdn: np.ndarray
    pu: np.ndarray
    pun: np.ndarray
    polygons: list = field(default_factory=list)
    total_mass_kg: float = 0.0
    payload_kg: float = 0.0
    rrc: float = 0.0
    shift: ShiftParams | None = None
    driver: drv.DriverParams | None = None
    auxiliaries: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    components: object = None   # pipeline.sim.component_setup.ComponentSet (None: no components)

    @property
    def time_step_s(self) -> float:
        return float(self.par[K.P_DT])


def _pack_loss_maps(loss_maps: Mapping[int, object], n_gears: int, source: str):
    c = Collector()
    for g in range(n_gears + 1):
        if g not in loss_maps:
            c.add(source, f"loss map for {'the axle (gear 0)' if g == 0 else f'gear {g}'} present", column="gear")
    c.raise_if_any("simulate")
    ms = max(len(loss_maps[g].speeds_rpm) for g in range(n_gears + 1))
    mt = max(len(loss_maps[g].torques_nm) for g in range(n_gears + 1))
    lm_w = np.zeros((n_gears + 1, ms))
    lm_t = np.zeros((n_gears + 1, mt))
    lm_l = np.zeros((n_gears + 1, ms, mt))
    lm_n = np.zeros((n_gears + 1, 2))
    for g in range(n_gears + 1):
        m = loss_maps[g]
        s = np.asarray(m.speeds_rpm, float) * RPM_TO_RAD_PER_S
        t = np.asarray(m.torques_nm, float)
        lm_w[g, : s.size] = s
        lm_t[g, : t.size] = t
        lm_l[g, : s.size, : t.size] = np.asarray(m.loss_nm, float)
        lm_n[g] = (s.size, t.size)
    return lm_w, lm_t, lm_l, lm_n


def _pack_polygons(polygons: Sequence[ShiftPolygon]):
    ng = len(polygons)
    k = max(max(len(p.downshift_torque_nm), len(p.upshift_torque_nm)) for p in polygons)
    pd_ = np.zeros((ng, k, 2))
    pu_ = np.zeros((ng, k, 2))
    pdn = np.zeros(ng)
    pun = np.zeros(ng)
    for i, p in enumerate(polygons):
        nd, nu = len(p.downshift_torque_nm), len(p.upshift_torque_nm)
        pd_[i, :nd, 0] = p.downshift_torque_nm
        pd_[i, :nd, 1] = np.asarray(p.downshift_speed_rpm) * RPM_TO_RAD_PER_S
        pu_[i, :nu, 0] = p.upshift_torque_nm
        pu_[i, :nu, 1] = np.asarray(p.upshift_speed_rpm) * RPM_TO_RAD_PER_S
        pdn[i], pun[i] = nd, nu
    return pd_, pdn, pu_, pun


def _content_key(value, refs: list):
    """Hashable key of ``value`` by content (numbers, strings, arrays, sequences, mappings, frozen dataclasses
    of those); other objects (the lab models) by identity, kept alive in ``refs`` so that the identity is not
    reused while a cache entry holds the key."""
    if isinstance(value, (float, np.floating)):
        return ("float", float(value).hex())   # NaN equals NaN (no new entry per call)
    if value is None or isinstance(value, (str, bool, int, np.integer)):
        return value
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, (list, tuple)):
        return ("seq",) + tuple(_content_key(v, refs) for v in value)
    if isinstance(value, Mapping):
        return ("map",) + tuple((str(k), _content_key(v, refs)) for k, v in sorted(value.items(), key=lambda kv: str(kv[0])))
    if dataclasses.is_dataclass(value) and getattr(type(value), "__dataclass_params__").frozen:
        return (type(value).__qualname__,) + tuple(_content_key(getattr(value, f.name), refs)
                                                   for f in dataclasses.fields(value))
    refs.append(value)
    return ("object", id(value))


def _cached(cache: dict | None, name: str, args: tuple, compute):
    """``compute()``, or its value from ``cache`` (a dict the caller keeps) for the same ``args`` (by content,
    :func:`_content_key`); ``cache=None`` always computes."""
    if cache is None:
        return compute()
    refs: list = []
    key = (name, _content_key(args, refs))
    if key not in cache:
        cache[key] = (compute(), refs)
    return cache[key][0]


def build_setup(vehicle: Mapping, engine: Mapping, gearbox: Mapping, full_load, loss_maps: Mapping[int, object],
                auxiliaries: Sequence, loading: str | float, time_step_s: float | None = None,
                vehicle_height_m: float = veh.DEFAULT_VEHICLE_HEIGHT_M, source: str = "vehicle",
                cache: dict | None = None) -> SimulationSetup:
    """Loop parameters of a vehicle at one loading.

    Parameters
    ----------
    vehicle : mapping
        Validated ``vehicle.yaml`` content (schema defaults filled).
    engine : mapping
        ``engine.yaml`` content (``idle_speed_rpm``, ``inertia_kgm2``).
    gearbox : mapping
        ``gearbox.yaml`` content (``type``, ``gear_ratios``, ``axle_ratio``, ``inertia_kgm2``,
        ``max_input_torque_nm``).
    full_load : FullLoadCurve
        Engine full-load/motoring curve with PT1 time constants.
    loss_maps : mapping gear -> LossMap
        Gear 0 = axle, 1..n gears.
    auxiliaries : sequence
        Auxiliary objects (:mod:`pipeline.models.auxiliaries`).
    loading : str or float
        Loading name of ``vehicle["loadings"]`` or payload in kg.
    time_step_s : float, optional
        Simulation step; default ``vehicle["simulation"]["time_step_s"]`` (schema default 0.5 s).
    cache : dict, optional
        Tables that do not depend on the loading (shift polygons, n95h, CdA table, auxiliary speed table), kept
        by the caller for the next run of the same vehicle and looked up by the content of their arguments
        (:func:`_cached`); the values are not changed by the setup or the simulation.
    """
    c = Collector()
    gtype = str(gearbox.get("type", "AMT"))
    if gtype not in ("MT", "AMT"):
        c.add(source, "gearbox type MT or AMT (AT/DCT are accepted as data but not yet simulated)",
              column="gearbox.type", value=gtype)
    ratios = [float(r) for r in gearbox["gear_ratios"]]
    if len(ratios) < 2:
        c.add(source, "at least 2 gears", column="gearbox.gear_ratios", value=str(ratios))
    c.raise_if_any("simulate")
    ng = len(ratios)
    axle = float(vehicle.get("axle_ratio") or gearbox["axle_ratio"])
    r_dyn = float(vehicle["dynamic_wheel_radius_m"])
    mass, payload = veh.total_mass_kg(vehicle, loading)
    rrc = veh.vehicle_rrc(vehicle["axles"], mass)
    m_wheels = veh.reduced_wheel_mass(vehicle["axles"], r_dyn)
    vehicle_height_m = float(vehicle.get("vehicle_height_m", vehicle_height_m))
    cw_mode = vehicle.get("cross_wind_correction", "vecto-speed-dependent")  # schema default
    cw_table = vehicle.get("cross_wind_table")
    if cw_mode == "user-speed-dependent":
        rows = [list(r) for r in cw_table or []]
        if len(rows) < 2:
            c.add(source, "cross_wind_correction user-speed-dependent needs cross_wind_table with at least 2 rows "
                          "[[vehicle_speed_kmh, cd_factor], ...] (VECTO .vcdv)", column="cross_wind_table")
        bad = [i + 1 for i in range(1, len(rows)) if not rows[i][0] > rows[i - 1][0]]
        bad += [i + 1 for i, r in enumerate(rows) if not r[1] > 0]
        if bad:
            c.add(source, "cross_wind_table: speeds strictly increasing and factors > 0", column="cross_wind_table",
                  rows=sorted(set(bad)))
    c.raise_if_any("simulate")
    try:
        cda_args = (float(vehicle["cda_m2"]), cw_mode, vehicle.get("category", "tractor"), vehicle_height_m, cw_table,
                    vehicle.get("cross_wind_configuration"))
        cda_v, cda_a = _cached(cache, "cda_table", cda_args, lambda: veh.cda_table(*cda_args))
    except ValueError as err:
        c.add(source, str(err), column="cross_wind_correction", value=cw_mode)
        c.raise_if_any("simulate")
    driver = drv.DriverParams.from_vehicle(vehicle)
    shift = ShiftParams.from_inputs(vehicle, gearbox)
    idle_rpm = float(engine["idle_speed_rpm"])
    fl_n = np.asarray(full_load.speed_rpm, float)
    fl_t = np.asarray(full_load.max_torque_nm, float)
    fl_m = np.asarray(full_load.motoring_torque_nm, float)
    fl_p = np.asarray(full_load.pt1_s, float)
    n95 = _cached(cache, "n95h", (fl_n, fl_t), lambda: n95h_speed(fl_n, fl_t))
    limits = gearbox.get("max_input_torque_nm") or [None] * ng
    poly_args = (fl_n, fl_t, fl_m, idle_rpm, ratios, axle, r_dyn, limits)
    polygons = list(_cached(cache, "shift_polygons", poly_args, lambda: declaration_shift_polygons(*poly_args)))
    aux_args = (list(auxiliaries), min(idle_rpm, fl_n[0]) * 0.5, max(fl_n[-1], 3000.0))
    aux_n, aux_p = _cached(cache, "auxiliary_speed_table", aux_args, lambda: total_speed_table(*aux_args))
    ret = vehicle.get("retarder") or {"type": "none"}
    rtype = RETARDER_TYPES[ret.get("type", "none")]
    table = ret.get("loss_table") or [[0.0, 0.0], [1.0, 0.0]]
    ret_arr = np.asarray(table, float).reshape(-1, 2)
    ret_arr = ret_arr[np.argsort(ret_arr[:, 0], kind="mergesort")]
    ret_arr[:, 0] *= RPM_TO_RAD_PER_S
    if len(ret_arr) == 1:
        ret_arr = np.vstack([ret_arr, ret_arr + [1.0, 0.0]])
    dt = float(time_step_s if time_step_s is not None else (vehicle.get("simulation") or {}).get("time_step_s", 0.5))

    par = np.zeros(K.N_PAR)
    par[K.P_DT] = dt
    par[K.P_MASS] = mass
    par[K.P_MEFF] = mass + m_wheels
    par[K.P_RRC] = rrc
    par[K.P_RHO] = veh.AIR_DENSITY_KG_PER_M3
    par[K.P_G] = veh.GRAVITY_M_PER_S2
    par[K.P_RDYN] = r_dyn
    par[K.P_AXLE] = axle
    par[K.P_I_GBX] = float(gearbox.get("inertia_kgm2", 0.0) or 0.0)
    par[K.P_I_ENG] = float(engine["inertia_kgm2"])
    par[K.P_IDLE] = idle_rpm * RPM_TO_RAD_PER_S
    par[K.P_WUP_MAX] = n95 * RPM_TO_RAD_PER_S
    par[K.P_WMAX_ENG] = fl_n[-1] * RPM_TO_RAD_PER_S
    par[K.P_TI] = shift.traction_interruption_s
    par[K.P_RESERVE] = shift.torque_reserve
    par[K.P_SKIP] = 1.0 if shift.skip_gears else 0.0
    par[K.P_EARLY] = 1.0 if shift.early_upshift_active else 0.0
    par[K.P_UP_AFTER_DOWN] = shift.upshift_after_downshift_delay_s
    par[K.P_DOWN_AFTER_UP] = shift.downshift_after_upshift_delay_s
    par[K.P_UP_MIN_ACC] = shift.upshift_min_acceleration_m_per_s2
    par[K.P_START_RESERVE] = shift.start_torque_reserve
    par[K.P_START_SPEED] = shift.start_speed_m_per_s
    par[K.P_START_ACC] = shift.start_acceleration_m_per_s2
    par[K.P_START_MODEL] = START_GEAR_MODELS[shift.start_gear_model]
    par[K.P_MIN_SHIFT] = shift.min_time_between_shifts_s
    par[K.P_LAC_ON] = 1.0 if driver.lac_enabled else 0.0
    par[K.P_LAC_FACTOR] = driver.lac_preview_factor
    par[K.P_LAC_OFFSET] = driver.lac_df_offset
    par[K.P_LAC_SCALING] = driver.lac_df_scaling
    par[K.P_LAC_MIN_V] = driver.lac_min_speed_kmh / 3.6
    par[K.P_LAC_MODEL] = LAC_MODELS[driver.lac_model]
    par[K.P_LAC_DEC] = driver.lac_deceleration_m_per_s2
    par[K.P_OS_MODE] = OVERSPEED_MODES[driver.overspeed_mode]
    par[K.P_OS_MIN_V] = driver.overspeed_min_speed_kmh / 3.6
    par[K.P_OS_OVER] = driver.allowed_overspeed_kmh / 3.6
    par[K.P_OS_UNDER] = driver.underspeed_kmh / 3.6
    par[K.P_RET_TYPE] = rtype
    par[K.P_RET_RATIO] = float(ret.get("ratio", 1.0) or 1.0)
    par[K.P_SS_ON] = 1.0 if driver.stop_start_enabled else 0.0
    par[K.P_SS_DELAY] = driver.stop_start_delay_s
    par[K.P_SS_MIN_TIME] = driver.stop_start_min_time_s
    par[K.P_NGEAR] = ng
    par[K.P_EVENT_ITER] = SHIFT_EVENT_BISECTIONS

    acc_tab = np.asarray(driver.acceleration_limits, float).copy()
    acc_tab[:, 0] /= 3.6
    bv, bd = drv.braking_distance_table(driver.acceleration_limits)
    gears = np.column_stack([ratios, [float(x) if x is not None else K.BIG for x in limits]])
    lm_w, lm_t, lm_l, lm_n = _pack_loss_maps(loss_maps, ng, source)
    pd_, pdn, pu_, pun = _pack_polygons(polygons)
    fl_arr = np.column_stack([fl_n * RPM_TO_RAD_PER_S, fl_t, fl_m, fl_p])
    return SimulationSetup(
        par=par, acc=acc_tab, brk=np.column_stack([bv, bd]), dfv=np.asarray(driver.df_target, float),
        dfd=np.asarray(driver.df_drop, float), cda=np.column_stack([cda_v, cda_a]), fl=fl_arr,
        aux=np.column_stack([aux_n * RPM_TO_RAD_PER_S, aux_p]), gears=gears, lm_w=lm_w, lm_t=lm_t, lm_l=lm_l,
        lm_n=lm_n, ret=ret_arr, pd=pd_, pdn=pdn, pu=pu_, pun=pun, polygons=polygons, total_mass_kg=mass,
        payload_kg=payload, rrc=rrc, shift=shift, driver=driver, auxiliaries=list(auxiliaries),
        info={"n95h_rpm": n95, "idle_speed_rpm": idle_rpm, "axle_ratio": axle, "gear_ratios": ratios,
              "wheel_mass_kg": m_wheels, "vehicle_height_m": vehicle_height_m, "gearbox_type": gtype},
    )

"""Reading the simulation inputs: the vehicle file and the LAB artifacts (never raw component files).

``load_vehicle_inputs`` gathers, for one vehicle, everything :func:`pipeline.sim.core.simulate_vehicle`
needs and raises :class:`~pipeline.errors.InputError` with every problem found (missing metadata, missing
missions in ``whtc_by_mission.parquet``, missing cycles, unknown loadings ...).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import pandas as pd

from ..errors import Collector
from ..provenance import read_artifact as _read_artifact


def read_vehicle(path) -> dict:
    """Validated ``vehicle.yaml`` with schema defaults (``pipeline.io.readers.read_vehicle_yaml``)."""
    from ..io.yamlschema import read_vehicle_yaml

    return read_vehicle_yaml(path)


@dataclass
class VehicleInputs:
    """Loaded inputs of one vehicle."""

    vehicle: dict
    engine: dict
    gearbox: dict
    full_load: object
    fuel_map: object
    loss_maps: dict
    whtc_by_mission: pd.DataFrame
    cycles: dict
    alternator_map: object | None = None
    alternator: dict = field(default_factory=dict)
    alternator_speeds_rpm: np.ndarray | None = None
    paths: dict = field(default_factory=dict)
    #: the WHR unit's tables (:class:`pipeline.models.whr_mission.WhrTables`) when the vehicle declares one
    whr_tables: object | None = None
    #: declaration mode: the plan of :func:`pipeline.declaration.expand.expand_declaration` (its runs carry
    #: their own vehicle settings; ``vehicle`` is then the plan's combined engineering view)
    declaration: object | None = None
    #: loading-independent tables of the loop setup, by the content of their arguments, for the next run of
    #: the vehicle (:func:`pipeline.sim.powertrain.build_setup` ``cache``); shared by copies of these inputs
    setup_cache: dict = field(default_factory=dict, repr=False, compare=False)

    #: mission factors already read, by mission profile, with the table they were read from
    #: (:meth:`mission_factors`; shared by copies of these inputs, valid while their table is the same object)
    factor_cache: dict = field(default_factory=dict, repr=False, compare=False)

    def mission_factors(self, mission_profile: str) -> tuple[float, float, float]:
        """``(correction_factor, cold_hot_balancing_factor, engine_electric_power_w)`` of a mission profile."""
        df = self.whtc_by_mission
        hit = self.factor_cache.get(mission_profile)
        if hit is not None and hit[0] is df:
            return hit[1]
        out = self._read_mission_factors(df, mission_profile)
        self.factor_cache[mission_profile] = (df, out)
        return out

    @staticmethod
    def _read_mission_factors(df: pd.DataFrame, mission_profile: str) -> tuple[float, float, float]:
        i = int(np.flatnonzero(df["mission"].to_numpy() == mission_profile)[0])

        def value(col):
            return float(df[col].to_numpy()[i])

        chb = value("cold_hot_balancing_factor") if "cold_hot_balancing_factor" in df.columns else 1.0
        if not np.isfinite(chb):
            chb = 1.0
        p_el = value("engine_electric_power_kw") * 1000.0 if "engine_electric_power_kw" in df.columns else 0.0
        if not np.isfinite(p_el):
            p_el = 0.0
        return value("correction_factor"), chb, p_el


def load_vehicle_inputs(vehicle_path, fuel_map_path, full_load_path, loss_map_path, whtc_by_mission_path,
                        cycle_paths: Mapping[str, str], alternator_map_path=None, alternator_yaml_path=None,
                        vehicle: dict | None = None, cache: dict | None = None, whr_map_path=None,
                        exhaust_map_path=None) -> VehicleInputs:
    """Read and cross-check all inputs of one vehicle (all violations at once).

    ``cache`` (a dict the caller keeps) holds what was read, by file, for the next vehicle of a batch: the lab
    artifacts and the models built from them are read once per batch, not once per vehicle.  The models are
    not changed by a simulation, so vehicles can share them.
    """
    from ..models.fuel_map import load_fuel_map
    from ..models.full_load import FullLoadCurve
    from ..models.gearbox_loss import load_loss_maps

    def cached(kind, path, load):
        if cache is None:
            return load(path)
        key = (kind, str(path))
        if key not in cache:
            cache[key] = load(path)
        return cache[key]

    read_artifact = lambda path: cached("artifact", path, _read_artifact)  # noqa: E731
    c = Collector()
    veh = vehicle if vehicle is not None else read_vehicle(vehicle_path)
    plan = None
    if veh.get("mode") == "declaration":
        from ..declaration.expand import expand_declaration

        plan = expand_declaration(veh, str(vehicle_path))
        veh = plan.engineering_vehicle()
    fl_df, fl_meta = read_artifact(full_load_path)
    engine = dict(fl_meta.get("engine") or {})
    for key in ("idle_speed_rpm", "inertia_kgm2", "fuel_type"):
        if key not in engine:
            c.add(full_load_path, f"metadata hdv_co2.engine (engine.yaml) must give {key}",
                  column=f"hdv_co2.engine.{key}")
    lm_df, lm_meta = read_artifact(loss_map_path)
    gearbox = dict(lm_meta.get("gearbox") or {})
    for key in ("gear_ratios", "axle_ratio"):
        if key not in gearbox:
            c.add(loss_map_path, f"metadata hdv_co2.gearbox (gearbox.yaml) must give {key}",
                  column=f"hdv_co2.gearbox.{key}")
    whtc, _ = read_artifact(whtc_by_mission_path)
    for col in ("mission", "correction_factor"):
        if col not in whtc.columns:
            c.add(whtc_by_mission_path, f"column {col} present", column=col)
    if plan is not None and plan.declared.get("fuel_type") and "fuel_type" in engine \
            and plan.declared["fuel_type"] != engine["fuel_type"]:
        c.add(str(vehicle_path), f"declared fuel_type is the engine's ({engine['fuel_type']}, {full_load_path})",
              column="fuel_type", value=plan.declared["fuel_type"])
    c.raise_if_any("simulate")
    known = set(whtc["mission"].astype(str))
    cycles = {}
    for m in veh["missions"]:
        if m["mission_profile"] not in known:
            c.add(whtc_by_mission_path, f"a row for mission profile '{m['mission_profile']}' (mission {m['name']})",
                  column="mission")
        if m["cycle"] not in cycle_paths:
            c.add(str(vehicle_path), f"cycle '{m['cycle']}' of mission '{m['name']}' given with --cycle NAME=PATH",
                  column="missions.cycle")
        for ld in m["loadings"]:
            if ld not in veh["loadings"]:
                c.add(str(vehicle_path), f"loading '{ld}' of mission '{m['name']}' defined in loadings",
                      column="missions.loadings")
    for name, path in cycle_paths.items():
        df, meta = read_artifact(path)
        kind = (meta.get("cycle") or {}).get("kind", "distance")
        if kind != "distance":
            c.add(path, "mission cycles are distance-based target-speed cycles (<s>, <v>, <stop>[, <grad>])",
                  value=f"kind={kind}")
            continue
        cycles[name] = df
    c.raise_if_any("simulate")
    full_load = cached("full_load", full_load_path, lambda _: FullLoadCurve.from_frame(fl_df))
    fuel_map = cached("fuel_map", fuel_map_path, load_fuel_map)
    loss_maps = cached("loss_maps", loss_map_path, load_loss_maps)
    alt_map = None
    alt_meta: dict = {}
    alt_speeds = None
    if alternator_map_path:
        from ..models.alternator import AlternatorMap

        adf, ameta = read_artifact(alternator_map_path)
        alt_map = cached("alternator_map", alternator_map_path, lambda _: AlternatorMap.from_frame(adf))
        alt_speeds = np.unique(adf["alternator_speed_rpm"].to_numpy(float))
        alt_meta = dict(ameta.get("alternator") or {})
    if alternator_yaml_path:
        from ..io.readers import read_alternator_yaml

        # validated by its schema; keys the file leaves out keep the auxiliaries model's defaults
        alt_meta.update(cached("alternator_yaml", alternator_yaml_path,
                               lambda p: read_alternator_yaml(p, fill_defaults=False)))
    whr_tables = None
    from ..models.whr_mission import load_whr_tables, whr_declaration

    decl = whr_declaration(veh)
    if decl is not None:
        if not whr_map_path or not exhaust_map_path:
            c.add(str(vehicle_path), "a vehicle with a WHR unit (whr:) is simulated with its whr_map.parquet and "
                                     "the engine's exhaust_map.parquet", column="whr")
            c.raise_if_any("simulate")
        try:
            whr_tables = cached(("whr", json.dumps(decl.as_record(), sort_keys=True)), f"{whr_map_path}|{exhaust_map_path}",
                                lambda _: load_whr_tables(exhaust_map_path, whr_map_path, decl))
        except ValueError as exc:
            c.add(str(exhaust_map_path), str(exc), column="whr")
            c.raise_if_any("simulate")
    paths = {"vehicle": vehicle_path, "fuel_map": fuel_map_path, "full_load": full_load_path,
             "loss_map": loss_map_path, "whtc_by_mission": whtc_by_mission_path}
    paths.update({f"cycle_{k}": v for k, v in cycle_paths.items()})
    if alternator_map_path:
        paths["alternator_map"] = alternator_map_path
    if alternator_yaml_path:
        paths["alternator_yaml"] = alternator_yaml_path
    if whr_tables is not None:
        paths["whr_map"] = whr_map_path
        paths["exhaust_map"] = exhaust_map_path
    return VehicleInputs(veh, engine, gearbox, full_load, fuel_map, loss_maps, whtc, cycles, alt_map, alt_meta,
                         alt_speeds, {k: str(v) for k, v in paths.items() if v is not None}, declaration=plan,
                         whr_tables=whr_tables)

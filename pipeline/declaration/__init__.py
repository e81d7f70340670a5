"""Declaration-mode groundwork: the regulation tables and the decisions taken from declared vehicle data.

The tables are VECTO's declaration data shipped as package data (``pipeline/data/declaration/<version>/``,
versions ``current`` - the default - and ``vecto-3.0.1`` for archived jobs).  From the declared vehicle
data the functions here decide, as the method fixes them:

* :func:`vehicle_group` - HDV group and its missions (segment table);
* :func:`mission_loadings` - low and reference payloads (vecto-3.0.1: empty, reference, full), standard
  body and trailer masses and their air-drag increments;
* :func:`mission_profile_weights` - the regulation's mission-profile weights (never renormalised);
* :func:`auxiliary_powers` and the per-auxiliary functions - generic auxiliary power per technology and
  mission.

See ``docs/declaration-mode.md``.
"""
import importlib

#: Public name -> submodule defining it.  Imported on first use (PEP 562), so that naming a submodule - a
#: rule's code hash, ``pipeline.declaration.expand`` for an engineering vehicle - loads neither pandas nor
#: pandera.
_SOURCES = {
    "auxiliaries": ("AuxiliaryPowers", "ElectricSystemPower", "alternator_efficiency", "auxiliary_powers",
                    "electric_system_power", "fan_power_w", "hvac_power_w", "pneumatic_system_power_w",
                    "pto_transmission_power_w", "steering_pump_power_w"),
    "groups": ("MISSION_CYCLES", "MissionProfileWeights", "MissionSpec", "VehicleGroup", "cross_wind_coefficients",
               "mission_profile_weights", "vehicle_group", "weighting_group"),
    "loadings": ("Loading", "StandardUnit", "mission_loadings", "payload_from_table", "standard_units"),
    "tables": ("DEFAULT_VERSION", "MISSIONS", "VERSIONS", "data_root", "table_path"),
}
_MODULE_OF = {name: mod for mod, names in _SOURCES.items() for name in names}


def __getattr__(name: str):
    if name in _MODULE_OF:
        value = getattr(importlib.import_module(f"{__name__}.{_MODULE_OF[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_MODULE_OF))


__all__ = [
    "AuxiliaryPowers", "DEFAULT_VERSION", "ElectricSystemPower", "Loading", "MISSIONS", "MISSION_CYCLES",
    "MissionProfileWeights", "MissionSpec", "StandardUnit", "VERSIONS", "VehicleGroup", "alternator_efficiency",
    "auxiliary_powers", "cross_wind_coefficients", "data_root", "electric_system_power", "fan_power_w",
    "hvac_power_w", "mission_loadings", "mission_profile_weights", "payload_from_table",
    "pneumatic_system_power_w", "pto_transmission_power_w", "standard_units", "steering_pump_power_w",
    "table_path", "vehicle_group", "weighting_group",
]

"""Readers of the declaration tables shipped in ``pipeline/data/declaration/<version>/``.

The tables are VECTO's declaration data (EUPL-1.2), unmodified; each version folder has a ``MANIFEST.md``
naming its source repository and commit.  Two versions ship:

``current`` (default)
    the tables of a current VECTO (``VectoCore/VectoCore/Resources/Declaration/``): ``SegmentTable.csv``,
    ``Payloads.csv``, ``Body_Trailers_Weights.csv``, ``CO2Standards/MissionProfileWeights.csv``,
    ``VAUX/*.csv``, ``VACC/Truck.vacc``, ``WHTC-Weighting-Factors.csv``, ``FuelTypes.csv`` ...
``vecto-3.0.1``
    the tables VECTO 3.0.1 (2015) read, for archived declaration jobs: ``SegmentTable.csv`` (with the
    standard body/trailer mass and payload per mission), ``VAUX/*.csv``, ``VCDV/parameters.csv`` ...

Every reader decodes the file (UTF-8 with or without byte-order mark, else Windows-1252), drops comment
lines (first non-blank character ``#``) and blank lines, strips the padding of every cell, turns the table
into a frame of canonical columns and validates it with a pandera model (``lazy=True``).  A malformed table
raises :class:`~pipeline.errors.InputError` naming the file, the data row (1-based, comment lines not
counted), the column and the rule broken, listing every problem at once.

Readers are cached per ``(version, root)``: the tables are package data and the readers return frames that
the functions of :mod:`pipeline.declaration` only read.
"""
from __future__ import annotations

import csv
import functools
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Callable, Mapping, Sequence

import pandas as pd
import pandera.pandas as pa
from pandera.typing import Series

from pipeline.errors import Collector, InputError, Violation
from pipeline.io.csvio import read_text
from pipeline.schemas.tables import _df_check, _rule, validate

#: Table versions shipped with the package; ``current`` is the default everywhere.
VERSIONS: tuple[str, ...] = ("current", "vecto-3.0.1")
DEFAULT_VERSION = "current"

#: Mission ids and the header spellings the tables use for them (compared after :func:`header_key`).
MISSION_HEADERS: dict[str, str] = {
    "longhaul": "long_haul",
    "longhaulems": "long_haul_ems",
    "regionaldelivery": "regional_delivery",
    "regionaldeliveryems": "regional_delivery_ems",
    "urbandelivery": "urban_delivery",
    "municipalutility": "municipal_utility",
    "construction": "construction",
    "heavyurban": "heavy_urban",
    "urban": "urban",
    "suburban": "suburban",
    "interurban": "interurban",
    "coach": "coach",
}
#: Missions in the order of VECTO's tables.
MISSIONS: tuple[str, ...] = tuple(dict.fromkeys(MISSION_HEADERS.values()))

#: Tables each version ships (relative paths below its folder).
TABLE_FILES: dict[str, tuple[str, ...]] = {
    "current": (
        "SegmentTable.csv", "Payloads.csv", "Body_Trailers_Weights.csv", "CO2Standards/MissionProfileWeights.csv",
        "WHTC-Weighting-Factors.csv", "FuelTypes.csv", "StandardWeights.csv", "PT1.csv", "VACC/Truck.vacc",
        "VAUX/ALT-Tech.csv", "VAUX/ES-Tech.csv", "VAUX/ES-Tech_Medium.csv", "VAUX/Fan-Tech.csv",
        "VAUX/Fan-Tech-Medium.csv", "VAUX/HVAC-Table.csv", "VAUX/PS-Table.csv", "VAUX/PTO-tech.csv",
        "VAUX/SP-Axles.csv", "VAUX/SP-Table.csv", "VAUX/SP-Tech.csv", "VAUX/Cond-Table.csv",
        "VAUX/FCHV-Cond-Table.csv",
    ),
    "vecto-3.0.1": (
        "SegmentTable.csv", "WHTC-Weighting-Factors.csv", "PT1.csv", "Wheels.csv", "Rims.csv", "VACC/Truck.vacc",
        "VCDV/parameters.csv", "VAUX/ALT-Tech.csv", "VAUX/ES-Tech.csv", "VAUX/Fan-Tech.csv",
        "VAUX/HVAC-Table.csv", "VAUX/PS-Table.csv", "VAUX/SP-Table.csv", "VAUX/SP-Tech.csv",
        "ReferencePayload.csv", "MissionCycles/LongHaul.vdri", "MissionCycles/RegionalDelivery.vdri",
        "MissionCycles/UrbanDelivery.vdri",
    ),
}
#: Mission cycles shipped per version: ``current`` in ``pipeline/data/cycles/`` (also the example's cycles),
#: ``vecto-3.0.1`` in its table folder (``MissionCycles/``).
MISSION_CYCLE_FILES: dict[str, tuple[str, ...]] = {
    "current": ("LongHaul.vdri", "RegionalDelivery.vdri", "UrbanDelivery.vdri"),
    "vecto-3.0.1": ("LongHaul.vdri", "RegionalDelivery.vdri", "UrbanDelivery.vdri"),
}


# ---------------------------------------------------------------------------------------------- paths


def check_version(version: str) -> str:
    """Return ``version`` if it is a shipped table version, else raise :class:`InputError` listing them."""
    if version not in VERSIONS:
        raise InputError(Violation(
            file="declaration tables", column="version",
            rule=f"table version is one of {', '.join(VERSIONS)}", value=repr(version)))
    return version


def data_root(version: str) -> Path:
    """Folder of the package data of one table version (``pipeline/data/declaration/<version>``)."""
    check_version(version)
    return Path(str(resources.files("pipeline") / "data" / "declaration" / version))


def table_path(version: str, name: str, root: str | Path | None = None) -> Path:
    """Path of table ``name`` (e.g. ``"VAUX/Fan-Tech.csv"``) of ``version``; ``root`` overrides the folder.

    Raises :class:`InputError` when the version does not ship that table (e.g. ``Payloads.csv`` for
    ``vecto-3.0.1``, whose segment table carries the payloads itself).
    """
    check_version(version)
    if name not in TABLE_FILES[version]:
        raise version_lacks(version, name)
    base = Path(root) if root is not None else data_root(version)
    return base / name


def mission_cycle_path(version: str, cycle_file: str, source: str = "vehicle") -> Path:
    """Path of the mission cycle ``cycle_file`` (``LongHaul.vdri`` ...) of a table version.

    Raises :class:`InputError` naming ``source`` when the package does not ship that cycle for the version
    (e.g. ``MunicipalUtility.vdri``: groups driving it cannot be declared yet).
    """
    check_version(version)
    if cycle_file not in MISSION_CYCLE_FILES[version]:
        raise InputError(Violation(
            file=source, column="mission cycle",
            rule=f"the mission cycles of the vehicle group are shipped with the package for table version {version} "
                 f"({', '.join(MISSION_CYCLE_FILES[version])})", value=cycle_file))
    if version == "current":
        return Path(str(resources.files("pipeline") / "data" / "cycles" / cycle_file))
    return data_root(version) / "MissionCycles" / cycle_file


def version_lacks(version: str, what: str, hint: str = "") -> InputError:
    """Error for a table, column or rule that a table version does not have."""
    rule = f"declaration tables '{version}' define {what}"
    if hint:
        rule += f" ({hint})"
    return InputError(Violation(file=f"declaration tables {version}", rule=rule, value="not in this version"))


# ---------------------------------------------------------------------------------------------- CSV


def header_key(text: str) -> str:
    """Header compared by its letters and digits only, lower case: ``'Urban  Delivery'`` -> ``'urbandelivery'``.

    >>> header_key("Cross Wind Correction - Long haul")
    'crosswindcorrectionlonghaul'
    """
    return re.sub(r"[^a-z0-9]", "", text.lower())


def mission_of(header: str) -> str | None:
    """Mission id of a table header (``'Long Haul'`` -> ``'long_haul'``), None for other columns."""
    return MISSION_HEADERS.get(header_key(header))


@dataclass(frozen=True)
class RawTable:
    """A declaration CSV as text cells: header, data rows (stripped cells) and their 1-based row numbers."""

    path: Path
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    numbers: tuple[int, ...]

    @property
    def file(self) -> str:
        return str(self.path)

    def column(self, header: str) -> int | None:
        """Index of the column whose :func:`header_key` equals that of ``header``."""
        key = header_key(header)
        for i, h in enumerate(self.header):
            if header_key(h) == key:
                return i
        return None

    def cell(self, row: tuple[str, ...], index: int) -> str:
        return row[index] if index < len(row) else ""


def read_raw(path: str | Path) -> RawTable:
    """Read a declaration CSV into text cells (comment and blank lines dropped, cells stripped)."""
    text, _info = read_text(path)
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    if not lines:
        raise InputError(Violation(file=str(path), rule="table has a header line"))
    parsed = [tuple(c.strip() for c in cells) for cells in csv.reader(lines, skipinitialspace=False)]
    header, body = parsed[0], parsed[1:]
    if not body:
        raise InputError(Violation(file=str(path), rule="table has at least one data row"))
    return RawTable(Path(path), header, tuple(body), tuple(range(1, len(body) + 1)))


def parse_float(text: str) -> float | None:
    """Number of a cell, None when the cell is not a plain number."""
    try:
        return float(text)
    except ValueError:
        return None


def _numbers_or_violation(raw: RawTable, col: int, rule: str, collector: Collector,
                          allow: Callable[[str], bool] = lambda s: False) -> list[float | None]:
    """Numbers of one column; cells that are neither a number nor ``allow``-ed are reported."""
    out: list[float | None] = []
    for n, row in zip(raw.numbers, raw.rows):
        cell = raw.cell(row, col)
        value = parse_float(cell)
        if value is None and not allow(cell):
            collector.add(raw.file, rule, column=raw.header[col], rows=[n], value=repr(cell))
        out.append(value)
    return out


def finish_table(frame: pd.DataFrame, model: type[pa.DataFrameModel], raw: RawTable, collector: Collector,
            labels: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Validate ``frame`` with ``model`` and raise every violation found (reader's and pandera's) at once.

    Cells the reader already reported (not a number) are not reported again as empty."""
    labels = dict(labels or {})
    by_header = {h: k for k, h in labels.items()}
    skip = [(r, by_header.get(v.column, v.column)) for v in collector.violations for r in v.rows]
    for v in validate(frame, model, raw.file, skip_cells=skip, labels=labels):
        collector.violations.append(v)
    collector.raise_if_any(context=f"declaration table {raw.path.name}")
    return frame


# ---------------------------------------------------------------------------------------------- models


def _unit(unit: str, description: str) -> dict:
    return {"unit": unit, "description": description}


class SegmentKeyTable(pa.DataFrameModel):
    """Row keys of ``SegmentTable.csv``: validity flag, category, axle configuration, TPMLM range, group."""

    valid: Series[int] = pa.Field(isin=[0, 1], metadata=_unit("-", "1 = simulated in declaration mode"))
    vehicle_category: Series[str] = pa.Field(str_matches=r"^[A-Za-z]+$", metadata=_unit("-", "vehicle category"))
    axle_configuration: Series[str] = pa.Field(str_matches=r"^\d+x\d+$", metadata=_unit("-", "axle configuration"))
    tpmlm_min_t: Series[float] = pa.Field(ge=0, le=100, metadata=_unit("t", "TPMLM lower bound (exclusive)"))
    tpmlm_max_t: Series[float] = pa.Field(gt=0, le=100, metadata=_unit("t", "TPMLM upper bound (inclusive)"))
    group: Series[str] = pa.Field(str_matches=r"^[A-Za-z0-9-]+$", metadata=_unit("-", "HDV group"))

    class Config:
        strict = True
        name = "segment table"

    @_df_check(_rule("GVW_Min < GVW_Max", "tpmlm_min_t", lambda df: df["tpmlm_min_t"].astype(str)
                     + " >= " + df["tpmlm_max_t"].astype(str)))
    def _range(cls, df):
        lo, hi = df["tpmlm_min_t"], df["tpmlm_max_t"]
        return lo.isna() | hi.isna() | (lo < hi)


class PayloadsTable(pa.DataFrameModel):
    """``Payloads.csv``: payload at 10 %, 50 % and 75 % as a function of the gross vehicle weight."""

    gvw_kg: Series[float] = pa.Field(gt=0, le=100000, unique=True, metadata=_unit("kg", "gross vehicle weight"))
    payload_10_kg: Series[float] = pa.Field(ge=0, le=60000, metadata=_unit("kg", "10 % payload"))
    payload_50_kg: Series[float] = pa.Field(ge=0, le=60000, metadata=_unit("kg", "50 % payload"))
    payload_75_kg: Series[float] = pa.Field(ge=0, le=60000, metadata=_unit("kg", "75 % payload"))

    class Config:
        strict = True
        name = "payloads"

    @_df_check(_rule("Gross Vehicle Weight strictly increasing", "gvw_kg"))
    def _incr(cls, df):
        d = df["gvw_kg"].diff()
        return d.isna() | (d > 0)

    @_df_check(_rule("Payload 10% <= Payload 50% <= Payload 75%", "payload_50_kg"))
    def _order(cls, df):
        return (df["payload_10_kg"] <= df["payload_50_kg"]) & (df["payload_50_kg"] <= df["payload_75_kg"])


class BodyTrailerTable(pa.DataFrameModel):
    """``Body_Trailers_Weights.csv``: standard bodies and trailers (mass, ΔCdxA, axles, volume)."""

    name: Series[str] = pa.Field(unique=True, str_matches=r"^[A-Za-z0-9-]+$", metadata=_unit("-", "body/trailer"))
    curb_mass_kg: Series[float] = pa.Field(ge=0, le=20000, metadata=_unit("kg", "curb mass"))
    max_gross_mass_kg: Series[float] = pa.Field(ge=0, le=60000, nullable=True, metadata=_unit("kg", "max gross mass"))
    delta_cdxa_first_m2: Series[float] = pa.Field(ge=0, le=10, nullable=True,
                                                  metadata=_unit("m²", "ΔCdxA as first trailer"))
    delta_cdxa_second_m2: Series[float] = pa.Field(ge=0, le=10, nullable=True,
                                                   metadata=_unit("m²", "ΔCdxA as second+ trailer (EMS)"))
    axle_count: Series[int] = pa.Field(ge=0, le=6, metadata=_unit("-", "number of axles"))
    wheels: Series[str] = pa.Field(nullable=True, metadata=_unit("-", "tyre dimension"))
    cargo_volume_m3: Series[float] = pa.Field(ge=0, le=200, metadata=_unit("m³", "cargo volume"))

    class Config:
        strict = True
        name = "body and trailer weights"


class WeightsTable(pa.DataFrameModel):
    """``MissionProfileWeights.csv`` in long form: weight of each mission × loading per weighting group."""

    weighting_group: Series[str] = pa.Field(metadata=_unit("-", "weighting (sub-)group"))
    mission: Series[str] = pa.Field(isin=list(MISSIONS), metadata=_unit("-", "mission"))
    loading: Series[str] = pa.Field(isin=["low", "reference"], metadata=_unit("-", "loading"))
    weight: Series[float] = pa.Field(ge=0, le=1, metadata=_unit("-", "mission-profile weight"))

    class Config:
        strict = True
        name = "mission profile weights"
        unique = ["weighting_group", "mission", "loading"]

    @_df_check(_rule("weights of each weighting group sum to 1", "weighting_group", lambda df: ", ".join(
        f"{g}: {w:.6g}" for g, w in df.groupby("weighting_group", sort=False)["weight"].sum().items()
        if abs(w - 1.0) > 1e-9)))
    def _sum(cls, df):
        total = df.groupby("weighting_group")["weight"].transform("sum")
        return (total - 1.0).abs() <= 1e-9


class AuxPowerTable(pa.DataFrameModel):
    """A VAUX table in long form: key (technology, group or group/share), mission, power [W]."""

    key: Series[str] = pa.Field(metadata=_unit("-", "technology or group"))
    mission: Series[str] = pa.Field(isin=list(MISSIONS), metadata=_unit("-", "mission"))
    power_w: Series[float] = pa.Field(ge=-2000, le=10000, metadata=_unit("W", "power demand"))

    class Config:
        strict = True
        name = "auxiliary power"
        unique = ["key", "mission"]


class _KeyColumnTable(pa.DataFrameModel):
    """Long form of a VAUX table of numbers: key (technology, group, steered axle), column (mission, share)."""

    key: Series[str] = pa.Field(metadata=_unit("-", "technology, group or steered axle"))
    column: Series[str] = pa.Field(metadata=_unit("-", "mission or share"))

    class Config:
        strict = True
        unique = ["key", "column"]


class FactorTable(_KeyColumnTable):
    """A VAUX table of dimensionless factors (``SP-Tech.csv``, ``ALT-Tech.csv``): factor [-]."""

    factor: Series[float] = pa.Field(ge=0, le=10, metadata=_unit("-", "factor"))

    class Config(_KeyColumnTable.Config):
        name = "auxiliary factors"


class PercentTable(_KeyColumnTable):
    """A VAUX table of percentages (``SP-Axles.csv``): percent [%]."""

    percent: Series[float] = pa.Field(ge=0, le=100, metadata=_unit("%", "percentage"))

    class Config(_KeyColumnTable.Config):
        name = "auxiliary percentages"


class CrossWindTable(pa.DataFrameModel):
    """``VCDV/parameters.csv``: cross-wind correction coefficients per vehicle configuration."""

    configuration: Series[str] = pa.Field(unique=True, metadata=_unit("-", "vehicle configuration"))
    a1: Series[float] = pa.Field(ge=-1, le=1, metadata=_unit("-", "coefficient a1"))
    a2: Series[float] = pa.Field(ge=-1, le=1, metadata=_unit("-", "coefficient a2"))
    a3: Series[float] = pa.Field(ge=-1, le=1, metadata=_unit("-", "coefficient a3"))

    class Config:
        strict = True
        name = "cross-wind correction parameters"


class ReferencePayloadTable(pa.DataFrameModel):
    """``ReferencePayload.csv`` (vecto-3.0.1): reference payload = slope · TPMLM + offset, per mission."""

    mission: Series[str] = pa.Field(isin=list(MISSIONS), unique=True, metadata=_unit("-", "mission"))
    slope_kg_per_kg: Series[float] = pa.Field(gt=0, le=1, metadata=_unit("kg/kg", "payload per kg TPMLM"))
    offset_kg: Series[float] = pa.Field(ge=-10000, le=10000, metadata=_unit("kg", "payload offset"))

    class Config:
        strict = True
        name = "reference payload function"


# ---------------------------------------------------------------------------------------------- readers


@dataclass(frozen=True)
class SegmentTable:
    """Segment table of one version: validated keys plus every row's cells by :func:`header_key`."""

    version: str
    file: str
    keys: pd.DataFrame
    cells: tuple[dict[str, str], ...]
    headers: dict[str, str]


@functools.lru_cache(maxsize=None)
def read_segment_table(version: str = DEFAULT_VERSION, root: str | None = None) -> SegmentTable:
    """Read ``SegmentTable.csv`` of ``version``.

    Columns used as keys: ``Valid``, ``Vehicle Category``, ``Axle Conf.``, ``GVW_Min``, ``GVW_Max`` [t],
    ``HDV class``; every other cell is kept as text under its :func:`header_key`, interpreted by
    :mod:`pipeline.declaration.groups`.  The commented row ``## 0`` of the current table (group 0) is a
    comment line and not read.
    """
    raw = read_raw(table_path(version, "SegmentTable.csv", root))
    c = Collector()
    need = {"valid": "Valid", "vehicle_category": "Vehicle Category", "axle_configuration": "Axle Conf.",
            "tpmlm_min_t": "GVW_Min", "tpmlm_max_t": "GVW_Max", "group": "HDV class"}
    idx = {k: raw.column(h) for k, h in need.items()}
    for k, i in idx.items():
        if i is None:
            c.add(raw.file, "required column present", column=need[k])
    c.raise_if_any(context="declaration table SegmentTable.csv")
    valid = _numbers_or_violation(raw, idx["valid"], "Valid is 0 or 1", c)
    lo = _numbers_or_violation(raw, idx["tpmlm_min_t"], "GVW_Min is a number [t]", c)
    hi = _numbers_or_violation(raw, idx["tpmlm_max_t"], "GVW_Max is a number [t]", c)
    frame = pd.DataFrame({
        "valid": [int(v) if v is not None and float(v).is_integer() else -1 for v in valid],
        "vehicle_category": [raw.cell(r, idx["vehicle_category"]) for r in raw.rows],
        "axle_configuration": [raw.cell(r, idx["axle_configuration"]) for r in raw.rows],
        "tpmlm_min_t": lo, "tpmlm_max_t": hi,
        "group": [raw.cell(r, idx["group"]) for r in raw.rows],
    }, index=list(raw.numbers))
    frame[["tpmlm_min_t", "tpmlm_max_t"]] = frame[["tpmlm_min_t", "tpmlm_max_t"]].astype(float)
    labels = {k: need[k] for k in need}
    finish_table(frame, SegmentKeyTable, raw, c, labels)
    headers = {header_key(h): h for h in raw.header}
    cells = tuple({header_key(h): raw.cell(r, i) for i, h in enumerate(raw.header)} for r in raw.rows)
    return SegmentTable(version, raw.file, frame, cells, headers)


@functools.lru_cache(maxsize=None)
def read_payloads(version: str = DEFAULT_VERSION, root: str | None = None) -> pd.DataFrame:
    """Read ``Payloads.csv`` (current only): ``gvw_kg, payload_10_kg, payload_50_kg, payload_75_kg``."""
    raw = read_raw(table_path(version, "Payloads.csv", root))
    return _numeric_frame(raw, {
        "gvw_kg": "Gross Vehicle Weight", "payload_10_kg": "Payload 10%", "payload_50_kg": "Payload 50%",
        "payload_75_kg": "Payload 75%"}, PayloadsTable)


def _numeric_frame(raw: RawTable, columns: Mapping[str, str], model, text: Sequence[str] = ()) -> pd.DataFrame:
    """Frame of the named columns (numbers, except those in ``text``) validated with ``model``."""
    c = Collector()
    idx = {k: raw.column(h) for k, h in columns.items()}
    for k, i in idx.items():
        if i is None:
            c.add(raw.file, "required column present", column=columns[k])
    c.raise_if_any(context=f"declaration table {raw.path.name}")
    data = {}
    for k, i in idx.items():
        if k in text:
            data[k] = [raw.cell(r, i) for r in raw.rows]
        else:
            data[k] = _numbers_or_violation(raw, i, f"{raw.header[i]} is a number", c)
    frame = pd.DataFrame(data, index=list(raw.numbers))
    for k in idx:
        if k not in text:
            frame[k] = frame[k].astype(float)
    return finish_table(frame, model, raw, c, columns)


@functools.lru_cache(maxsize=None)
def read_body_trailers(version: str = DEFAULT_VERSION, root: str | None = None) -> pd.DataFrame:
    """Read ``Body_Trailers_Weights.csv`` (current only), indexed by file row, with ``name`` unique.

    ``delta CdxA`` cells are ``first`` or ``first/second`` (first trailer / second or further trailer of an
    EMS combination); a single value applies to both positions; ``-`` means none given.
    """
    raw = read_raw(table_path(version, "Body_Trailers_Weights.csv", root))
    c = Collector()
    cols = {"name": "name", "curb_mass_kg": "curb mass", "max_gross_mass_kg": "max gross mass",
            "delta_cdxa": "delta CdxA for trailer operation in long haul", "axle_count": "Axle count",
            "wheels": "Wheels", "cargo_volume_m3": "cargo volume"}
    idx = {k: raw.column(h) for k, h in cols.items()}
    for k, i in idx.items():
        if i is None:
            c.add(raw.file, "required column present", column=cols[k])
    c.raise_if_any(context="declaration table Body_Trailers_Weights.csv")
    dash = lambda s: s in ("-", "")  # noqa: E731 - "no value" cells
    first, second = [], []
    for n, r in zip(raw.numbers, raw.rows):
        cell = raw.cell(r, idx["delta_cdxa"])
        parts = [] if dash(cell) else cell.split("/")
        vals = [parse_float(p) for p in parts]
        if parts and (len(parts) > 2 or any(v is None for v in vals)):
            c.add(raw.file, "delta CdxA is '-', a number or 'first/second' numbers [m²]",
                  column=raw.header[idx["delta_cdxa"]], rows=[n], value=repr(cell))
            vals = [None, None]
        first.append(vals[0] if vals else None)
        second.append((vals[1] if len(vals) > 1 else vals[0]) if vals else None)
    frame = pd.DataFrame({
        "name": [raw.cell(r, idx["name"]) for r in raw.rows],
        "curb_mass_kg": _numbers_or_violation(raw, idx["curb_mass_kg"], "curb mass is a number [kg]", c),
        "max_gross_mass_kg": _numbers_or_violation(raw, idx["max_gross_mass_kg"],
                                                   "max gross mass is '-' or a number [kg]", c, dash),
        "delta_cdxa_first_m2": first, "delta_cdxa_second_m2": second,
        "axle_count": _numbers_or_violation(raw, idx["axle_count"], "Axle count is a whole number", c),
        "wheels": [raw.cell(r, idx["wheels"]) or None for r in raw.rows],
        "cargo_volume_m3": _numbers_or_violation(raw, idx["cargo_volume_m3"], "cargo volume is a number [m³]", c),
    }, index=list(raw.numbers))
    for k in ("curb_mass_kg", "max_gross_mass_kg", "delta_cdxa_first_m2", "delta_cdxa_second_m2",
              "cargo_volume_m3"):
        frame[k] = frame[k].astype(float)
    frame["axle_count"] = frame["axle_count"].fillna(-1).astype(int)
    return finish_table(frame, BodyTrailerTable, raw, c)


@functools.lru_cache(maxsize=None)
def read_mission_profile_weights(version: str = DEFAULT_VERSION, root: str | None = None) -> pd.DataFrame:
    """Read ``CO2Standards/MissionProfileWeights.csv`` (current only) in long form.

    Each cell is ``low/reference`` (the weights of the low and the reference loading of that mission);
    columns are missions (``LongHaul``, ``LongHaul EMS``, ``Regional Delivery`` ...).  Returns
    ``weighting_group, mission, loading, weight``; the weights of a group must sum to 1.
    """
    raw = read_raw(table_path(version, "CO2Standards/MissionProfileWeights.csv", root))
    c = Collector()
    missions = {i: mission_of(h) for i, h in enumerate(raw.header) if i > 0}
    for i, m in missions.items():
        if m is None:
            c.add(raw.file, f"column is a mission ({', '.join(MISSIONS)})", column=raw.header[i])
    rows: list[dict] = []
    index: list[int] = []
    for n, r in zip(raw.numbers, raw.rows):
        for i, m in missions.items():
            if m is None:
                continue
            cell = raw.cell(r, i)
            parts = [parse_float(p) for p in cell.split("/")]
            if len(parts) != 2 or any(p is None for p in parts):
                c.add(raw.file, "weight cell is 'low/reference' numbers", column=raw.header[i], rows=[n],
                      value=repr(cell))
                continue
            for loading, w in zip(("low", "reference"), parts):
                rows.append({"weighting_group": raw.cell(r, 0), "mission": m, "loading": loading, "weight": w})
                index.append(n)
    frame = pd.DataFrame(rows, index=index, columns=["weighting_group", "mission", "loading", "weight"])
    frame["weight"] = frame["weight"].astype(float)
    return finish_table(frame, WeightsTable, raw, c)


def read_mission_matrix(raw: RawTable, model, value: str, key_column: int = 0,
                        parse: Callable[[str], float | None] = parse_float,
                        skip: Callable[[str], bool] = lambda s: False,
                        rule: str = "cell is a number") -> pd.DataFrame:
    """Long form of a table whose columns are missions: ``key, mission, <value>``.

    Columns that are not missions (e.g. ``fully electric``, ``conventional``, ``Long Haul_el``) are ignored.
    Cells for which ``skip`` is true (empty, ``-``, ``n.a.``) are left out; other cells must ``parse``.
    """
    c = Collector()
    missions = {i: mission_of(h) for i, h in enumerate(raw.header) if i != key_column and mission_of(h)}
    if not missions:
        c.add(raw.file, "table has mission columns", value=", ".join(raw.header))
    rows, index = [], []
    for n, r in zip(raw.numbers, raw.rows):
        for i, m in missions.items():
            cell = raw.cell(r, i)
            if skip(cell):
                continue
            v = parse(cell)
            if v is None:
                c.add(raw.file, rule, column=raw.header[i], rows=[n], value=repr(cell))
                continue
            rows.append({"key": raw.cell(r, key_column), "mission": m, value: v})
            index.append(n)
    frame = pd.DataFrame(rows, index=index, columns=["key", "mission", value])
    frame[value] = frame[value].astype(float)
    if "column" in model.to_schema().columns:
        frame = frame.rename(columns={"mission": "column"})
    return finish_table(frame, model, raw, c)


@functools.lru_cache(maxsize=None)
def read_raw_table(version: str, name: str, root: str | None = None) -> RawTable:
    """Cached :func:`read_raw` of table ``name`` of ``version``."""
    return read_raw(table_path(version, name, root))


@functools.lru_cache(maxsize=None)
def read_cross_wind_parameters(version: str = "vecto-3.0.1", root: str | None = None) -> pd.DataFrame:
    """Read ``VCDV/parameters.csv`` (vecto-3.0.1 only): ``configuration, a1, a2, a3``."""
    raw = read_raw(table_path(version, "VCDV/parameters.csv", root))
    return _numeric_frame(raw, {"configuration": "Parameters", "a1": "a1", "a2": "a2", "a3": "a3"},
                          CrossWindTable, text=("configuration",))


@functools.lru_cache(maxsize=None)
def read_reference_payload(version: str = "vecto-3.0.1", root: str | None = None) -> pd.DataFrame:
    """Read ``ReferencePayload.csv`` (vecto-3.0.1 only): the ``f`` payload of its segment table."""
    raw = read_raw(table_path(version, "ReferencePayload.csv", root))
    return _numeric_frame(raw, {"mission": "mission", "slope_kg_per_kg": "slope [kg/kg]",
                                "offset_kg": "offset [kg]"}, ReferencePayloadTable, text=("mission",))

"""Import a VECTO engineering job into an ``inputs/`` folder.

``python -m pipeline import-vecto JOB.vecto --to DIR`` reads a VECTO engineering job (``.vecto`` JSON) and
every file it references (``.vveh``, ``.veng``, ``.vgbx`` JSON; ``.vmap``, ``.vfld``, ``.vtlm``, ``.vacc``,
``.vrlm``, ``.vdri`` VECTO-CSV) and writes the layout of ``docs/architecture.md`` below ``DIR``::

    DIR/engines/<engine>/engine.yaml, fuel_map.vmap, full_load.vfld        (maps copied byte-identical)
    DIR/gearboxes/<gearbox>/gearbox.yaml, gear_<n>.vtlm, axle.vtlm           (or a generated loss_tests.csv)
    DIR/cycles/<cycle>.vdri                                                   (copied byte-identical)
    DIR/vehicles/<job>.yaml                                                   (vehicle + driver + missions)
    DIR/IMPORT.md, DIR/import_log.json                                        (source -> target of every file)

Rules (see ``docs/vecto-import.md`` for the full key-by-key mapping):

* Referenced paths are resolved relative to the file that references them (VECTO convention, user manual
  "Relative File Paths" of the job/vehicle/engine/gearbox editors); Windows backslashes are accepted,
  names are matched case-insensitively when the exact spelling is absent (files written on Windows).
  A file not found there is looked up by name in each ``--search-dir``; ``--substitute NAME=PATH`` supplies a
  stand-in. Every file still missing is reported at once, naming the job, the referencing file and key.
* A setting that VECTO's engineering mode uses but this pipeline has no key for (torque converter, AT
  gearboxes, PTO, angledrive, advanced auxiliaries, user shift polygons, ...) fails with a "not supported
  yet" violation naming the key. Settings with a key (eco-roll mode, stop/start) are carried over even
  where the simulator does not model them yet. Declaration-only or informational keys are listed as notes.
* Nothing is written unless the whole job converts; bad input raises :class:`~pipeline.errors.InputError`
  with all violations.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any, Iterable, Mapping

import yaml

from .errors import Collector, InputError, Violation
from .provenance import write_text_atomic

#: Values VECTO writes for "no file".
NO_FILE = ("", "<NOFILE>")
#: Values VECTO writes for "no shift polygon" in a gear (``"-"`` in VECTO 2.x/3.0 gearbox files).
NO_SHIFT_POLYGON = ("-",)

#: Keys the importer writes only once the schemas in ``schemas/`` define them (requested from the lead, issue
#: #3 §4); until then the value is listed in IMPORT.md as not carried over.
#: ``{schema file: {(path of the parent object in the YAML): {key: proposed JSON Schema}}}``.
PENDING_SCHEMA_KEYS: dict[str, dict[tuple[str, ...], dict[str, Any]]] = {
    "vehicle.schema.yaml": {
        ("shift",): {
            "min_shift_time_s": {
                "type": "number", "minimum": 0,
                "description": "minimum time between two gear shifts (VECTO ShiftTime)",
            },
        },
    },
}


def schema_has_key(schema_file: str, parent: tuple[str, ...], key: str) -> bool:
    """True when ``schemas/<schema_file>`` defines ``key`` below the YAML object ``parent``."""
    from .schemas import schema_path

    node = yaml.safe_load(schema_path(schema_file).read_text(encoding="utf-8"))
    for part in parent:
        node = (node.get("properties") or {}).get(part) or {}
    return key in (node.get("properties") or {})


#: Mission profile guessed from a cycle name: normalised name fragment -> mission id (docs/architecture.md).
MISSION_PROFILE_PATTERNS: dict[str, str] = {
    "longhaul": "long-haul",
    "regionaldelivery": "regional-delivery",
    "urbandelivery": "urban-delivery",
    "municipalutility": "municipal-utility",
    "construction": "construction",
    "citybus": "citybus",
    "interurban": "interurban",
    "coach": "coach",
}
MISSION_PROFILES = tuple(sorted(set(MISSION_PROFILE_PATTERNS.values())))

#: VECTO vehicle category (VehCat) -> schemas/vehicle.schema.yaml category.
VEHICLE_CATEGORIES = {"rigidtruck": "rigid-truck", "tractor": "tractor", "citybus": "citybus",
                      "coach": "coach", "van": "van"}

#: VECTO cross-wind correction mode (CdCorrMode) -> cross_wind_correction (Vehicle_CrossWindCorrection.md).
CROSS_WIND_MODES = {"off": "none", "none": "none", "cdofvdecl": "vecto-speed-dependent",
                    "cdofveng": "user-speed-dependent", "cdofbeta": "user-beta-dependent",
                    "vairandbeta": "user-beta-dependent"}
#: Columns of the CdCorrFile per mode: .vcdv ``v_veh [km/h], Cd [-]`` (VCDV.md), .vcdb
#: ``beta [°], delta CdA [m^2]`` (VCDB.md).
CROSS_WIND_FILE_COLUMNS = {"user-speed-dependent": {"x": ("v_veh", "v"), "y": ("cd",)},
                           "user-beta-dependent": {"x": ("beta",), "y": ("delta cda", "delta")}}
#: Cross-wind coefficient sets selectable for CdofVdecl (``--cross-wind-coefficients``): current VECTO
#: declaration data, or VECTO 3.0.1's for jobs declared with that release.
CROSS_WIND_COEFFICIENTS = {"current": "vecto-speed-dependent", "vecto-3.0.1": "vecto-3.0.1-speed-dependent"}

#: VECTO OverSpeedEcoRoll.Mode -> driver.overspeed.mode.
OVERSPEED_MODES = {"off": "off", "none": "off", "overspeed": "overspeed", "ecoroll": "eco-roll"}

#: VECTO GearboxType (string or the enum's integer) -> gearbox.yaml type; None = not supported yet.
GEARBOX_TYPES = {"mt": "MT", "0": "MT", "amt": "AMT", "1": "AMT",
                 "atserial": None, "ats": None, "2": None, "atpowersplit": None, "atp": None, "3": None,
                 "at": None, "custom": None, "dct": None, "apt": None, "aptn": None, "ihpc": None}

#: VECTO fuel type -> engine.yaml fuel_type (FuelTypes.csv of VECTO's declaration data).
FUEL_TYPES = {"dieselci": "diesel", "diesel": "diesel", "ethanolci": "ethanol", "ethanolpi": "ethanol",
              "petrolpi": "gasoline", "petrol": "gasoline", "gasoline": "gasoline", "lpgpi": "lpg",
              "lpg": "lpg"}

#: VECTO retarder type -> retarder.type ("none-included" = losses included in the transmission maps).
RETARDER_TYPES = {"none": "none", "": "none", "primary": "primary", "transmissioninputretarder": "primary",
                  "secondary": "secondary", "transmissionoutputretarder": "secondary",
                  "lossesincludedintransmission": "none-included", "included": "none-included"}


# ----------------------------------------------------------------------------------------------------------
# Small pure helpers


def sanitize_id(name: str) -> str:
    """Turn a VECTO file stem into an id matching ``^[A-Za-z0-9-]+$``.

    Spaces, underscores, dots and any other character outside ``[A-Za-z0-9-]`` become ``-``; runs of ``-``
    collapse and leading/trailing ``-`` are dropped.

    >>> sanitize_id("Engine_325kW_12.7l")
    'Engine-325kW-12-7l'
    >>> sanitize_id("12t Delivery Truck")
    '12t-Delivery-Truck'
    """
    out = re.sub(r"[^A-Za-z0-9-]+", "-", name)
    out = re.sub(r"-{2,}", "-", out).strip("-")
    return out


def _norm(text: str) -> str:
    return re.sub(r"[^a-z0-9]", "", str(text).lower())


def guess_mission_profile(cycle_name: str) -> str | None:
    """Mission profile id from a cycle name, or ``None`` when no (or more than one) profile matches.

    The name is lower-cased and stripped of everything but letters and digits, then searched for the
    fragments of :data:`MISSION_PROFILE_PATTERNS` (``Long_Haul`` -> ``long-haul``, ``RegionalDelivery``
    -> ``regional-delivery``, ``Urban_Delivery`` -> ``urban-delivery``, ...).

    >>> guess_mission_profile("Long_Haul.vdri")
    'long-haul'
    >>> guess_mission_profile("my_test_track") is None
    True
    """
    stem = str(PurePosixPath(str(cycle_name).replace("\\", "/")).name)
    if stem.lower().endswith(".vdri"):
        stem = stem[: -len(".vdri")]
    key = _norm(stem)
    hits = {profile for frag, profile in MISSION_PROFILE_PATTERNS.items() if frag in key}
    return hits.pop() if len(hits) == 1 else None


def rated_point(speed_rpm: Iterable[float], max_torque_nm: Iterable[float]) -> tuple[float, float]:
    """Rated power and rated speed of a full-load curve.

    VECTO derives the rated point from the full-load curve (user manual, Engine Editor: "rated power ...
    is derived from the full-load curve"): the maximum of P = T_max(n)·ω, ω = 2π·n/60, with T_max
    interpolated linearly between the curve's points. On a segment with slope k the power is quadratic in
    n, so its maximum is at an end point or at the vertex n* = (k·n0 − T0)/(2k) when k < 0.

    Parameters
    ----------
    speed_rpm : iterable of float
        Engine speeds of the curve, strictly increasing. [rpm]
    max_torque_nm : iterable of float
        Full-load torque at those speeds. [N·m]

    Returns
    -------
    (rated_power_kw, rated_speed_rpm) : tuple of float
        Maximum power [kW] and the speed where it occurs [rpm].
    """
    n = [float(v) for v in speed_rpm]
    t = [float(v) for v in max_torque_nm]
    if len(n) != len(t) or len(n) < 2:
        raise ValueError("full-load curve needs at least two (speed, torque) points")

    def power_w(speed: float, torque: float) -> float:
        return torque * speed * 2.0 * math.pi / 60.0

    best = max(((power_w(ni, ti), ni) for ni, ti in zip(n, t)), key=lambda pn: pn[0])
    for (n0, t0), (n1, t1) in zip(zip(n, t), zip(n[1:], t[1:])):
        if n1 <= n0:
            raise ValueError("full-load speeds must increase strictly")
        k = (t1 - t0) / (n1 - n0)
        if k < 0:
            n_star = (k * n0 - t0) / (2.0 * k)
            if n0 < n_star < n1:
                p = power_w(n_star, t0 + k * (n_star - n0))
                if p > best[0]:
                    best = (p, n_star)
    return best[0] / 1000.0, best[1]


def constant_efficiency_torque_loss(efficiency: float, input_torque_nm: float) -> float:
    """Torque loss of a transmission stage given a constant efficiency instead of a loss map.

    VECTO's transmission model is T_out = (T_in − T_loss)·r with a torque loss that is always positive
    and counted on the input side (user manual, "Transmission Losses" and "Transmission Loss Map
    (.vtlm)"); a constant efficiency η (engineering mode only, Gearbox Editor "Loss Map or Efficiency")
    is the load-proportional part of VECTO's generic loss formula, T_loss = (1 − η)·|T_in|, for drive and
    drag torque alike.

    Parameters
    ----------
    efficiency : float
        Constant efficiency, 0 < η ≤ 1. [-]
    input_torque_nm : float
        Input (engine-side) torque. [N·m]

    Returns
    -------
    float
        Torque loss, ≥ 0. [N·m]

    >>> round(constant_efficiency_torque_loss(0.98, -1000.0), 6)
    20.0
    """
    if not 0.0 < efficiency <= 1.0:
        raise ValueError(f"efficiency must be in (0, 1], got {efficiency}")
    return (1.0 - efficiency) * abs(float(input_torque_nm))


def constant_efficiency_loss_rows(gear: int, efficiency: float, max_speed_rpm: float,
                                  max_torque_nm: float, n_speeds: int = 5, n_torques: int = 11
                                  ) -> list[tuple[int, float, float, float]]:
    """Loss-test rows ``(gear, input_speed_rpm, input_torque_nm, torque_loss_nm)`` for a constant efficiency.

    A regular grid from 0 to ``max_speed_rpm`` and from −``max_torque_nm`` to +``max_torque_nm`` (torque
    count odd, so T = 0 is a node and the kink of |T_in| is represented exactly; the loss is linear in
    |T_in| between nodes, so bilinear interpolation reproduces it exactly inside the grid).
    """
    if n_torques % 2 == 0:
        n_torques += 1
    speeds = [max_speed_rpm * i / (n_speeds - 1) for i in range(n_speeds)]
    torques = [max_torque_nm * (2.0 * j / (n_torques - 1) - 1.0) for j in range(n_torques)]
    return [(gear, round(s, 6), round(tq, 6), round(constant_efficiency_torque_loss(efficiency, tq), 6))
            for s in speeds for tq in torques]


def percent_to_fraction(value_percent: float) -> float:
    """VECTO torque reserves are given in percent (Gearbox Editor "Torque Reserve [%]"); ours are fractions."""
    return float(value_percent) / 100.0


def read_vecto_csv(path: Path, columns: Mapping[str, tuple[str, ...]], min_rows: int = 1
                   ) -> dict[str, list[float]]:
    """Numeric columns of a VECTO-CSV file (user manual, "CSV").

    One header line, comma-separated, ``#`` starts a comment, whitespace around values is stripped. A
    column is found by a keyword of its header (``columns = {"v": ("v",), "acc": ("acc",)}``; header
    units in ``[...]`` and ``<...>`` marks are ignored); if a header does not match, the manual's
    fall-back applies and columns are taken in the documented order.

    Raises
    ------
    InputError
        Listing every non-numeric cell (1-based data rows) and a too-short table.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        text = path.read_text(encoding="latin-1")
    except OSError as err:
        raise InputError(Violation(str(path), "file must be readable", value=str(err))) from None
    lines = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line:
            lines.append(line)
    col = Collector()
    if not lines:
        raise InputError(Violation(str(path), "VECTO-CSV file needs a header line and data rows"))
    header = [re.sub(r"\[.*?\]", "", h).strip().strip("<>").strip().lower() for h in lines[0].split(",")]
    index: dict[str, int] = {}
    for pos, (name, keys) in enumerate(columns.items()):
        found = [i for i, h in enumerate(header) if any(h == k or h.startswith(k + " ") for k in keys)]
        index[name] = found[0] if found else pos
    if max(index.values()) >= len(header):
        col.add(path, f"header must have at least {len(columns)} columns ({', '.join(columns)})",
                value=lines[0])
        col.raise_if_any()
    out: dict[str, list[float]] = {name: [] for name in columns}
    bad: dict[str, list[int]] = {}
    for row_no, line in enumerate(lines[1:], start=1):
        cells = [c.strip() for c in line.split(",")]
        for name, i in index.items():
            try:
                value = float(cells[i])
                if not math.isfinite(value):
                    raise ValueError
            except (IndexError, ValueError):
                bad.setdefault(name, []).append(row_no)
                value = float("nan")
            out[name].append(value)
    for name, rows in bad.items():
        col.add(path, "value must be a finite number", column=name, rows=rows)
    if len(lines) - 1 < min_rows:
        col.add(path, f"at least {min_rows} data rows", value=str(len(lines) - 1))
    col.raise_if_any()
    return out


# ----------------------------------------------------------------------------------------------------------
# Import context: violations, notes, reference resolution, key bookkeeping


def _meaningful(value: Any) -> bool:
    if value is None or value is False:
        return False
    if isinstance(value, (int, float)) and value == 0:
        return False
    if isinstance(value, str) and value.strip().lower() in ("", "<nofile>", "none", "off"):
        return False
    if isinstance(value, (list, dict)) and not value:
        return False
    return True


def _short(value: Any, limit: int = 80) -> str:
    text = json.dumps(value, ensure_ascii=False) if not isinstance(value, str) else repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


@dataclass
class FileRecord:
    """One file of the import: where it came from, where it went, how."""

    target: str                 # path relative to DIR
    how: str                    # "copy" | "generated" | "embedded"
    source: str | None = None   # absolute path of the source file (None for generated files)
    referenced_as: str | None = None
    referenced_by: str | None = None
    key: str | None = None
    resolution: str | None = None  # "as referenced" | "case-insensitive" | "search-dir" | "substitute"

    def as_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if v is not None}


@dataclass
class ImportReport:
    """What :func:`import_vecto_job` did (also written to ``DIR/import_log.json``)."""

    job: str
    out_dir: str
    vehicle_id: str
    engine_id: str
    gearbox_id: str
    cycle_ids: list[str]
    files: list[FileRecord] = field(default_factory=list)
    substitutions: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    written: list[str] = field(default_factory=list)
    unchanged: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {
            "job": self.job, "vehicle": self.vehicle_id, "engine": self.engine_id,
            "gearbox": self.gearbox_id, "cycles": list(self.cycle_ids),
            "files": [f.as_dict() for f in self.files], "substitutions": list(self.substitutions),
            "notes": list(self.notes),
        }


class _Ctx:
    """Collects violations and notes and resolves referenced files for one job."""

    def __init__(self, job: Path, search_dirs: Iterable[Path], substitutes: Mapping[str, Path]):
        self.job = job
        self.search_dirs = [Path(d) for d in search_dirs]
        self.substitutes = {self._subst_key(k): (k, Path(v)) for k, v in substitutes.items()}
        self.used_substitutes: set[str] = set()
        self.col = Collector()
        self.notes: list[str] = []
        self.substitutions: list[dict] = []
        self.missing: dict[tuple[str, str], dict] = {}
        self.cross_wind_coefficients = "current"

    # -- messages ------------------------------------------------------------------------------------
    def error(self, file: Path | str, key: str | None, rule: str, value: Any = None) -> None:
        self.col.add(file, rule, column=key, value=None if value is None else _short(value))

    def unsupported(self, file: Path | str, key: str, what: str, value: Any = None) -> None:
        self.error(file, key, f"not supported yet: {what}", value)

    def note(self, file: Path | str, text: str) -> None:
        self.notes.append(f"{Path(file).name}: {text}")

    # -- reference resolution ----------------------------------------------------------------------------
    @staticmethod
    def _subst_key(name: str) -> str:
        return str(name).replace("\\", "/").strip().lower()

    def _lookup_ci(self, path: Path) -> Path | None:
        """``path`` itself, or the one entry that matches it case-insensitively component by component."""
        if path.exists():
            return path
        parts = path.parts
        cur = Path(parts[0]) if path.is_absolute() else Path(".")
        rest = parts[1:] if path.is_absolute() else parts
        for part in rest:
            if part in ("..", "."):
                cur = cur / part
                continue
            nxt = cur / part
            if nxt.exists():
                cur = nxt
                continue
            try:
                hits = [p for p in cur.iterdir() if p.name.lower() == part.lower()]
            except OSError:
                return None
            if len(hits) != 1:
                return None
            cur = hits[0]
        return cur if cur.exists() else None

    def resolve(self, ref: Any, referencing: Path, key: str, *, suffix: str | None = None) -> Path | None:
        """Resolve a reference written in ``referencing`` under ``key``; record a violation when missing.

        Returns ``None`` both for "no file" (empty, ``<NOFILE>``) and for a missing file; the caller can
        tell the two apart with :func:`is_no_file`.
        """
        if is_no_file(ref):
            return None
        if not isinstance(ref, str):
            self.error(referencing, key, "file reference must be a string", ref)
            return None
        written = ref.strip()
        norm = written.replace("\\", "/")
        name = PurePosixPath(norm).name
        candidates_names = [name] + ([name + suffix] if suffix and not PurePosixPath(name).suffix else [])

        # 1. explicit stand-in
        for k in (self._subst_key(norm), self._subst_key(name)):
            if k in self.substitutes:
                orig, path = self.substitutes[k]
                self.used_substitutes.add(k)
                if not path.is_file():
                    self.error(referencing, key,
                               f"substitute file must exist: --substitute {orig}={path}", str(path))
                    return None
                self.substitutions.append({"referenced_as": written, "referenced_by": str(referencing),
                                           "key": key, "stand_in": str(path.resolve()),
                                           "via": "--substitute"})
                return path.resolve()

        # 2. as referenced, relative to the referencing file (absolute Windows paths cannot be followed)
        windows_abs = bool(re.match(r"^[A-Za-z]:/", norm)) or norm.startswith("//")
        tried: list[str] = []
        if not windows_abs:
            base = Path(norm) if Path(norm).is_absolute() else referencing.parent / norm
            alts = [base] + ([base.with_name(base.name + suffix)]
                             if suffix and not base.suffix else [])
            for cand in alts:
                tried.append(str(cand))
                hit = self._lookup_ci(cand)
                if hit is not None:
                    return hit.resolve()

        # 3. by name in the search folders
        for folder in self.search_dirs:
            for nm in candidates_names:
                exact = folder / nm
                hits = [exact] if exact.is_file() else (
                    [p for p in folder.iterdir() if p.is_file() and p.name.lower() == nm.lower()]
                    if folder.is_dir() else [])
                if hits:
                    found = sorted(hits)[0].resolve()
                    self.substitutions.append({"referenced_as": written, "referenced_by": str(referencing),
                                               "key": key, "stand_in": str(found),
                                               "via": f"--search-dir {folder}"})
                    return found
            tried.append(str(folder / name))

        where = "absolute Windows path, not reachable here" if windows_abs else "not found"
        entry = self.missing.setdefault((str(referencing), norm.lower()), {
            "written": written, "name": name, "where": where, "tried": tried, "keys": []})
        entry["keys"].append(key)
        return None

    def missing_violations(self) -> list[Violation]:
        """One violation per missing file (and referencing file), naming every key that refers to it."""
        out = []
        for (referencing, _), e in self.missing.items():
            out.append(Violation(
                file=referencing, column=", ".join(e["keys"]),
                rule=f"referenced file must exist (job {self.job.name}): '{e['written']}' {e['where']}; "
                     f"looked at {'; '.join(e['tried']) if e['tried'] else '(nowhere)'}; supply it with "
                     f"--search-dir DIR or --substitute {e['name']}=PATH"))
        return out

    def raise_if_any(self, context: str) -> None:
        violations = self.missing_violations() + self.col.violations
        if violations:
            raise InputError(violations, context=context)

    # -- JSON files --------------------------------------------------------------------------------------
    def load_json(self, path: Path) -> dict | None:
        try:
            text = path.read_text(encoding="utf-8-sig")
        except UnicodeDecodeError:
            text = path.read_text(encoding="latin-1")
        except OSError as err:
            self.error(path, None, "file must be readable", str(err))
            return None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            self.error(path, None, f"must be valid JSON (line {err.lineno}, column {err.colno}: {err.msg})")
            return None
        if not isinstance(data, dict) or not isinstance(data.get("Body"), dict):
            self.error(path, "Body", "VECTO JSON file must have a 'Body' object")
            return None
        return data["Body"]

    def csv(self, path: Path, columns: Mapping[str, tuple[str, ...]], min_rows: int) -> dict | None:
        try:
            return read_vecto_csv(path, columns, min_rows)
        except InputError as err:
            self.col.extend(err)
            return None


def is_no_file(ref: Any) -> bool:
    """True for VECTO's "no file" markers (``""``, ``"<NOFILE>"``, null)."""
    return ref is None or (isinstance(ref, str) and ref.strip().upper() in NO_FILE)


class _Body:
    """A JSON object of a VECTO file whose keys are ticked off as they are mapped, ignored or refused."""

    def __init__(self, ctx: _Ctx, file: Path, data: Mapping[str, Any], prefix: str = ""):
        self.ctx, self.file, self.data, self.prefix = ctx, file, dict(data), prefix
        self.used: set[str] = set()

    def key(self, k: str) -> str:
        return f"{self.prefix}{k}"

    def has(self, *keys: str) -> bool:
        return any(k in self.data for k in keys)

    def raw(self, *keys: str, default: Any = None) -> Any:
        for k in keys:
            if k in self.data:
                self.used.update(x for x in keys if x in self.data)
                return self.data[k]
        return default

    def first_key(self, *keys: str) -> str:
        return next((k for k in keys if k in self.data), keys[0])

    def num(self, *keys: str, required: bool = False, default: float | None = None) -> float | None:
        value = self.raw(*keys)
        if value is None or (isinstance(value, str) and not value.strip()):
            if required:
                self.ctx.error(self.file, self.key(keys[0]), "required key must be present")
            return default
        try:
            if isinstance(value, bool):
                raise ValueError
            out = float(value)
            if not math.isfinite(out):
                raise ValueError
            return int(out) if isinstance(value, int) else out
        except (TypeError, ValueError):
            self.ctx.error(self.file, self.key(self.first_key(*keys)), "must be a number", value)
            return default

    def flag(self, *keys: str, default: bool | None = None) -> bool | None:
        value = self.raw(*keys)
        if value is None:
            return default
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.strip().lower() in ("true", "false"):
            return value.strip().lower() == "true"
        if isinstance(value, (int, float)) and value in (0, 1):
            return bool(value)
        self.ctx.error(self.file, self.key(self.first_key(*keys)), "must be true or false", value)
        return default

    def text(self, *keys: str, default: str | None = None) -> str | None:
        value = self.raw(*keys)
        if value is None:
            return default
        return str(value)

    def sub(self, k: str) -> "_Body":
        value = self.raw(k)
        if value is None:
            value = {}
        if not isinstance(value, dict):
            self.ctx.error(self.file, self.key(k), "must be a JSON object", value)
            value = {}
        return _Body(self.ctx, self.file, value, prefix=f"{self.prefix}{k}.")

    def ignore(self, k: str, reason: str) -> None:
        """Tick off a key VECTO's engineering mode does not simulate with; note it when it holds a value."""
        if k in self.data:
            self.used.add(k)
            if _meaningful(self.data[k]):
                self.ctx.note(self.file, f"{self.key(k)} = {_short(self.data[k])} not imported ({reason})")

    def refuse_if(self, k: str, what: str, is_set: bool | None = None) -> None:
        """Unsupported when the key holds a value (or when ``is_set`` says so)."""
        if k not in self.data:
            return
        self.used.add(k)
        value = self.data[k]
        if (_meaningful(value) if is_set is None else is_set):
            self.ctx.unsupported(self.file, self.key(k), what, value)

    def report_unknown(self) -> None:
        for k in sorted(set(self.data) - self.used):
            if _meaningful(self.data[k]):
                self.ctx.note(self.file, f"{self.key(k)} = {_short(self.data[k])} not recognised by the "
                                         f"importer; not imported")


# ----------------------------------------------------------------------------------------------------------
# Component converters


@dataclass
class _Engine:
    id: str
    yaml: dict
    files: dict[str, Path]            # target name -> source
    records: list[FileRecord]
    max_torque_nm: float | None = None
    max_speed_rpm: float | None = None


def component_header(source: Path) -> str:
    """First line of a generated engine.yaml/gearbox.yaml: names the component file, never the job.

    Several jobs may share one engine or gearbox; the generated file must then be byte-identical whichever
    job imports it, so it names only the VECTO component file it was converted from.

    >>> component_header(Path("/data/12t Delivery Truck.veng"))
    "# Imported from VECTO file 12t Delivery Truck.veng by 'python -m pipeline import-vecto'; see IMPORT.md.\\n"
    """
    return f"# Imported from VECTO file {source.name} by 'python -m pipeline import-vecto'; see IMPORT.md.\n"


def _convert_engine(ctx: _Ctx, veng: Path) -> _Engine | None:
    data = ctx.load_json(veng)
    if data is None:
        return None
    b = _Body(ctx, veng, data)
    eng_id = sanitize_id(veng.stem)
    if not eng_id:
        ctx.error(veng, None, "file name must give an id of letters, digits or '-'", veng.name)
    out: dict[str, Any] = {}
    name = b.text("ModelName")
    out["name"] = name if name else veng.stem
    b.ignore("SavedInDeclMode", "file attribute")
    idle = b.num("IdlingSpeed", required=True)
    disp = b.num("Displacement", required=True)
    inertia = b.num("Inertia", required=True)

    # single-fuel engines may carry fuel data in a "Fuels" list (newer file versions)
    fuel_body = b
    if b.has("Fuels"):
        fuels = b.raw("Fuels")
        if not isinstance(fuels, list) or len(fuels) != 1 or not isinstance(fuels[0], dict):
            ctx.unsupported(veng, "Fuels", "dual-fuel engines (exactly one entry in 'Fuels' is supported)",
                            fuels)
        else:
            fuel_body = _Body(ctx, veng, fuels[0], prefix="Fuels[0].")

    fuel_type_raw = fuel_body.text("FuelType")
    if fuel_type_raw is None:
        out_fuel = "diesel"
        ctx.note(veng, "no FuelType given: diesel assumed (VECTO's fuel for engine files without one)")
    else:
        key = _norm(fuel_type_raw)
        out_fuel = FUEL_TYPES.get(key)
        if out_fuel is None and key.startswith("ng"):
            tank = _norm(fuel_body.text("TankSystem", default="") or "")
            out_fuel = {"compressed": "cng", "liquefied": "lng"}.get(tank)
            if out_fuel is None:
                ctx.error(veng, fuel_body.key("TankSystem"),
                          "natural-gas engines need TankSystem 'Compressed' (cng) or 'Liquefied' (lng)",
                          fuel_body.raw("TankSystem"))
        elif out_fuel is None:
            ctx.error(veng, fuel_body.key("FuelType"),
                      f"fuel type must be one of {', '.join(sorted(set(FUEL_TYPES)))} or NG with TankSystem",
                      fuel_type_raw)
    if idle is not None:
        out["idle_speed_rpm"] = idle
    if disp is not None:
        out["displacement_l"] = disp / 1000.0   # VECTO: Displacement [ccm]
    if inertia is not None:
        out["inertia_kgm2"] = inertia
    out["fuel_type"] = out_fuel or "diesel"

    # WHTC correction: engineering factor, else the three sub-cycle factors, else VECTO's default 1
    whtc_eng = fuel_body.num("WHTC-Engineering")
    subs = {s: fuel_body.num(f"WHTC-{s.capitalize()}") for s in ("urban", "rural", "motorway")}
    given_subs = {s: v for s, v in subs.items() if v not in (None, 0)}
    if whtc_eng is not None:
        if whtc_eng <= 0:
            ctx.error(veng, fuel_body.key("WHTC-Engineering"), "WHTC-Engineering factor must be > 0", whtc_eng)
        out["whtc_engineering_factor"] = whtc_eng
        if given_subs:
            ctx.note(veng, f"WHTC sub-cycle factors {given_subs} not used: engineering mode applies the "
                           "single WHTC-Engineering factor (VECTO manual, Engine: WHTC Correction)")
    elif len(given_subs) == 3:
        out["whtc_correction_factors"] = {s: float(v) for s, v in given_subs.items()}
    else:
        out["whtc_engineering_factor"] = 1.0
        ctx.note(veng, "no WHTC-Engineering factor given (and no complete set of WHTC sub-cycle factors): "
                       "whtc_engineering_factor = 1.0 (no correction)")
        if given_subs:
            ctx.error(veng, "WHTC-Urban/-Rural/-Motorway",
                      "either all three WHTC sub-cycle factors are > 0 or none is given", given_subs)
    chb = b.num("ColdHotBalancingFactor")
    if chb not in (None, 0):
        ctx.note(veng, f"ColdHotBalancingFactor = {chb} not imported (declaration mode only; engineering "
                       "mode folds it into WHTC-Engineering)")
    for k in ("RatedPower", "RatedSpeed", "MaxTorque"):
        b.ignore(k, "informational in VECTO; derived from the full-load curve instead")
    b.ignore("CFRegPer", "declaration-mode regeneration factor")
    b.refuse_if("WHRType", "waste-heat recovery in the VECTO engine file",
                is_set=_meaningful(b.data.get("WHRType")) and _norm(b.data.get("WHRType")) != "none")
    b.refuse_if("DualFuel", "dual-fuel engines")

    files: dict[str, Path] = {}
    records: list[FileRecord] = []
    eng = _Engine(eng_id, out, files, records)
    for key, target in (("FullLoadCurve", "full_load.vfld"), ("FuelMap", "fuel_map.vmap")):
        body = b if key == "FullLoadCurve" or fuel_body is b else fuel_body
        ref = body.raw(key)
        if is_no_file(ref):
            ctx.error(veng, body.key(key), "an engine file must reference its file", ref)
            continue
        path = ctx.resolve(ref, veng, body.key(key))
        if path is not None:
            files[target] = path
            records.append(FileRecord(f"engines/{eng_id}/{target}", "copy", str(path), ref, str(veng),
                                      body.key(key), _resolution(ctx, path, ref, veng)))
    if "full_load.vfld" in files:
        fl = ctx.csv(files["full_load.vfld"], {"speed": ("engine speed", "n"),
                                              "torque": ("full load torque", "max torque", "tq")}, 2)
        if fl is not None:
            try:
                p_kw, n_rated = rated_point(fl["speed"], fl["torque"])
                out["rated_power_kw"] = round(p_kw, 3)
                out["rated_speed_rpm"] = round(n_rated, 1)
                eng.max_torque_nm = max(fl["torque"])
                eng.max_speed_rpm = max(fl["speed"])
                ctx.note(veng, f"rated power {p_kw:.1f} kW at {n_rated:.0f} rpm derived from the full-load "
                               "curve (maximum of T·ω)")
            except ValueError as err:
                ctx.error(files["full_load.vfld"], None, f"full-load curve: {err}")
    if fuel_body is not b:
        fuel_body.report_unknown()
        b.used.add("Fuels")
    b.report_unknown()
    order = ["name", "idle_speed_rpm", "rated_power_kw", "rated_speed_rpm", "displacement_l",
             "inertia_kgm2", "fuel_type", "whtc_engineering_factor", "whtc_correction_factors"]
    eng.yaml = {k: out[k] for k in order if k in out}
    return eng


@dataclass
class _Gearbox:
    id: str
    yaml: dict
    shift: dict
    files: dict[str, Path]                       # copied files: target name -> source
    generated: dict[str, bytes]                  # generated files: target name -> content
    records: list[FileRecord]


def _resolution(ctx: _Ctx, path: Path, ref: str, referencing: Path) -> str:
    for s in reversed(ctx.substitutions):
        if s["stand_in"] == str(path) and s["referenced_as"] == str(ref).strip() \
                and s["referenced_by"] == str(referencing):
            return "substitute" if s["via"] == "--substitute" else "search-dir"
    direct = (referencing.parent / str(ref).replace("\\", "/"))
    return "as referenced" if direct.exists() else "case-insensitive"


def _convert_gearbox(ctx: _Ctx, vgbx: Path, engine: _Engine | None) -> _Gearbox | None:
    data = ctx.load_json(vgbx)
    if data is None:
        return None
    b = _Body(ctx, vgbx, data)
    gbx_id = sanitize_id(vgbx.stem)
    if not gbx_id:
        ctx.error(vgbx, None, "file name must give an id of letters, digits or '-'", vgbx.name)
    b.ignore("SavedInDeclMode", "file attribute")
    out: dict[str, Any] = {"name": b.text("ModelName") or vgbx.stem}
    gtype_raw = b.raw("GearboxType")
    gtype = GEARBOX_TYPES.get(_norm(gtype_raw), "?") if gtype_raw is not None else "?"
    if gtype_raw is None:
        ctx.error(vgbx, "GearboxType", "required key must be present")
    elif gtype == "?":
        ctx.error(vgbx, "GearboxType", "gearbox type must be MT or AMT (or a VECTO AT/DCT type)", gtype_raw)
    elif gtype is None:
        shown = {"2": "ATSerial", "3": "ATPowerSplit"}.get(_norm(gtype_raw), str(gtype_raw))
        ctx.unsupported(vgbx, "GearboxType",
                        f"gearbox type {shown} (automatic transmissions with torque converter and "
                        "other non-MT/AMT types are not simulated; only MT and AMT)", gtype_raw)
    else:
        out["type"] = gtype
    tc = b.sub("TorqueConverter")
    if tc.flag("Enabled", default=False):
        ctx.unsupported(vgbx, "TorqueConverter.Enabled", "torque converter (AT gearboxes)", True)
    for k in list(tc.data):
        tc.used.add(k)

    gears = b.raw("Gears")
    ratios: list[float] = []
    max_torque: list[float | None] = []
    files: dict[str, Path] = {}
    generated: dict[str, bytes] = {}
    records: list[FileRecord] = []
    losses: dict[int, tuple[str, Any]] = {}   # gear (0 = axle) -> ("map", path) | ("eff", efficiency)
    polygons: list[tuple[str, Any]] = []
    if not isinstance(gears, list) or len(gears) < 2:
        ctx.error(vgbx, "Gears", "must list the axle gear and at least one gear", gears)
        gears = []
    for i, g in enumerate(gears):
        key = f"Gears[{i}]"
        if not isinstance(g, dict):
            ctx.error(vgbx, key, "must be a JSON object", g)
            continue
        gb = _Body(ctx, vgbx, g, prefix=f"{key}.")
        ratio = gb.num("Ratio", required=True)
        if ratio is not None and ratio <= 0:
            ctx.error(vgbx, gb.key("Ratio"), "ratio must be > 0", ratio)
        if i == 0:
            if ratio is not None:
                out["axle_ratio"] = ratio
        else:
            ratios.append(ratio if ratio is not None else float("nan"))
            mt = gb.num("MaxTorque")
            max_torque.append(mt)
            sp = gb.raw("ShiftPolygon")
            if not is_no_file(sp) and str(sp).strip() not in NO_SHIFT_POLYGON:
                polygons.append((gb.key("ShiftPolygon"), sp))
            gb.refuse_if("TCactive", "torque-converter gears", is_set=gb.flag("TCactive", default=False))
            fl = gb.raw("FullLoadCurve")
            gb.refuse_if("FullLoadCurve", "per-gear full-load curves (VECTO 2 format)",
                         is_set=not is_no_file(fl))
            gb.refuse_if("MaxSpeed", "per-gear maximum input speed")
        has_map = not is_no_file(gb.raw("LossMap"))
        eff = gb.num("Efficiency")
        if has_map:
            path = ctx.resolve(gb.raw("LossMap"), vgbx, gb.key("LossMap"))
            if path is not None:
                losses[i] = ("map", path)
                records.append(FileRecord("", "copy", str(path), gb.raw("LossMap"), str(vgbx),
                                          gb.key("LossMap"), _resolution(ctx, path, gb.raw("LossMap"), vgbx)))
            if eff is not None:
                ctx.note(vgbx, f"{gb.key('Efficiency')} = {eff} not used: the loss map is given")
        elif eff is not None:
            if not 0 < eff <= 1:
                ctx.error(vgbx, gb.key("Efficiency"), "efficiency must be in (0, 1]", eff)
            else:
                losses[i] = ("eff", eff)
        else:
            ctx.error(vgbx, gb.key("LossMap"), "each gear needs a loss map (LossMap) or an Efficiency")
        gb.report_unknown()
    if polygons:
        ctx.unsupported(vgbx, ", ".join(k for k, _ in polygons),
                        "user-defined shift polygons (the pipeline draws the shift polygons from the engine "
                        "full-load curve, VECTO's declaration method)",
                        sorted({str(v) for _, v in polygons}))
    out["gear_ratios"] = ratios
    if len(ratios) > 1 and any(a <= b_ for a, b_ in zip(ratios, ratios[1:])):
        ctx.error(vgbx, "Gears[*].Ratio", "gear ratios must decrease strictly from gear 1", ratios)
    inertia = b.num("Inertia")
    if inertia is not None:
        out["inertia_kgm2"] = inertia

    # vehicle-level torque limits are merged by the vehicle converter; gear limits here
    if any(m is not None for m in max_torque):
        out["max_input_torque_nm"] = max_torque

    # loss maps: copies, or one generated loss_tests.csv when an efficiency is involved
    # records were appended in gear order, one per resolved loss map
    map_gears = [g for g in sorted(losses) if losses[g][0] == "map"]
    records_by_gear = dict(zip(map_gears, records))
    uses_eff = any(kind == "eff" for kind, _ in losses.values())
    final_records: list[FileRecord] = []
    if not uses_eff:
        for gear in map_gears:
            target = "axle.vtlm" if gear == 0 else f"gear_{gear}.vtlm"
            files[target] = losses[gear][1]
            rec = records_by_gear[gear]
            rec.target = f"gearboxes/{gbx_id}/{target}"
            final_records.append(rec)
    elif len(losses) == len(gears) and gears:
        rows: list[tuple] = []
        if engine is None or engine.max_torque_nm is None or engine.max_speed_rpm is None:
            pass  # the grid is sized from the full-load curve, whose problem is reported already
        else:
            r_max = max([r for r in ratios if r == r] or [1.0])
            r_min = min([r for r in ratios if r == r] or [1.0])
            for gear in sorted(losses):
                kind, val = losses[gear]
                if kind == "eff":
                    # grid: engine torque ×1.5 at the gear input, × the largest ratio at the axle input;
                    # speeds up to the engine's top speed ×1.5 (÷ smallest ratio at the axle)
                    t_in = engine.max_torque_nm * 1.5 * (r_max if gear == 0 else 1.0)
                    n_in = engine.max_speed_rpm * 1.5 / (min(r_min, 1.0) if gear == 0 else 1.0)
                    rows += constant_efficiency_loss_rows(gear, val, math.ceil(n_in / 100.0) * 100.0,
                                                          math.ceil(t_in / 100.0) * 100.0)
                    final_records.append(FileRecord(f"gearboxes/{gbx_id}/loss_tests.csv", "generated",
                                                    None, f"Efficiency {val}", str(vgbx),
                                                    f"Gears[{gear}].Efficiency", None))
                else:
                    tl = ctx.csv(val, {"speed": ("input speed",), "torque": ("input torque",),
                                       "loss": ("torque loss",)}, 3)
                    if tl is not None:
                        rows += [(gear, s, t, l) for s, t, l in zip(tl["speed"], tl["torque"], tl["loss"])]
                    rec = records_by_gear[gear]
                    rec.target = f"gearboxes/{gbx_id}/loss_tests.csv"
                    rec.how = "converted"
                    final_records.append(rec)
            lines = ["# generated by 'python -m pipeline import-vecto' from " + vgbx.name + ": constant "
                     "efficiencies as T_loss = (1 - eta)*|T_in| (VECTO manual, Transmission Losses); "
                     "loss maps converted row by row",
                     "gear,input_speed_rpm,input_torque_nm,torque_loss_nm"]
            lines += [f"{g},{_fmt(s)},{_fmt(t)},{_fmt(l)}" for g, s, t, l in sorted(rows)]
            generated["loss_tests.csv"] = ("\n".join(lines) + "\n").encode()

    # shift parameters (they live in the vehicle YAML, section `shift`)
    shift: dict[str, Any] = {}
    ti = b.num("TracInt")
    if ti is not None:
        shift["traction_interruption_s"] = ti
    tq = b.num("TqReserve")
    if tq is not None:
        shift["torque_reserve"] = percent_to_fraction(tq)
        if 0 < tq < 1:
            ctx.note(vgbx, f"TqReserve = {tq} % (VECTO unit: percent) -> torque_reserve {tq / 100:g}; "
                           "check the source if a fraction was meant")
    sg = b.flag("SkipGears")
    if sg is not None:
        shift["skip_gears"] = sg
    eu = b.flag("EaryShiftUp", "EarlyShiftUp")
    if eu is not None:
        shift["early_upshift"] = eu
    st = b.num("ShiftTime")
    if st is not None:
        if schema_has_key("vehicle.schema.yaml", ("shift",), "min_shift_time_s"):
            shift["min_shift_time_s"] = st
        else:
            ctx.note(vgbx, f"ShiftTime = {st} s (minimum time between gear shifts) NOT carried over: "
                           "schemas/vehicle.schema.yaml has no shift.min_shift_time_s yet (requested)")
    for keys, target in ((("UpshiftAfterDownshiftDelay",), "upshift_after_downshift_delay_s"),
                         (("DownshiftAfterUpshiftDelay", "DownshiftAferUpshiftDelay"),
                          "downshift_after_upshift_delay_s"),
                         (("UpshiftMinAcceleration",), "upshift_min_acceleration_m_per_s2")):
        v = b.num(*keys)
        if v is not None:
            shift[target] = v
    stq = b.num("StartTqReserve")
    if stq is not None:
        shift["start_torque_reserve"] = percent_to_fraction(stq)
        if 0 < stq < 1:
            ctx.note(vgbx, f"StartTqReserve = {stq} % (VECTO unit: percent) -> start_torque_reserve "
                           f"{stq / 100:g}; check the source if a fraction was meant")
    ss = b.num("StartSpeed")
    if ss is not None:
        shift["start_speed_m_per_s"] = ss
    sa = b.num("StartAcc")
    if sa is not None:
        shift["start_acceleration_m_per_s2"] = sa
    for k in ("PowershiftShiftTime", "PowershiftInertiaFactor"):
        if gtype in ("MT", "AMT"):
            b.ignore(k, "AT power-shift parameter; not used for MT/AMT gearboxes")
        else:
            b.used.add(k)
    for k in ("TCShiftPolygon",):
        b.refuse_if(k, "torque-converter shift polygon")
    b.report_unknown()
    order = ["name", "type", "gear_ratios", "axle_ratio", "inertia_kgm2", "max_input_torque_nm"]
    return _Gearbox(gbx_id, {k: out[k] for k in order if k in out}, shift, files, generated, final_records)


def _fmt(x: float) -> str:
    return f"{x:.10g}"


# ----------------------------------------------------------------------------------------------------------
# Job and vehicle


def _convert_vehicle(ctx: _Ctx, vveh: Path, declaration: bool = False) -> tuple[dict, list[FileRecord], dict]:
    """Vehicle part of the vehicle YAML; returns (yaml part, file records, extras for the job).

    ``declaration``: the vehicle of a declaration job (``SavedInDeclMode``): loading and axle load shares are
    not declared (the method fixes them); the axle configuration and TPMLM go to the extras."""
    data = ctx.load_json(vveh)
    extras: dict[str, Any] = {}
    if data is None:
        return {}, [], extras
    b = _Body(ctx, vveh, data)
    out: dict[str, Any] = {}
    records: list[FileRecord] = []
    b.ignore("SavedInDeclMode", "file attribute")
    cat = b.text("VehCat")
    if cat is None:
        ctx.error(vveh, "VehCat", "required key must be present")
    elif _norm(cat) not in VEHICLE_CATEGORIES:
        ctx.error(vveh, "VehCat", f"vehicle category must be one of {', '.join(VEHICLE_CATEGORIES)} "
                                  "(VECTO spelling)", cat)
    else:
        out["category"] = VEHICLE_CATEGORIES[_norm(cat)]
    curb = b.num("CurbWeight", required=True)
    if curb is not None:
        out["curb_mass_kg"] = curb
    extra = b.num("CurbWeightExtra", default=0.0)
    out["body_trailer_mass_kg"] = extra
    loading = b.num("Loading", required=not declaration)
    if loading is not None and not declaration:
        out["loadings"] = {"reference": loading}
    if declaration:
        mass_max = b.num("MassMax", required=True)
        if mass_max is not None:
            extras["tpmlm_kg"] = mass_max * 1000.0   # VECTO: MassMax [t]
    else:
        b.ignore("MassMax", "technically permissible maximum laden mass [t]; VECTO uses it for the HDV group "
                            "in declaration mode and as a loading hint only")
    b.ignore("LegislativeClass", "declaration-mode vehicle class")
    b.ignore("VehicleHeight", "declaration-mode generic body data")
    b.ignore("Rim", "declaration-mode tyre data")
    cda = b.num("CdA", required=True)
    if cda is not None:
        out["cda_m2"] = cda
    mode_raw = b.text("CdCorrMode")
    mode_key = _norm(mode_raw) if mode_raw is not None else "off"
    if mode_key not in CROSS_WIND_MODES:
        ctx.error(vveh, "CdCorrMode", "cross-wind mode must be Off, CdofVdecl, CdofVeng or CdofBeta", mode_raw)
    else:
        mode = CROSS_WIND_MODES[mode_key]
        if mode == "vecto-speed-dependent":
            mode = CROSS_WIND_COEFFICIENTS[ctx.cross_wind_coefficients]
        out["cross_wind_correction"] = mode
        if mode in CROSS_WIND_FILE_COLUMNS:
            ref = b.raw("CdCorrFile")
            path = None if is_no_file(ref) else ctx.resolve(ref, vveh, "CdCorrFile")
            if is_no_file(ref):
                ctx.error(vveh, "CdCorrFile", f"CdCorrMode {mode_raw} needs its correction file "
                                              "(.vcdv for CdofVeng, .vcdb for CdofBeta)", ref)
            elif path is not None:
                tab = ctx.csv(path, CROSS_WIND_FILE_COLUMNS[mode], 2)
                if tab is not None:
                    bad = [i + 1 for i in range(1, len(tab["x"])) if not tab["x"][i] > tab["x"][i - 1]]
                    if bad:
                        ctx.col.add(path, "first column strictly increasing", column="x", rows=bad)
                    out["cross_wind_table"] = [[x, y] for x, y in zip(tab["x"], tab["y"])]
                records.append(FileRecord("", "embedded", str(path), ref, str(vveh), "CdCorrFile",
                                          _resolution(ctx, path, ref, vveh)))
                extras["cross_wind_record"] = records[-1]
        else:
            b.ignore("CdCorrFile", f"not needed with CdCorrMode {mode_raw or 'Off'}")
    rdyn = b.num("rdyn", required=True)
    if rdyn is not None:
        out["dynamic_wheel_radius_m"] = rdyn / 1000.0   # VECTO: rdyn [mm]

    # axles
    ac = b.sub("AxleConfig")
    if declaration:
        extras["axle_configuration"] = ac.text("Type")
    else:
        ac.ignore("Type", "axle configuration, informational (declaration-mode HDV group)")
    axles = ac.raw("Axles")
    if not isinstance(axles, list) or not axles:
        ctx.error(vveh, "AxleConfig.Axles", "must list at least one axle", axles)
        axles = []
    out_axles = []
    for i, a in enumerate(axles):
        if not isinstance(a, dict):
            ctx.error(vveh, f"AxleConfig.Axles[{i}]", "must be a JSON object", a)
            continue
        ab = _Body(ctx, vveh, a, prefix=f"AxleConfig.Axles[{i}].")
        twin = bool(ab.flag("TwinTyres", default=False))
        axle: dict[str, Any] = {}
        for keys, target, req in ((("RRCISO",), "rrc_iso", True), (("FzISO",), "fz_iso_n", True),
                                  (("AxleWeightShare",), "load_share", not declaration)):
            v = ab.num(*keys, required=req)
            if v is not None:
                axle[target] = v
        axle["twin_tyres"] = twin
        inertia = ab.num("Inertia", default=0.0)
        # VECTO: inertia per wheel (Vehicle Editor, "Wheels Inertia [kgm²] ... per wheel"); ours: all wheels
        # of the axle, 2 wheels or 4 with twin tyres (METHOD.md, seed §4.8)
        axle["wheel_inertia_kgm2"] = inertia * (4 if twin else 2)
        tyre = ab.text("Wheels")
        if tyre:
            axle["tyre"] = tyre
        ab.ignore("Type", "axle role (driven / non-driven / trailer), informational in engineering mode")
        ab.report_unknown()
        out_axles.append(axle)
    ac.report_unknown()
    out["axles"] = out_axles
    if out_axles and not declaration:
        total = sum(a.get("load_share", 0.0) for a in out_axles)
        if abs(total - 1.0) > 1e-3:
            ctx.error(vveh, "AxleConfig.Axles[*].AxleWeightShare", "axle load shares must sum to 1",
                      round(total, 6))

    # retarder
    rb = b.sub("Retarder")
    rtype_raw = rb.text("Type", default="None")
    rkey = _norm(rtype_raw)
    rtype = RETARDER_TYPES.get(rkey)
    if rtype is None:
        ctx.unsupported(vveh, "Retarder.Type", f"retarder type {rtype_raw!r}; mapped are None, Primary, "
                                               "Secondary, LossesIncludedInTransmission", rtype_raw)
        rb.used.update(rb.data)
    elif rtype in ("none", "none-included"):
        out["retarder"] = {"type": "none"}
        if rtype == "none-included":
            ctx.note(vveh, "Retarder.Type LossesIncludedInTransmission -> retarder none (its losses are in "
                           "the transmission loss maps)")
        rb.ignore("Ratio", "no separate retarder")
        rb.ignore("File", "no separate retarder")
    else:
        ret: dict[str, Any] = {"type": rtype}
        ratio = rb.num("Ratio", default=1.0)
        if ratio is not None and ratio <= 0:
            ctx.error(vveh, "Retarder.Ratio", "retarder ratio must be > 0", ratio)
        ret["ratio"] = ratio
        ref = rb.raw("File")
        if is_no_file(ref):
            ctx.error(vveh, "Retarder.File", f"a {rtype} retarder needs its loss map (.vrlm)", ref)
        else:
            path = ctx.resolve(ref, vveh, "Retarder.File")
            if path is not None:
                tab = ctx.csv(path, {"speed": ("retarder speed",), "loss": ("torque loss",)}, 2)
                if tab is not None:
                    ret["loss_table"] = [[s, l] for s, l in zip(tab["speed"], tab["loss"])]
                records.append(FileRecord("", "embedded", str(path), ref, str(vveh), "Retarder.File",
                                          _resolution(ctx, path, ref, vveh)))
                extras["retarder_record"] = records[-1]
        out["retarder"] = ret
    rb.report_unknown()

    for k, what in (("Angledrive", "angledrive"), ("AngularGear", "angledrive")):
        if b.has(k):
            ad = b.sub(k)
            t = ad.text("Type", default="None")
            if _norm(t) not in ("none", ""):
                ctx.unsupported(vveh, f"{k}.Type", f"{what} {t!r}", t)
            ad.used.update(ad.data)
    if b.has("PTO"):
        pto = b.sub("PTO")
        t = pto.text("Type", default="None")
        if _norm(t) not in ("none", ""):
            ctx.unsupported(vveh, "PTO.Type", f"PTO transmission {t!r} (PTO consumers and cycles)", t)
        pto.used.update(pto.data)
    tl = b.raw("TorqueLimits")
    if isinstance(tl, dict) and tl:
        limits = {}
        for g, v in tl.items():
            try:
                limits[int(g)] = float(v)
            except (TypeError, ValueError):
                ctx.error(vveh, f"TorqueLimits.{g}", "torque limit per gear must be gear number -> number", v)
        extras["torque_limits"] = limits
    elif tl not in (None, {}, []):
        ctx.error(vveh, "TorqueLimits", "must be a JSON object gear -> torque", tl)
    idle = b.num("IdlingSpeed")
    if idle not in (None, 0):
        extras["vehicle_idle_speed_rpm"] = idle
    b.refuse_if("EngineStopStart", "vehicle ADAS engine stop/start (use the job's StartStop settings)",
                is_set=bool(b.flag("EngineStopStart", default=False)))
    for k, what in (("EcoRoll", "vehicle ADAS eco-roll"), ("PredictiveCruiseControl", "predictive cruise control")):
        v = b.text(k)
        if v is not None and _norm(v) not in ("none", "", "false"):
            ctx.unsupported(vveh, k, what, v)
    b.refuse_if("ATEcoRollReleaseLockupClutch", "AT eco-roll lock-up release",
                is_set=bool(b.flag("ATEcoRollReleaseLockupClutch", default=False)))
    for k in ("PowertrainConfiguration", "ElectricMotors", "Battery", "InitialSOC", "IEPC", "FuelCell"):
        b.refuse_if(k, "hybrid and electric powertrains")
    b.report_unknown()
    return out, records, extras


def _parse_pairs(items: Iterable[str], what: str) -> dict[str, str]:
    out = {}
    for item in items:
        if "=" not in item:
            raise InputError(Violation("command line", f"{what} must be NAME=VALUE", value=item))
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


#: Declaration table versions a declaration job can be imported with (``--table-version``; ``auto``: VECTO
#: 3.0.x job files, ``FileVersion`` <= 2 of the job header, get ``vecto-3.0.1``, later ones ``current``).
TABLE_VERSIONS = ("current", "vecto-3.0.1")
#: Auxiliary types of a declaration job's ``Aux`` list -> key of the vehicle file's ``auxiliaries``.
DECLARATION_AUX_TYPES = {"fan": "fan", "steeringpump": "steering_pump", "hvac": "hvac",
                         "electricsystem": "electric_system", "pneumaticsystem": "pneumatic_system"}


def _header_file_version(path: Path) -> float | None:
    """``Header.FileVersion`` of a VECTO JSON file (None when absent or unreadable)."""
    try:
        header = json.loads(path.read_text(encoding="utf-8-sig")).get("Header") or {}
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, AttributeError):
        return None
    v = header.get("FileVersion") if isinstance(header, dict) else None
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _declared_technologies(ctx: _Ctx, job: Path, aux: list) -> dict[str, Any]:
    """Declared auxiliary technologies of a declaration job's ``Aux`` entries (``Type``, ``Technology``;
    VECTO 3.0.1 electric systems: ``Custom Technology List`` with ``TechList``)."""
    out: dict[str, Any] = {}
    for i, a in enumerate(aux):
        if not isinstance(a, dict):
            ctx.error(job, f"Aux[{i}]", "must be a JSON object", a)
            continue
        key = DECLARATION_AUX_TYPES.get(_norm(a.get("Type", "")))
        if key is None:
            ctx.unsupported(job, f"Aux[{i}].Type", f"declaration auxiliary type {a.get('Type')!r} (mapped: Fan, "
                                                   "Steering pump, HVAC, Electric System, Pneumatic System)", a)
            continue
        if not is_no_file(a.get("Path", "")):
            ctx.unsupported(job, f"Aux[{i}].Path", "an auxiliary input file in a declaration job", a.get("Path"))
        tech = a.get("Technology")
        if key == "electric_system" and _norm(str(tech)) == "customtechnologylist":
            out[key] = [str(t) for t in a.get("TechList") or []]
            continue
        techs = [str(t) for t in tech] if isinstance(tech, list) else [str(tech)] if tech is not None else []
        if not techs:
            ctx.error(job, f"Aux[{i}].Technology", "declared technology is given", tech)
            continue
        out[key] = techs if key == "steering_pump" and len(techs) > 1 else techs[0]
    return out


def _declaration_vehicle(job: Path, vveh: Path, part: Mapping, extras: Mapping, engine, gearbox,
                         technologies: Mapping, driver: Mapping, table_version: str) -> dict:
    """The declaration-mode vehicle file of a declaration job: declared data only
    (``schemas/vehicle-declaration.schema.yaml``)."""
    out: dict[str, Any] = {"mode": "declaration",
                           "name": f"{vveh.stem} (imported from VECTO declaration job {job.name})",
                           "table_version": table_version}
    for k in ("category",):
        if k in part:
            out[k] = part[k]
    if extras.get("axle_configuration"):
        out["axle_configuration"] = extras["axle_configuration"]
    if "tpmlm_kg" in extras:
        out["tpmlm_kg"] = extras["tpmlm_kg"]
    for k in ("curb_mass_kg", "cda_m2", "dynamic_wheel_radius_m"):
        if k in part:
            out[k] = part[k]
    out["axles"] = [{k: a[k] for k in ("rrc_iso", "fz_iso_n", "twin_tyres", "wheel_inertia_kgm2", "tyre") if k in a}
                    for a in part.get("axles", [])]
    out["engine"] = engine.id
    out["gearbox"] = gearbox.id
    shift = {k: v for k, v in (gearbox.shift or {}).items() if k in ("traction_interruption_s", "min_shift_time_s")}
    if shift:
        out["shift"] = shift
    if "retarder" in part:
        out["retarder"] = part["retarder"]
    out["auxiliaries"] = dict(technologies)
    adas = {}
    if (driver.get("stop_start") or {}).get("enabled"):
        adas["engine_stop_start"] = True
    if (driver.get("overspeed") or {}).get("mode") == "eco-roll":
        adas["eco_roll"] = True
    if adas:
        out["adas"] = adas
    out["fuel_type"] = engine.yaml.get("fuel_type", "diesel")
    return out


def import_vecto_job(job: str | Path, out_dir: str | Path, search_dirs: Iterable[str | Path] = (),
                     substitutes: Mapping[str, str | Path] | None = None,
                     mission_profiles: Mapping[str, str] | None = None,
                     overwrite: bool = False, cross_wind_coefficients: str = "current",
                     table_version: str = "auto") -> ImportReport:
    """Convert a VECTO job into an ``inputs/`` folder.

    An engineering job becomes an engineering-mode vehicle with its missions; a declaration job
    (``SavedInDeclMode: true``) a declaration-mode vehicle (``mode: declaration``) with the declared data
    only - category, axle configuration, TPMLM, masses, tyres, CdxA, components, auxiliary technologies -
    and the declaration tables ``table_version`` (``auto``: ``vecto-3.0.1`` for VECTO 3.0.x job files,
    header ``FileVersion`` <= 2; else ``current``).

    Parameters
    ----------
    job : path
        The ``.vecto`` job file.
    out_dir : path
        Target ``inputs/`` folder (created when absent; existing files are only replaced when identical,
        or with ``overwrite``).
    search_dirs : paths
        Folders where a referenced file that is missing at its referenced location is looked up by name.
    substitutes : mapping
        ``{referenced name or path: stand-in path}``; applied before the referenced location.
    mission_profiles : mapping
        ``{cycle id or referenced cycle name: mission profile}``, overriding the guess from the name.
    overwrite : bool
        Replace existing files of the same name that differ.
    cross_wind_coefficients : str
        Coefficients of CdCorrMode CdofVdecl: ``"current"`` (VECTO's current declaration data) or
        ``"vecto-3.0.1"`` (jobs declared with VECTO 3.0.1), see :data:`CROSS_WIND_COEFFICIENTS`.

    Returns
    -------
    ImportReport

    Raises
    ------
    InputError
        With every missing file, unmappable value and unsupported setting of the job at once; nothing is
        written then.
    """
    job = Path(job)
    out_dir = Path(out_dir)
    ctx = _Ctx(job.resolve() if job.exists() else job, [Path(d) for d in search_dirs],
               {k: Path(v) for k, v in (substitutes or {}).items()})
    if cross_wind_coefficients in CROSS_WIND_COEFFICIENTS:
        ctx.cross_wind_coefficients = cross_wind_coefficients
    else:
        ctx.error("command line", "--cross-wind-coefficients", "must be one of "
                  f"{', '.join(CROSS_WIND_COEFFICIENTS)}", cross_wind_coefficients)
    profiles_override = {k: v for k, v in (mission_profiles or {}).items()}
    for k, v in profiles_override.items():
        if v not in MISSION_PROFILES:
            ctx.error("command line", f"--mission-profile {k}", f"mission profile must be one of "
                                                                 f"{', '.join(MISSION_PROFILES)}", v)
    for d in ctx.search_dirs:
        if not d.is_dir():
            ctx.error("command line", "--search-dir", "search folder must exist", str(d))
    if not job.is_file():
        ctx.error(job, None, "VECTO job file must exist")
        ctx.raise_if_any(context="import-vecto")
    job = job.resolve()
    data = ctx.load_json(job)
    if data is None:
        ctx.raise_if_any(context=f"VECTO job {job}")
    b = _Body(ctx, job, data)
    declaration = bool(b.flag("SavedInDeclMode", default=False))
    header_version = _header_file_version(job)
    if table_version == "auto":
        table_version = "vecto-3.0.1" if isinstance(header_version, (int, float)) and header_version <= 2 \
            else "current"
    elif table_version not in TABLE_VERSIONS:
        ctx.error("command line", "--table-version", f"must be one of auto, {', '.join(TABLE_VERSIONS)}",
                  table_version)
    if b.flag("EngineOnlyMode", default=False):
        ctx.unsupported(job, "EngineOnlyMode", "engine-only jobs (use 'python -m pipeline engine-only')", True)
    vehicle_id = sanitize_id(job.stem)
    if not vehicle_id:
        ctx.error(job, None, "file name must give an id of letters, digits or '-'", job.name)

    refs = {}
    for key in ("VehicleFile", "EngineFile", "GearboxFile"):
        ref = b.raw(key)
        if is_no_file(ref):
            ctx.error(job, key, "an engineering job must reference its vehicle, engine and gearbox files", ref)
            refs[key] = None
        else:
            refs[key] = ctx.resolve(ref, job, key)
    engine = _convert_engine(ctx, refs["EngineFile"]) if refs["EngineFile"] else None
    gearbox = _convert_gearbox(ctx, refs["GearboxFile"], engine) if refs["GearboxFile"] else None
    veh_part, veh_records, veh_extras = (_convert_vehicle(ctx, refs["VehicleFile"], declaration)
                                         if refs["VehicleFile"] else ({}, [], {}))

    # vehicle-level settings that touch engine/gearbox
    if "vehicle_idle_speed_rpm" in veh_extras and engine is not None:
        v_idle = veh_extras["vehicle_idle_speed_rpm"]
        if v_idle != engine.yaml.get("idle_speed_rpm"):
            ctx.unsupported(refs["VehicleFile"], "IdlingSpeed",
                            f"a vehicle idling speed ({v_idle} rpm) different from the engine's "
                            f"({engine.yaml.get('idle_speed_rpm')} rpm)", v_idle)
    if veh_extras.get("torque_limits") and gearbox is not None:
        n = len(gearbox.yaml.get("gear_ratios", []))
        cur = list(gearbox.yaml.get("max_input_torque_nm", [None] * n))
        for g, lim in veh_extras["torque_limits"].items():
            if not 1 <= g <= n:
                ctx.error(refs["VehicleFile"], f"TorqueLimits.{g}", f"gear must be 1..{n}", g)
                continue
            cur[g - 1] = lim if cur[g - 1] is None else min(cur[g - 1], lim)
        gearbox.yaml["max_input_torque_nm"] = cur
        ctx.note(refs["VehicleFile"], "TorqueLimits (engine torque limit per gear) merged into the gearbox's "
                                      "max_input_torque_nm (minimum of both)")

    # auxiliaries
    assembly = b.text("AuxiliaryAssembly", default="Classic")
    version = b.text("AuxiliaryVersion", default="CLASSIC")
    classic = _norm(assembly) == "classic" and _norm(version) in ("classic", "")
    if not classic:
        ctx.unsupported(job, "AuxiliaryAssembly", f"advanced (bus) auxiliaries ({assembly!r}/{version!r}); "
                                                  "only the Classic assembly is mapped", assembly)
        b.used.add("AdvancedAuxiliaryFilePath")
    else:
        b.ignore("AdvancedAuxiliaryFilePath", "only used by the advanced (bus) auxiliary assembly; the job "
                                              "uses the Classic assembly")
    auxiliaries = []
    padd = b.num("Padd", default=0.0)
    if padd is not None and padd < 0:
        ctx.error(job, "Padd", "constant auxiliary power must be >= 0", padd)
    elif padd:
        auxiliaries.append({"type": "constant", "name": "Padd (VECTO constant auxiliary load)",
                            "power_w": padd})
    aux = b.raw("Aux", default=[])
    technologies: dict[str, Any] = {}
    if declaration and isinstance(aux, list):
        technologies = _declared_technologies(ctx, job, aux)
        aux = []
    if isinstance(aux, list):
        for i, a in enumerate(aux):
            ident = a.get("ID", i) if isinstance(a, dict) else i
            ctx.unsupported(job, f"Aux[{i}]", f"auxiliary {ident!r} with an auxiliary input file (.vaux: "
                                              "efficiency map fed by a supply-power column of the cycle); "
                                              "give its mean power as Padd instead", a)
    else:
        ctx.error(job, "Aux", "must be a list", aux)
    b.refuse_if("Padd_electric", "electric auxiliary load (Padd_electric)")

    # driver
    driver: dict[str, Any] = {}
    vacc_ref = b.raw("VACC")
    vacc_record = None
    if is_no_file(vacc_ref):
        ctx.note(job, "no VACC file: the schema default acceleration limits apply (Truck.vacc values)")
    else:
        path = ctx.resolve(vacc_ref, job, "VACC")
        if path is not None:
            tab = ctx.csv(path, {"v": ("v",), "acc": ("acc",), "dec": ("dec",)}, 2)
            if tab is not None:
                bad_acc = [i + 1 for i, v in enumerate(tab["acc"]) if not v > 0]
                bad_dec = [i + 1 for i, v in enumerate(tab["dec"]) if not v < 0]
                bad_v = [i + 1 for i, v in enumerate(tab["v"]) if v < 0 or (i and v <= tab["v"][i - 1])]
                if bad_acc:
                    ctx.col.add(path, "acc [m/s²] > 0 (VECTO manual, VACC)", column="acc", rows=bad_acc)
                if bad_dec:
                    ctx.col.add(path, "dec [m/s²] < 0 (VECTO manual, VACC)", column="dec", rows=bad_dec)
                if bad_v:
                    ctx.col.add(path, "v [km/h] >= 0 and strictly increasing", column="v", rows=bad_v)
                driver["acceleration_limits"] = [[v, a, d] for v, a, d in zip(tab["v"], tab["acc"], tab["dec"])]
            vacc_record = FileRecord(f"vehicles/{vehicle_id}.yaml#driver.acceleration_limits", "embedded",
                                     str(path), vacc_ref, str(job), "VACC", _resolution(ctx, path, vacc_ref, job))
    lac = b.sub("LAC")
    if lac.data:
        la: dict[str, Any] = {}
        en = lac.flag("Enabled")
        if en is not None:
            la["enabled"] = en
        for keys, target in ((("PreviewDistanceFactor",), "preview_distance_factor"),
                             (("DF_offset",), "df_offset"), (("DF_scaling",), "df_scaling"),
                             (("MinSpeed",), "min_speed_kmh")):
            v = lac.num(*keys)
            if v is not None:
                la[target] = v
        for k in ("DF_targetSpeedLookup", "Df_velocityDropLookup"):
            lac.refuse_if(k, f"user-defined look-ahead decision-factor table ({k}); the default "
                             "tables of the VECTO manual are used")
        dec = lac.num("Dec")
        df_keys = [k for k in ("PreviewDistanceFactor", "DF_offset", "DF_scaling") if lac.has(k)]
        if dec is not None and not df_keys:
            # older VECTO job: fixed target retardation instead of the decision-factor parameters
            if dec >= 0:
                ctx.error(job, "LAC.Dec", "look-ahead target retardation must be < 0 m/s²", dec)
            else:
                la["model"] = "fixed-deceleration"
                la["deceleration_m_per_s2"] = dec
                ctx.note(job, f"LAC.Dec = {dec} m/s² without decision-factor parameters: look-ahead coasting "
                              "model fixed-deceleration (older VECTO, Driver_LAC.md)")
        elif dec is not None:
            ctx.note(job, f"LAC.Dec = {dec} not used: the job gives the decision-factor parameters "
                          f"({', '.join(df_keys)}) of the current model")
        lac.report_unknown()
        driver["look_ahead_coasting"] = la
    os_ = b.sub("OverSpeedEcoRoll")
    if os_.data:
        ov: dict[str, Any] = {}
        mode = os_.text("Mode")
        if mode is not None:
            if _norm(mode) not in OVERSPEED_MODES:
                ctx.error(job, "OverSpeedEcoRoll.Mode", "mode must be Off, OverSpeed or EcoRoll", mode)
            else:
                ov["mode"] = OVERSPEED_MODES[_norm(mode)]
        for k, target in (("MinSpeed", "min_speed_kmh"), ("OverSpeed", "allowed_overspeed_kmh"),
                          ("UnderSpeed", "underspeed_kmh")):
            v = os_.num(k)
            if v is not None:
                ov[target] = v
        os_.report_unknown()
        driver["overspeed"] = ov
    ssb = b.sub("StartStop")
    if ssb.data:
        ss: dict[str, Any] = {}
        en = ssb.flag("Enabled")
        if en is not None:
            ss["enabled"] = en
        for k, target in (("MaxSpeed", "max_speed_kmh"), ("MinTime", "min_time_s"), ("Delay", "delay_s")):
            v = ssb.num(k)
            if v is not None:
                ss[target] = v
        ssb.report_unknown()
        driver["stop_start"] = ss

    # cycles -> missions
    cycles = b.raw("Cycles", default=[])
    cycle_files: dict[str, Path] = {}
    cycle_records: list[FileRecord] = []
    missions = []
    if declaration:
        ctx.note(job, f"declaration job: the missions, cycles, loadings, auxiliary powers and driver are fixed by "
                      f"the method (table version {table_version}); the job's Cycles {cycles!r}, LAC, "
                      "OverSpeedEcoRoll and VACC are not carried over")
        cycles = []
    elif not isinstance(cycles, list) or not cycles:
        ctx.error(job, "Cycles", "an engineering job must list at least one driving cycle", cycles)
        cycles = []
    for i, ref in enumerate(cycles):
        key = f"Cycles[{i}]"
        if is_no_file(ref) or not isinstance(ref, str):
            ctx.error(job, key, "cycle reference must be a file name", ref)
            continue
        stem = PurePosixPath(ref.replace("\\", "/")).name
        if stem.lower().endswith(".vdri"):
            stem = stem[:-5]
        cid = sanitize_id(stem)
        if not cid:
            ctx.error(job, key, "cycle name must give an id of letters, digits or '-'", ref)
            continue
        if cid in cycle_files or any(m["name"] == cid for m in missions):
            ctx.error(job, key, f"cycle ids must be unique (two cycles give '{cid}')", ref)
            continue
        profile = profiles_override.get(cid) or profiles_override.get(ref) or profiles_override.get(stem)
        if profile is None:
            profile = guess_mission_profile(stem)
        if profile is None:
            ctx.error(job, key, f"mission profile cannot be guessed from the cycle name '{stem}' (names "
                                f"containing Long_Haul, Regional_Delivery, Urban_Delivery, ... are "
                                f"recognised); give it with --mission-profile {cid}=<"
                                f"{'|'.join(MISSION_PROFILES)}>", ref)
        path = ctx.resolve(ref, job, key, suffix=".vdri")
        if path is not None:
            cycle_files[cid] = path
            cycle_records.append(FileRecord(f"cycles/{cid}.vdri", "copy", str(path), ref, str(job), key,
                                            _resolution(ctx, path, ref, job)))
        missions.append({"name": cid, "cycle": cid, "mission_profile": profile or "?",
                         "loadings": ["reference"]})

    b.used.update(k for k in ("VehicleFile", "EngineFile", "GearboxFile", "Cycles") if k in b.data)
    b.report_unknown()
    unused = sorted(ctx.substitutes[k][0] for k in set(ctx.substitutes) - ctx.used_substitutes)
    if unused:
        ctx.notes.append(f"--substitute given but never referenced by the job: {', '.join(unused)}")

    ctx.raise_if_any(context=f"VECTO job {job}")
    assert engine is not None and gearbox is not None  # guaranteed when no violation was recorded

    # ---- assemble the vehicle YAML ------------------------------------------------------------------
    if declaration:
        vehicle = _declaration_vehicle(job, refs["VehicleFile"], veh_part, veh_extras, engine, gearbox,
                                       technologies, driver, table_version)
    vehicle: dict[str, Any] = vehicle if declaration else {
        "name": f"{refs['VehicleFile'].stem} (imported from VECTO job {job.name})"}
    order = ["category", "curb_mass_kg", "body_trailer_mass_kg", "loadings", "cda_m2",
             "cross_wind_correction", "cross_wind_table", "dynamic_wheel_radius_m", "axles"]
    if not declaration:
        vehicle.update({k: veh_part[k] for k in order if k in veh_part})
        vehicle["engine"] = engine.id
        vehicle["gearbox"] = gearbox.id
        if gearbox.shift:
            vehicle["shift"] = gearbox.shift
        if table_version == "vecto-3.0.1":
            # a VECTO 3.0.x job: its launches as VECTO 3.0.1 made them (after a stop the last drive gear when
            # not above the start-gear rule's gear, else gear 1; pipeline.sim.kernel.launch_gear)
            vehicle.setdefault("shift", {})["start_gear_model"] = "vecto-3.0.1"
            ctx.note(job, "VECTO 3.0.x job (header FileVersion <= 2): shift.start_gear_model vecto-3.0.1 "
                          "(VECTO 3.0.1's launch gear)")
        if "retarder" in veh_part:
            vehicle["retarder"] = veh_part["retarder"]
        vehicle["auxiliaries"] = auxiliaries
        if driver:
            vehicle["driver"] = driver
        vehicle["missions"] = missions

    # ---- plan all outputs ---------------------------------------------------------------------------
    planned: dict[str, bytes] = {}
    records: list[FileRecord] = []
    header = (f"# Imported from VECTO job {job.name} by 'python -m pipeline import-vecto'; "
              f"see IMPORT.md for the source of every value.\n")
    planned[f"engines/{engine.id}/engine.yaml"] = (component_header(refs["EngineFile"])
                                                   + _dump(engine.yaml)).encode()
    records.append(FileRecord(f"engines/{engine.id}/engine.yaml", "generated", str(refs["EngineFile"]),
                              b.raw("EngineFile"), str(job), "EngineFile",
                              _resolution(ctx, refs["EngineFile"], b.raw("EngineFile"), job)))
    for target, src in engine.files.items():
        planned[f"engines/{engine.id}/{target}"] = src.read_bytes()
    records += engine.records
    planned[f"gearboxes/{gearbox.id}/gearbox.yaml"] = (component_header(refs["GearboxFile"])
                                                       + _dump(gearbox.yaml)).encode()
    records.append(FileRecord(f"gearboxes/{gearbox.id}/gearbox.yaml", "generated", str(refs["GearboxFile"]),
                              b.raw("GearboxFile"), str(job), "GearboxFile",
                              _resolution(ctx, refs["GearboxFile"], b.raw("GearboxFile"), job)))
    for target, src in gearbox.files.items():
        planned[f"gearboxes/{gearbox.id}/{target}"] = src.read_bytes()
    for target, content in gearbox.generated.items():
        planned[f"gearboxes/{gearbox.id}/{target}"] = content
    records += gearbox.records
    for cid, src in cycle_files.items():
        planned[f"cycles/{cid}.vdri"] = src.read_bytes()
    records += cycle_records
    planned[f"vehicles/{vehicle_id}.yaml"] = (header + _dump(vehicle)).encode()
    records.append(FileRecord(f"vehicles/{vehicle_id}.yaml", "generated", str(refs["VehicleFile"]),
                              b.raw("VehicleFile"), str(job), "VehicleFile",
                              _resolution(ctx, refs["VehicleFile"], b.raw("VehicleFile"), job)))
    for rec in veh_records:
        part = "cross_wind_table" if rec is veh_extras.get("cross_wind_record") else "retarder.loss_table"
        rec.target = f"vehicles/{vehicle_id}.yaml#{part}"
        records.append(rec)
    if vacc_record is not None:
        records.append(vacc_record)
    records.append(FileRecord(f"vehicles/{vehicle_id}.yaml", "generated", str(job), job.name, None,
                              "(job: auxiliaries, driver, missions)", "as referenced"))

    report = ImportReport(job=str(job), out_dir=str(out_dir), vehicle_id=vehicle_id, engine_id=engine.id,
                          gearbox_id=gearbox.id, cycle_ids=list(cycle_files), files=records,
                          substitutions=ctx.substitutions, notes=ctx.notes)

    # ---- conflicts with what is already there ---------------------------------------------------------
    col = Collector()
    for rel, content in planned.items():
        target = out_dir / rel
        if target.exists() and target.read_bytes() != content and not overwrite:
            col.add(target, "existing file differs from the imported one (use --overwrite to replace it)")
    for folder in (f"engines/{engine.id}", f"gearboxes/{gearbox.id}"):
        d = out_dir / folder
        if d.is_dir():
            stale = sorted(p.name for p in d.iterdir()
                           if p.is_file() and f"{folder}/{p.name}" not in planned)
            if stale:
                col.add(d, "component folder must hold only the imported files (the workflow would pick up "
                           "the others)", value=", ".join(stale))
    col.raise_if_any(context=f"VECTO job {job} -> {out_dir}")

    # ---- write ----------------------------------------------------------------------------------------
    for rel, content in planned.items():
        target = out_dir / rel
        if target.exists() and target.read_bytes() == content:
            report.unchanged.append(rel)
            continue
        write_text_atomic(content, target)
        report.written.append(rel)
    _write_logs(out_dir, report)
    return report


class _Dumper(yaml.SafeDumper):
    """Block style, except lists of plain numbers/strings (table rows, ratios), which stay on one line."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(isinstance(v, (int, float, str, type(None))) and not isinstance(v, bool) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow and bool(data))


_Dumper.add_representer(list, _represent_list)


def _dump(obj: Any) -> str:
    return yaml.dump(obj, Dumper=_Dumper, sort_keys=False, allow_unicode=True, default_flow_style=False,
                     width=110)


def _write_logs(out_dir: Path, report: ImportReport) -> None:
    """``import_log.json`` (one entry per imported job, keyed by vehicle id) and ``IMPORT.md`` from it."""
    log_path = out_dir / "import_log.json"
    log: dict[str, Any] = {"imports": {}}
    if log_path.exists():
        try:
            log = json.loads(log_path.read_text())
            log.setdefault("imports", {})
        except (OSError, json.JSONDecodeError):
            log = {"imports": {}}
    log["imports"][report.vehicle_id] = report.as_dict()
    log["imports"] = dict(sorted(log["imports"].items()))
    write_text_atomic((json.dumps(log, indent=2, ensure_ascii=False) + "\n").encode(), log_path)
    write_text_atomic(render_import_md(log).encode(), out_dir / "IMPORT.md")


def render_import_md(log: Mapping[str, Any]) -> str:
    """Human-readable import log (source -> target of every file, substitutions, notes)."""
    lines = ["# Imported VECTO jobs", "",
             "Written by `python -m pipeline import-vecto`; machine-readable copy in `import_log.json`. "
             "See `docs/vecto-import.md` for the key-by-key mapping.", ""]
    for vid, entry in log.get("imports", {}).items():
        lines += [f"## Vehicle `{vid}`", "",
                  f"- job: `{entry['job']}`",
                  f"- engine `{entry['engine']}`, gearbox `{entry['gearbox']}`, cycles "
                  + ", ".join(f"`{c}`" for c in entry["cycles"]), "",
                  "### Files", "", "| target | how | source | referenced as | by / key | resolved |",
                  "|---|---|---|---|---|---|"]
        for f in entry["files"]:
            by = f"{Path(f['referenced_by']).name} / {f.get('key', '')}" if f.get("referenced_by") else \
                f.get("key", "")
            lines.append(f"| `{f['target']}` | {f['how']} | `{f.get('source', '-')}` | "
                         f"`{f.get('referenced_as', '')}` | {by} | {f.get('resolution', '')} |")
        lines += ["", "### Substitutions", ""]
        if entry["substitutions"]:
            lines += [f"- `{s['referenced_as']}` ({Path(s['referenced_by']).name} / {s['key']}) -> "
                      f"`{s['stand_in']}` via {s['via']}" for s in entry["substitutions"]]
        else:
            lines.append("- none")
        lines += ["", "### Notes", ""]
        lines += [f"- {n}" for n in entry["notes"]] or ["- none"]
        lines.append("")
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------------------------
# CLI


def build_parser() -> argparse.ArgumentParser:
    from .cli import description

    p = argparse.ArgumentParser(
        prog="python -m pipeline import-vecto",
        description=description("import-vecto"),
    )
    p.add_argument("job", type=Path, help="VECTO job file (.vecto)")
    p.add_argument("--to", dest="out_dir", type=Path, required=True, metavar="OUT_DIR",
                   help="target inputs/ folder (required)")
    p.add_argument("--search-dir", action="append", default=[], type=Path, metavar="DIR",
                   help="folder to look up missing referenced files by name (repeatable)")
    p.add_argument("--substitute", action="append", default=[], metavar="NAME=PATH",
                   help="stand-in PATH for the referenced file NAME (file name or path as written in the "
                        "job; repeatable)")
    p.add_argument("--mission-profile", action="append", default=[], metavar="CYCLE=PROFILE",
                   help=f"mission profile of a cycle ({', '.join(MISSION_PROFILES)}), overriding the "
                        "guess from the cycle name (repeatable)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace existing files that differ (default: off, stop and list them)")
    p.add_argument("--cross-wind-coefficients", choices=sorted(CROSS_WIND_COEFFICIENTS), default="current",
                   help="generic cross-wind coefficients for CdCorrMode CdofVdecl: current VECTO declaration "
                        "data (default) or those of VECTO 3.0.1 (jobs declared with that release)")
    p.add_argument("--table-version", choices=("auto", *TABLE_VERSIONS), default="auto",
                   help="declaration tables of an imported declaration job (SavedInDeclMode): auto (default; "
                        "vecto-3.0.1 for VECTO 3.0.x job files, header FileVersion <= 2, else current), current "
                        "or vecto-3.0.1")
    return p


def main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv[1:])
    report = import_vecto_job(
        args.job, args.out_dir, search_dirs=args.search_dir,
        substitutes=_parse_pairs(args.substitute, "--substitute"),
        mission_profiles=_parse_pairs(args.mission_profile, "--mission-profile"),
        overwrite=args.overwrite, cross_wind_coefficients=args.cross_wind_coefficients,
        table_version=args.table_version,
    )
    print(f"imported {report.job} -> {report.out_dir}: vehicle {report.vehicle_id}, engine "
          f"{report.engine_id}, gearbox {report.gearbox_id}, cycles {', '.join(report.cycle_ids)} "
          f"({len(report.written)} files written, {len(report.unchanged)} unchanged, "
          f"{len(report.substitutions)} stand-ins; see IMPORT.md)")
    for n in report.notes:
        print(f"note: {n}", file=sys.stderr)
    return 0

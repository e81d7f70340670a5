"""Reading the modal (per-step) simulation results for the audit report.

The modal artifact ``simulation/<batch>/<vehicle>/<mission>.<loading>.modal.parquet`` has one row per simulation
step.  The report needs a handful of its columns; :data:`MODAL_COLUMNS` lists, for each
quantity, the canonical column name first and accepted alternatives after it.  Quantities that are
absent are shown as "not recorded" rather than failing the report, except distance and time, without
which no trace can be drawn.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

#: quantity -> accepted column names (first = canonical, docs/architecture.md conventions).
MODAL_COLUMNS: dict[str, tuple[str, ...]] = {
    "time_s": ("time_s",),
    "dt_s": ("dt_s",),
    "distance_m": ("distance_m",),
    "speed_target_kmh": ("speed_target_kmh", "target_speed_kmh", "v_target_kmh"),
    "speed_kmh": ("speed_kmh", "actual_speed_kmh", "vehicle_speed_kmh", "v_act_kmh"),
    "gradient_percent": ("gradient_percent",),
    "altitude_m": ("altitude_m",),
    "gear": ("gear",),
    "engine_speed_rpm": ("engine_speed_rpm",),
    "engine_torque_nm": ("engine_torque_nm", "torque_nm"),
    "fuel_g_per_h": ("fuel_g_per_h",),
}
REQUIRED = ("time_s", "distance_m")

#: Boolean columns counted as "outside a map or limit" flags: names containing one of these parts
#: (the simulation writes ``flag_full_load``, ``flag_below_motoring``, ``flag_outside_fuel_map``).
FLAG_NAME_PARTS = ("flag_", "outside", "extrapolat", "clamped", "exceed")


def resolve(df: pd.DataFrame) -> dict[str, str]:
    """Quantity -> column of ``df`` for every quantity of :data:`MODAL_COLUMNS` present."""
    out = {}
    for q, names in MODAL_COLUMNS.items():
        for n in names:
            if n in df.columns:
                out[q] = n
                break
    return out


def run_key(path: str | Path) -> tuple[str, str]:
    """(mission, loading) from ``<mission>.<loading>.modal.parquet``."""
    name = Path(path).name
    suffix = ".modal.parquet"
    stem = name[: -len(suffix)] if name.endswith(suffix) else Path(path).stem
    parts = stem.split(".")
    if len(parts) != 2 or not all(parts):
        raise ValueError(f"modal file name is not <mission>.<loading>.modal.parquet: {name}")
    return parts[0], parts[1]


def step_durations(time_s: np.ndarray, dt_s: np.ndarray | None = None) -> np.ndarray:
    """Duration of each step [s]: the ``dt_s`` column when recorded, else forward differences of time
    (last step repeats the previous one)."""
    if dt_s is not None:
        return np.asarray(dt_s, dtype=float)
    t = np.asarray(time_s, dtype=float)
    if t.size < 2:
        return np.zeros_like(t)
    d = np.diff(t)
    return np.append(d, d[-1])


def altitude_from_gradient(distance_m: np.ndarray, gradient_percent: np.ndarray) -> np.ndarray:
    """Altitude [m] relative to the start from the road gradient [%] over distance [m].

    dh = ds · sin(atan(g/100)) (gradient = rise over run, VECTO ``.vdri`` ``<grad>`` column, VDRI.md),
    integrated with the gradient of the step start held over the step.
    """
    s = np.asarray(distance_m, dtype=float)
    g = np.asarray(gradient_percent, dtype=float)
    if s.size == 0:
        return s
    ds = np.diff(s, prepend=s[0])
    slope = np.sin(np.arctan(np.concatenate(([g[0]], g[:-1])) / 100.0))
    return np.cumsum(ds * slope)


def speed_deviation_stats(target_kmh: np.ndarray, actual_kmh: np.ndarray, durations_s: np.ndarray,
                          band_kmh: float = 5.0) -> dict[str, float]:
    """Time-weighted statistics of the speed deviation Δv = v_actual − v_target [km/h].

    Steps with target speed 0 (stops) are excluded.  Returns mean, RMS, min, max [km/h] and the share of
    driving time with Δv < −band (underspeed: power-limited, seed §3.3.2) and Δv > +band (overspeed).
    """
    tv = np.asarray(target_kmh, dtype=float)
    av = np.asarray(actual_kmh, dtype=float)
    w = np.asarray(durations_s, dtype=float)
    mask = (tv > 0) & np.isfinite(tv) & np.isfinite(av)
    if not mask.any() or w[mask].sum() <= 0:
        return {"mean_kmh": float("nan"), "rms_kmh": float("nan"), "min_kmh": float("nan"),
                "max_kmh": float("nan"), "share_under_band": float("nan"), "share_over_band": float("nan"),
                "band_kmh": band_kmh, "driving_time_s": 0.0}
    d, ww = (av - tv)[mask], w[mask]
    tot = ww.sum()
    return {
        "mean_kmh": float(np.sum(d * ww) / tot),
        "rms_kmh": float(np.sqrt(np.sum(d * d * ww) / tot)),
        "min_kmh": float(d.min()),
        "max_kmh": float(d.max()),
        "share_under_band": float(ww[d < -band_kmh].sum() / tot),
        "share_over_band": float(ww[d > band_kmh].sum() / tot),
        "band_kmh": band_kmh,
        "driving_time_s": float(tot),
    }


#: ``driver_action`` values of the modal data in which the driver slows down ahead of a lower target
#: (look-ahead coasting, braking; pipeline.sim driver model).
DECELERATING_ACTIONS = ("coast", "brake", "decelerate", "roll", "eco-roll")


def target_change_mask(target_kmh: np.ndarray, actual_kmh: np.ndarray, band_kmh: float = 5.0,
                       decelerating: np.ndarray | None = None) -> np.ndarray:
    """Steps in which the driver is changing to a new target speed rather than holding one.

    The cycle's target speed is a step function of distance; VECTO's driver model reaches a higher target
    by accelerating (at full load, if need be) and a lower one by coasting and braking ahead of the change
    (look-ahead, VECTO user manual "Driver: Look-Ahead Coasting").  In those phases Δv = v − v_target is
    the size of the target step (up to −85 km/h at a start from standstill), not a tracking error.  Marked
    here:

    - steps with target 0 (stops);
    - backward from a decrease of the target, the steps before it in which the actual speed is more than
      ``band_kmh`` below the old target (coasting/braking ahead of the change);
    - with ``decelerating`` (the driver coasts or brakes, from the modal ``driver_action``), every such
      step more than ``band_kmh`` below the target: slowing down for a lower target that lies between two
      samples of the target trace;
    - forward from the start of the trace, from each change of the target and from the end of each such
      slowing-down phase, the steps until the actual speed is within ``band_kmh`` of the target
      (acceleration to it), while the target stays the same.

    What is left is driving at a held target, where Δv shows where the vehicle cannot hold it
    (power-limited on grades, seed §3.3.2) or runs above it downhill.

    >>> target_change_mask(np.array([0, 80, 80, 80, 80, 50, 50.]), np.array([0, 10, 60, 78, 70, 50, 50.]))
    array([ True,  True,  True, False,  True, False, False])
    """
    tv = np.asarray(target_kmh, dtype=float)
    av = np.asarray(actual_kmh, dtype=float)
    n = tv.size
    mask = ~(tv > 0)
    starts = [0] + list(np.flatnonzero(np.diff(tv) != 0) + 1)  # the trace's start counts as a change
    if decelerating is not None:
        slow = np.asarray(decelerating, dtype=bool) & (av < tv - band_kmh)
        mask |= slow
        starts += list(np.flatnonzero(slow[:-1] & ~slow[1:]) + 1)
    for k in sorted(set(starts)):
        if k > 0 and tv[k] < tv[k - 1]:
            j = k - 1
            while j >= 0 and tv[j] == tv[k - 1] and av[j] < tv[j] - band_kmh:
                mask[j] = True
                j -= 1
        j = k
        while j < n and tv[j] == tv[k] and abs(av[j] - tv[j]) > band_kmh:
            mask[j] = True
            j += 1
    return mask


def speed_tracking_stats(target_kmh: np.ndarray, actual_kmh: np.ndarray, durations_s: np.ndarray,
                         band_kmh: float = 5.0, decelerating: np.ndarray | None = None) -> dict[str, float]:
    """Speed deviation Δv = v_actual − v_target [km/h] while holding a target speed.

    :func:`speed_deviation_stats` over the steps that :func:`target_change_mask` leaves (no stops, no
    acceleration to or deceleration ahead of a new target), plus the time shares of the cycle [-]:
    ``share_holding`` (the steps measured) and ``share_changing`` (moving, but changing target speed).
    """
    tv = np.asarray(target_kmh, dtype=float)
    w = np.asarray(durations_s, dtype=float)
    changing = target_change_mask(tv, actual_kmh, band_kmh, decelerating)
    hold_target = np.where(changing, 0.0, tv)
    out = speed_deviation_stats(hold_target, actual_kmh, w, band_kmh)
    total = float(w.sum())
    moving = float(w[tv > 0].sum())
    out["share_holding"] = out["driving_time_s"] / total if total > 0 else float("nan")
    out["share_changing"] = (moving - out["driving_time_s"]) / total if total > 0 else float("nan")
    return out


def flag_counts(df: pd.DataFrame) -> dict[str, int]:
    """Number of steps flagged in each boolean flag column (outside map / full load, extrapolated ...)."""
    out = {}
    for c in df.columns:
        lc = c.lower()
        if any(p in lc for p in FLAG_NAME_PARTS) and (pd.api.types.is_bool_dtype(df[c])
                                                       or set(pd.unique(df[c].dropna())) <= {0, 1}):
            out[c] = int(np.asarray(df[c].fillna(False), dtype=bool).sum())
    return dict(sorted(out.items()))


def unique_operating_points(speed_rpm: np.ndarray, torque_nm: np.ndarray,
                            speed_step: float = 10.0, torque_step: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Operating points rounded to a (speed_step, torque_step) lattice and deduplicated, sorted.

    Keeps the plot small (cruise repeats the same point thousands of times) without hiding any region
    the engine visited.
    """
    n = np.asarray(speed_rpm, dtype=float)
    t = np.asarray(torque_nm, dtype=float)
    ok = np.isfinite(n) & np.isfinite(t)
    i = np.round(n[ok] / speed_step).astype(np.int64)
    j = np.round(t[ok] / torque_step).astype(np.int64)
    if i.size == 0:
        return np.zeros(0), np.zeros(0)
    # one integer key per lattice point, ordered as (speed, torque): unique on integers, not on rows
    j0, span = j.min(), int(j.max() - j.min()) + 1
    key = np.unique(i * span + (j - j0))
    return (key // span) * speed_step, (key % span + j0) * torque_step


def envelope_indices(series: list, max_points: int = 2000) -> np.ndarray:
    """Indices of a trace to draw: first, last, and per bucket the min and max of every series.

    A plot of ``max_points`` points per series looks the same as one of all the steps at report size, and
    keeping each bucket's extremes keeps every peak (a speed drop, a shift) visible.  Deterministic.

    Parameters
    ----------
    series : list of 1-D arrays (or None)
        Series of equal length (``None`` entries are ignored).
    max_points : int
        Upper bound of points kept per series (about).
    """
    arrays = [np.asarray(a, dtype=float) for a in series if a is not None]
    if not arrays:
        return np.zeros(0, dtype=int)
    n = arrays[0].size
    if n <= max_points:
        return np.arange(n)
    buckets = max(1, max_points // (2 * len(arrays)))
    edges = np.unique(np.linspace(0, n, buckets + 1).astype(int))  # empty buckets dropped
    starts = edges[:-1]
    bucket = np.repeat(np.arange(starts.size), np.diff(edges))  # bucket of each step
    keep = [np.array([0, n - 1])]
    for a in arrays:
        filled = np.where(np.isfinite(a), a, np.nanmean(a) if np.isfinite(a).any() else 0.0)
        for reduce in (np.minimum, np.maximum):
            extreme = reduce.reduceat(filled, starts)
            hit = np.flatnonzero(filled == extreme[bucket])
            # first step of each bucket at its extreme (as argmin/argmax)
            _, first = np.unique(bucket[hit], return_index=True)
            keep.append(hit[first])
    return np.unique(np.concatenate(keep)).astype(int)


def modal_view(df: pd.DataFrame) -> dict[str, np.ndarray | None]:
    """Arrays of the report's quantities (``None`` where not recorded); altitude integrated from the
    gradient when not recorded."""
    cols = resolve(df)
    out: dict[str, np.ndarray | None] = {q: (df[c].to_numpy(dtype=float) if q != "gear" else
                                            df[c].to_numpy(dtype=float)) for q, c in cols.items()}
    for q in MODAL_COLUMNS:
        out.setdefault(q, None)
    if out["altitude_m"] is None and out["gradient_percent"] is not None and out["distance_m"] is not None:
        out["altitude_m"] = altitude_from_gradient(out["distance_m"], out["gradient_percent"])
    return out


def missing_quantities(df: pd.DataFrame) -> list[str]:
    cols = resolve(df)
    return [q for q in REQUIRED if q not in cols]

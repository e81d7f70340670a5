"""Plots of the audit and comparison reports as deterministic, inline-able SVG.

Every function takes plain arrays/frames and returns SVG text; the same data give the same bytes, and
every SVG id is prefixed with the figure id, so many SVGs can live in one HTML page without id clashes.

The audit report's figures (traces, operating points, fuel map, energy and CO2 bars, component maps) are
written by :mod:`pipeline.report.svgchart`: fixed margins, round ticks computed once per axis, one SVG
element per line or marker set, 1–20 ms of CPU per figure (about 6 ms on average).  The fuel map's contour lines and bands are
computed once per report (:class:`FuelMapContours`, contourpy) and drawn by the fuel-map and every
operating-point figure.

The comparison and fleet figures (one job each) are made with :class:`matplotlib.figure.Figure` directly
(no pyplot, no global backend switch) inside an ``rc_context`` that fixes ``svg.hashsalt`` (stable element
ids), ``svg.fonttype = 'none'`` (text stays text: small, searchable, printable) and writes no date
metadata; :func:`figure_svg` prefixes their ids.
"""
from __future__ import annotations

import io
import re
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from .svgchart import Chart, Panel, colormap, nice_ticks, text_width

RC = {
    "svg.hashsalt": "hdv-co2-pipeline",
    "svg.fonttype": "none",
    "svg.image_inline": True,
    "font.family": "DejaVu Sans",
    "font.size": 8.0,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "axes.titlesize": 9.0,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "figure.dpi": 100,
    "path.simplify": True,
    "path.simplify_threshold": 0.2,
}
#: Colour cycle (colour-blind safe, Okabe-Ito).
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

_ID_RE = re.compile(r'\bid="([^"]+)"')
_HREF_RE = re.compile(r'(xlink:href|href)="#([^"]+)"')
_URL_RE = re.compile(r"url\(#([^)]+)\)")


def _new_figure(width_in: float, height_in: float, nrows: int = 1, ncols: int = 1, left_in: float = 0.75,
                bottom_in: float = 0.55, top_in: float = 0.15, **kw):
    """Figure with fixed margins [in] (a fixed layout renders in half the time of constrained layout)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in))
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    fig.subplots_adjust(left=left_in / width_in, right=1.0 - 0.2 / width_in, bottom=bottom_in / height_in,
                        top=1.0 - top_in / height_in, hspace=0.12 if kw.get("sharex") else 0.3)
    return fig, axes


def figure_svg(fig, fig_id: str) -> str:
    """SVG text of ``fig`` for inlining: no XML prolog/DOCTYPE/metadata, ids prefixed with ``fig_id``."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None, "Format": None, "Type": None})
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    text = re.sub(r"<metadata>.*?</metadata>\s*", "", text, flags=re.S)
    text = _ID_RE.sub(lambda m: f'id="{fig_id}-{m.group(1)}"', text)
    text = _HREF_RE.sub(lambda m: f'{m.group(1)}="#{fig_id}-{m.group(2)}"', text)
    text = _URL_RE.sub(lambda m: f"url(#{fig_id}-{m.group(1)})", text)
    text = text.replace("<svg ", f'<svg role="img" aria-labelledby="{fig_id}-caption" ', 1)
    return text.strip() + "\n"


def _render(build, fig_id: str, width_in: float, height_in: float, nrows: int = 1, ncols: int = 1,
            left_in: float = 0.75, bottom_in: float = 0.55, top_in: float = 0.15, font_size: float | None = None,
            **kw) -> str:
    import matplotlib

    rc = dict(RC, **({"font.size": font_size, "legend.fontsize": font_size - 1} if font_size else {}))
    with matplotlib.rc_context(rc):
        fig, axes = _new_figure(width_in, height_in, nrows, ncols, left_in, bottom_in, top_in, **kw)
        build(fig, axes)
        return figure_svg(fig, fig_id)


def _no_data(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="#666666")
    ax.set_xticks([])
    ax.set_yticks([])


# ------------------------------------------------------------------------------------------------
# Audit report figures (pipeline.report.svgchart: fixed layout, SVG written directly)

RIGHT_IN = 0.2  # right margin of a figure without colour bar [in]


def _stack(chart: Chart, ratios: Sequence[float], left_in: float = 0.75, bottom_in: float = 0.55,
           top_in: float = 0.15, right_in: float = RIGHT_IN, gap_in: float = 0.17) -> list[Panel]:
    """Panels stacked top to bottom with heights in ``ratios`` (shared x axis: tick labels on the last)."""
    total = chart.height / 72.0 - bottom_in - top_in - gap_in * (len(ratios) - 1)
    panels, top = [], top_in
    for k, r in enumerate(ratios):
        h = total * r / sum(ratios)
        p = chart.panel(left_in, chart.height / 72.0 - top - h, right_in, top)
        p.show_xticklabels = k == len(ratios) - 1
        panels.append(p)
        top += h + gap_in
    return panels


def _share_x(panels: Sequence[Panel]) -> None:
    """One x range and one set of x ticks for all ``panels`` (the union of their data ranges)."""
    lims = [p.limits()[0] for p in panels if any(b[0] == "x" for b in p._bounds)]
    if not lims:
        return
    lim = (min(l[0] for l in lims), max(l[1] for l in lims))
    ticks = panels[-1]._ticks("x", lim)
    for p in panels:
        p.xlim = lim
        p.xticks = ticks


def speed_altitude_svg(fig_id: str, distance_m, target_kmh, actual_kmh, altitude_m) -> str:
    """Target and actual speed [km/h] and altitude [m] over distance [km]."""
    chart = Chart(7.5, 3.8)
    ax1, ax2 = _stack(chart, (2, 1), top_in=0.3)
    s_km = np.asarray(distance_m, dtype=float) / 1000.0
    if target_kmh is not None:
        ax1.plot(s_km, target_kmh, COLOURS[1], 0.9, label="target speed")
    if actual_kmh is not None:
        ax1.plot(s_km, actual_kmh, COLOURS[0], 0.9, label="actual speed")
    if target_kmh is None and actual_kmh is None:
        ax1.no_data("speed not recorded")
    ax1.ylabel = "speed [km/h]"
    ax1.legend("lower right", ncols=2, outside=True)  # above the axes, clear of the traces
    _lower_trace(ax1, ax2, s_km, altitude_m, COLOURS[2], 0.9, "altitude [m]", "distance [km]",
                 "altitude/gradient not recorded")
    return chart.svg(fig_id)


def _lower_trace(ax1, ax2, x, y, colour, width, ylabel, xlabel, missing):
    """The lower panel of two stacked panels sharing ``x``: the trace ``y`` (or a no-data note), its labels,
    the x range of the data, and the shared x axis."""
    if y is not None:
        ax2.plot(x, y, colour, width)
    else:
        ax2.no_data(missing)
    ax2.ylabel = ylabel
    ax2.xlabel = xlabel
    if np.isfinite(x).any():
        ax2._bounds.append(("x", float(np.nanmin(x)), float(np.nanmax(x))))
    _share_x([ax1, ax2])


def gear_engine_speed_svg(fig_id: str, time_s, gear, engine_speed_rpm) -> str:
    """Gear [-] and engine speed [rpm] over time [s]."""
    chart = Chart(7.5, 3.6)
    ax1, ax2 = _stack(chart, (1, 1))
    t = np.asarray(time_s, dtype=float)
    if gear is not None:
        g = np.asarray(gear, dtype=float)
        ax1.plot(t, g, COLOURS[4], 0.8, step=True)
        top = float(np.nanmax(g)) if np.isfinite(g).any() else 1.0
        ax1.ylim = (-0.5, top + 0.05 * (top + 0.5))
        ax1.y_integer = True
    else:
        ax1.no_data("gear not recorded")
    ax1.ylabel = "gear [-]"
    _lower_trace(ax1, ax2, t, engine_speed_rpm, COLOURS[0], 0.7, "engine speed [rpm]", "time [s]",
                 "engine speed not recorded")
    return chart.svg(fig_id)


def _grid_arrays(grid: pd.DataFrame):
    g = grid.sort_values(["engine_speed_rpm", "torque_nm"])
    n = np.unique(g["engine_speed_rpm"].to_numpy(dtype=float))
    t = np.unique(g["torque_nm"].to_numpy(dtype=float))
    z = np.full((t.size, n.size), np.nan)
    ii = np.searchsorted(n, g["engine_speed_rpm"].to_numpy(dtype=float))
    jj = np.searchsorted(t, g["torque_nm"].to_numpy(dtype=float))
    vals = g["fuel_g_per_h"].to_numpy(dtype=float)
    if "inside_hull" in g.columns:
        vals = np.where(g["inside_hull"].to_numpy(dtype=bool), vals, np.nan)
    z[jj, ii] = vals
    return n, t, z


def fuel_levels(lo: float, hi: float, target: int = 10) -> np.ndarray:
    """Contour levels [g/h] at round values (multiples of 1, 2 or 5 × 10^k) between ``lo`` and ``hi``."""
    levels = nice_ticks(lo, hi, target, steps=(1, 2, 5, 10))
    levels = levels[(levels > lo) & (levels < hi)]
    return levels if levels.size >= 2 else np.linspace(lo, hi, 12)


def _dedupe(seg: np.ndarray) -> np.ndarray:
    """A contour line without repeated consecutive points."""
    if len(seg) < 2:
        return seg
    keep = np.ones(len(seg), dtype=bool)
    keep[1:] = np.any(np.diff(seg, axis=0) != 0, axis=1)
    return seg[keep]


class FuelMapContours:
    """Contour lines (and filled bands) of a fuel-map grid at :func:`fuel_levels`, computed once per
    report with contourpy and drawn by every figure on the map.  ``allsegs[i]`` are the lines [(x, y)
    arrays of n × 2] of ``levels[i]``; ``bands[i]`` the rings of the area between ``levels[i]`` and
    ``levels[i + 1]`` (the first band from the map's minimum, the last up to its maximum)."""

    def __init__(self, grid: pd.DataFrame | None):
        self.levels: np.ndarray = np.zeros(0)
        self.allsegs: list[list[np.ndarray]] = []
        self.bands: list[list[np.ndarray]] = []
        self.band_edges: list[float] = []
        self.speed = self.torque = None
        if grid is None or not len(grid):
            return
        n, t, z = _grid_arrays(grid)
        if not (np.isfinite(z).sum() >= 4 and n.size >= 2 and t.size >= 2):
            return
        import contourpy

        zmin, zmax = float(np.nanmin(z)), float(np.nanmax(z))
        self.speed, self.torque = n, t
        self.levels = fuel_levels(zmin, zmax)
        gen = contourpy.contour_generator(n, t, np.ma.masked_invalid(z), line_type=contourpy.LineType.Separate,
                                          fill_type=contourpy.FillType.OuterCode)
        self.allsegs = [[_dedupe(np.asarray(s, dtype=float)) for s in gen.lines(float(v))] for v in self.levels]
        self.band_edges = [zmin] + [float(v) for v in self.levels] + [zmax]
        for a, b in zip(self.band_edges[:-1], self.band_edges[1:]):
            rings = []
            points, codes = gen.filled(a, b)
            for pts, cds in zip(points, codes):
                starts = list(np.flatnonzero(np.asarray(cds) == 1)) + [len(cds)]
                rings += [np.asarray(pts[i:j], dtype=float) for i, j in zip(starts[:-1], starts[1:]) if j - i >= 3]
            self.bands.append(rings)

    @property
    def defined(self) -> bool:
        return self.levels.size > 0


def contour_label_positions(cs, speed: np.ndarray, torque: np.ndarray, min_gap: float = 0.09) -> list:
    """One label position per contour level, away from the full-load edge and from the other labels.

    Automatic placement puts the labels of the high levels where the lines crowd together along the
    full-load curve.  Here each level's label goes to the point of its line that lies deepest inside the
    map (largest distance, in axis-normalised units, to the edge of the defined region), and a level whose
    best point is closer than ``min_gap`` to a label already placed gets none.  Deterministic.  ``cs`` has
    the lines per level as ``cs.allsegs`` (:class:`FuelMapContours`).  Returns (x, y, level index).
    """
    x0, x1 = float(np.min(speed)), float(np.max(speed))
    y0, y1 = float(np.min(torque)), float(np.max(torque))
    sx, sy = max(x1 - x0, 1e-9), max(y1 - y0, 1e-9)
    segs_by_level = cs.allsegs
    # edge of the region: every vertex of every contour path is inside it; its edge is approximated by the
    # outline of all the lines' end points (contour lines end on the edge of the defined region)
    ends = [seg[i] for segs in segs_by_level for seg in segs if len(seg) >= 2 for i in (0, -1)]
    if not ends:
        return []
    edge = np.array(ends, dtype=float)
    edge = np.column_stack([(edge[:, 0] - x0) / sx, (edge[:, 1] - y0) / sy])
    placed: list[tuple[float, float]] = []
    out = []
    order = sorted(range(len(segs_by_level)), key=lambda i: -i)  # high levels first: they have least room
    for i in order:
        cand = [np.asarray(seg, dtype=float) for seg in segs_by_level[i] if len(seg) >= 3]
        if not cand:
            continue
        pts = np.concatenate(cand)
        u = np.column_stack([(pts[:, 0] - x0) / sx, (pts[:, 1] - y0) / sy])
        d_edge = np.min(np.hypot(u[:, None, 0] - edge[None, :, 0], u[:, None, 1] - edge[None, :, 1]), axis=1)
        if placed:
            pl = np.array(placed)
            d_lab = np.min(np.hypot(u[:, None, 0] - pl[None, :, 0], u[:, None, 1] - pl[None, :, 1]), axis=1)
        else:
            d_lab = np.full(len(u), np.inf)
        score = np.where(d_lab >= min_gap, np.minimum(d_edge, d_lab), -np.inf)
        k = int(np.argmax(score))
        if not np.isfinite(score[k]):
            continue
        placed.append((float(u[k, 0]), float(u[k, 1])))
        out.append((float(pts[k, 0]), float(pts[k, 1]), i))
    return out


def _fuel_map_panel(ax: Panel, contours: FuelMapContours, full_load: pd.DataFrame | None, filled: bool) -> None:
    if contours.defined:
        lv = contours.levels
        lo, hi = contours.band_edges[0], contours.band_edges[-1]
        span = (hi - lo) or 1.0
        if filled:
            for a, b, rings in zip(contours.band_edges[:-1], contours.band_edges[1:], contours.bands):
                if rings:
                    ax.polygons([(r[:, 0], r[:, 1]) for r in rings], colormap("viridis", ((a + b) / 2 - lo) / span),
                                opacity=0.85)
            ax.colour_bar("fuel [g/h]", "viridis", lo, hi, levels=contours.band_edges, ticks=[float(v) for v in lv])
        else:
            for v, segs in zip(lv, contours.allsegs):
                colour = colormap("viridis", (float(v) - float(lv[0])) / ((float(lv[-1]) - float(lv[0])) or 1.0))
                for seg in segs:
                    ax.plot(seg[:, 0], seg[:, 1], colour, 0.6)
            for x, y, i in contour_label_positions(contours, contours.speed, contours.torque):
                ax.text(x, y, f"{float(lv[i]):.0f}", size=6.5, colour=colormap(
                    "viridis", (float(lv[i]) - float(lv[0])) / ((float(lv[-1]) - float(lv[0])) or 1.0)),
                    anchor="middle", halo=True)
    if full_load is not None and len(full_load):
        fl = full_load.sort_values("engine_speed_rpm")
        ax.plot(fl["engine_speed_rpm"], fl["max_torque_nm"], "#000000", 1.2, label="full load")
        ax.plot(fl["engine_speed_rpm"], fl["motoring_torque_nm"], "#000000", 1.0, dash="3.7,1.6", label="motoring")
        lo, hi = float(fl["motoring_torque_nm"].min()), float(fl["max_torque_nm"].max())
        ax.ylim = (lo - 0.08 * (hi - lo), hi + 0.12 * (hi - lo))
    ax.xlabel = "engine speed [rpm]"
    ax.ylabel = "engine torque [N·m]"


def operating_points_svg(fig_id: str, grid: pd.DataFrame | None, full_load: pd.DataFrame | None,
                         speed_rpm, torque_nm, contours: FuelMapContours | None = None) -> str:
    """Engine operating points on the fuel map (g/h contours) with full-load and motoring curves
    (``contours`` of ``grid``: computed here unless given)."""
    chart = Chart(7.5, 3.8)
    ax = chart.panel(0.75, 0.55, RIGHT_IN, 0.15)
    _fuel_map_panel(ax, contours if contours is not None else FuelMapContours(grid), full_load, filled=False)
    if speed_rpm is not None and torque_nm is not None and len(speed_rpm):
        ax.scatter(speed_rpm, torque_nm, COLOURS[1], size=1.0, opacity=0.6, label="operating points")
        # never hide a point outside the curves: widen the limits to every operating point
        (x0, x1), (y0, y1) = ax.limits()
        ax.ylim = (min(y0, float(np.min(torque_nm))), max(y1, float(np.max(torque_nm))))
        ax.xlim = (min(x0, float(np.min(speed_rpm))), max(x1, float(np.max(speed_rpm))))
    ax.legend("upper right")
    return chart.svg(fig_id)


ENERGY_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("air drag", ("e_air_kwh",)),
    ("rolling resistance", ("e_roll_kwh",)),
    ("gradient", ("e_grad_kwh",)),
    ("vehicle inertia", ("e_inertia_kwh",)),
    ("brakes", ("e_brake_kwh",)),
    ("drivetrain losses", ("e_gbx_axl_loss_kwh", "e_ret_loss_kwh", "e_clutch_loss_kwh")),
    ("auxiliaries", ("e_aux_kwh",)),
)


def energy_groups(row: Mapping[str, float]) -> list[tuple[str, float]]:
    """Energy terms of a summary row grouped for the bar chart [kWh]; further ``e_<name>_kwh`` loss
    columns (beyond the standard summary energies) go to their own bar."""
    known = {c for _, cols in ENERGY_GROUPS for c in cols} | {"e_fcmap_pos_kwh", "e_fcmap_neg_kwh"}
    out = [(label, float(sum(float(row.get(c, 0.0) or 0.0) for c in cols))) for label, cols in ENERGY_GROUPS]
    from .labels import label

    for k in sorted(row):
        if k.startswith("e_") and k.endswith("_kwh") and k not in known:
            out.append((label(k), float(row[k])))
    return out


def energy_breakdown_svg(fig_id: str, series: Sequence[tuple[str, list[tuple[str, float]]]]) -> str:
    """Grouped horizontal bar chart of the energy breakdown [kWh]; ``series`` = [(loading, groups)]."""
    names = [g for g, _ in series[0][1]] if series else []
    left = max([1.9] + [text_width(g, 8.0) / 72.0 + 0.2 for g in names])  # room for the longest group name
    chart = Chart(7.5, 0.45 * 8 + 0.8)
    ax = chart.panel(left, 0.55, RIGHT_IN, 0.15)
    if not series:
        ax.no_data("no energy data")
        return chart.svg(fig_id)
    labels = [g for g, _ in series[0][1]]
    y = np.arange(len(labels))
    h = 0.8 / len(series)
    for i, (name, groups) in enumerate(series):
        vals = [v for _, v in groups]
        ax.bars(y + (i - (len(series) - 1) / 2) * h, vals, h, COLOURS[i % len(COLOURS)], horizontal=True, label=name)
    ax.yticks = (list(map(float, y)), labels)
    ax.ylim = (-0.6, len(labels) - 0.4)
    ax.invert_y = True
    ax.vline(0.0, "#000000", 0.6)
    ax.xlabel = "energy over the cycle [kWh]"
    ax.legend("lower right")
    return chart.svg(fig_id)


def co2_summary_svg(fig_id: str, rows: Sequence[Mapping], weighted_g_per_km: float | None,
                    weighted_label: str = "weighted") -> str:
    """CO2 [g/km] per mission × loading with the weighted result as a line (legend ``weighted_label``)."""
    chart = Chart(7.5, 3.3)
    ax = chart.panel(0.75, 0.7, RIGHT_IN, 0.4)
    labels = [f"{r['mission']}\n{r['loading']}" for r in rows]
    vals = [float(r["co2_g_per_km"]) for r in rows]
    x = np.arange(len(rows), dtype=float)
    ax.bars(x, vals, 0.6, COLOURS[0])
    ax.xticks = (list(x), labels)
    ax.xlim = (-0.6, len(rows) - 0.4) if rows else (0.0, 1.0)
    ax.y_margin = 0.05
    if weighted_g_per_km is not None:
        ax.hline(weighted_g_per_km, COLOURS[1], 1.2, dash="4.4,1.9",
                 label=f"{weighted_label} {weighted_g_per_km:.1f} g/km")
        ax.legend("lower left", outside=True)
    (y0, y1) = ax.limits()[1]
    ax.ylim = (0.0, y1)
    ax.ylabel = "CO₂ [g/km]"
    return chart.svg(fig_id)


# ------------------------------------------------------------------------------------------------
# Components


def fuel_map_svg(fig_id: str, grid: pd.DataFrame | None, full_load: pd.DataFrame | None,
                 points: pd.DataFrame | None, contours: FuelMapContours | None = None) -> str:
    """Fuel map [g/h] (filled contours on the dense grid) with the measured points and the curves."""
    chart = Chart(7.5, 4.0)
    ax = chart.panel(0.75, 0.55, 1.05, 0.15)
    _fuel_map_panel(ax, contours if contours is not None else FuelMapContours(grid), full_load, filled=True)
    if points is not None and len(points):
        ax.scatter(points["engine_speed_rpm"], points["torque_nm"], "#ffffff", size=1.6, edge="#000000",
                   edge_width=0.4, label="measured points")
    ax.legend("upper right")
    return chart.svg(fig_id)


def _loss_lines(loss_map: pd.DataFrame, gear: int):
    d = loss_map[loss_map["gear"] == gear]
    speeds = np.unique(d["input_speed_rpm"].to_numpy(dtype=float))
    ref = speeds[np.argmin(np.abs(speeds - np.median(speeds)))]
    line = d[d["input_speed_rpm"] == ref].sort_values("input_torque_nm")
    return ref, line["input_torque_nm"].to_numpy(dtype=float), line["torque_loss_nm"].to_numpy(dtype=float)


def loss_maps_svg(fig_id: str, loss_map: pd.DataFrame) -> str:
    """Torque loss [N·m] over input torque per gear (left) and of the axle (gear 0, right, on its own axes:
    its input torque range is the gearbox output's, about ten times the gears'), at the grid speed nearest
    each map's median grid speed.  Gears in sequential colours with the gear number at the line end;
    legend below the axes."""
    gears_all = [int(g) for g in pd.unique(loss_map["gear"])]
    gears = sorted(g for g in gears_all if g != 0)
    rows = -(-len(gears) // 4)
    bottom = 0.75 + 0.17 * max(rows, 1)
    width, height, left, top, right = 7.5, 3.4 + 0.17 * max(rows, 1), 0.7, 0.3, RIGHT_IN
    chart = Chart(width, height)
    inner = width - left - right
    gap = 0.32 * inner / (3.2 + 0.32)  # wspace 0.32 of the mean panel width
    w_gear = (inner - gap) * 2.2 / 3.2
    ax = chart.panel(left, bottom, width - left - w_gear, top)
    axa = chart.panel(left + w_gear + gap, bottom, right, top)
    ends = []
    for i, g in enumerate(gears):
        ref, x, y = _loss_lines(loss_map, g)
        colour = colormap("viridis", 0.9 * i / max(1, len(gears) - 1))
        ax.plot(x, y, colour, 1.0, label=f"gear {g} @ {ref:.0f} rpm")
        if x.size:
            ends.append((float(y[-1]), float(x[-1]), g, colour))
    # gear number at the line end, unless it would sit on another's (lines that coincide: legend only)
    if ends:
        span = max(e[0] for e in ends) - min(min(e[0] for e in ends), 0.0) or 1.0
        last = None
        for y_end, x_end, g, colour in sorted(ends):
            if last is None or y_end - last >= 0.05 * span:
                ax.text(x_end, y_end, str(g), size=6.5, colour=colour, dx=2.0)
                last = y_end
    if not gears:
        ax.no_data("no gear loss maps")
    ax.xlabel = "gearbox input torque [N·m]"
    ax.ylabel = "torque loss [N·m]"
    ax.title = "gearbox, per gear"
    ax.x_margin = 0.08
    if 0 in set(gears_all):
        ref, x, y = _loss_lines(loss_map, 0)
        axa.plot(x, y, COLOURS[1], 1.2, label=f"axle @ {ref:.0f} rpm")
        axa.title = f"axle @ {ref:.0f} rpm"
    else:
        axa.no_data("no axle loss map")
    axa.xlabel = "axle input torque [N·m]"
    axa.ylabel = "torque loss [N·m]"
    if ax.handles:
        chart.legend(ax.handles, ncols=min(4, len(ax.handles)), size=7.0)
    return chart.svg(fig_id)


def alternator_map_svg(fig_id: str, alt: pd.DataFrame) -> str:
    """Alternator efficiency [-] over electrical power [W] at each alternator speed of the grid."""
    chart = Chart(7.5, 3.4)
    ax = chart.panel(0.75, 0.55, RIGHT_IN, 0.15)
    speeds = np.unique(alt["alternator_speed_rpm"].to_numpy(dtype=float))
    step = max(1, int(np.ceil(speeds.size / 8)))
    for i, n in enumerate(speeds[::step]):
        d = alt[alt["alternator_speed_rpm"] == n].sort_values("electrical_power_w")
        ax.plot(d["electrical_power_w"], d["efficiency"], COLOURS[i % len(COLOURS)], 0.9, label=f"{n:.0f} rpm")
    if "measured" in alt.columns:
        m = alt[alt["measured"].astype(bool)]
        ax.scatter(m["electrical_power_w"], m["efficiency"], "#000000", size=1.6, label="measured")
    ax.xlabel = "electrical power [W]"
    ax.ylabel = "efficiency [-]"
    ax.legend("lower right", ncols=3)
    return chart.svg(fig_id)


def whr_map_svg(fig_id: str, whr: pd.DataFrame) -> str:
    """WHR electrical power [kW] over exhaust enthalpy flow [kW], coloured by exhaust temperature."""
    chart = Chart(7.5, 3.4)
    ax = chart.panel(0.75, 0.55, 1.15, 0.15)
    temp = whr["exhaust_temperature_c"].to_numpy(dtype=float)
    lo, hi = (float(np.nanmin(temp)), float(np.nanmax(temp))) if np.isfinite(temp).any() else (0.0, 1.0)
    span = (hi - lo) or 1.0
    ax.scatter(whr["exhaust_enthalpy_flow_kw"], whr["electrical_power_kw"],
               [colormap("plasma", (v - lo) / span) for v in temp], size=1.8)
    ax.colour_bar("exhaust temperature [°C]", "plasma", lo, hi)
    ax.xlabel = "exhaust enthalpy flow [kW]"
    ax.ylabel = "WHR electrical power [kW]"
    return chart.svg(fig_id)


def comparison_svg(fig_id: str, comp: pd.DataFrame) -> str:
    """FC change [%] against the baseline per variant and mission × loading (negative = saving)."""
    def build(fig, axes):
        ax = axes[0, 0]
        var = comp[comp["role"] == "variant"]
        if var.empty:
            _no_data(ax, "no variants")
            return
        runs = list(dict.fromkeys(zip(var["mission"], var["loading"])))
        names = list(dict.fromkeys(var["vehicle"]))
        x = np.arange(len(runs))
        w = 0.8 / len(names)
        for i, name in enumerate(names):
            d = var[var["vehicle"] == name].set_index(["mission", "loading"])
            vals = [float(d.loc[r, "fc_change_percent"]) if r in d.index else np.nan for r in runs]
            bars = ax.bar(x + (i - (len(names) - 1) / 2) * w, vals, width=w, color=COLOURS[i % len(COLOURS)],
                          label=name)
            ax.bar_label(bars, fmt="%.1f", fontsize=7.5, padding=1.5)
        ax.set_xticks(x, [f"{m}\n{l}" for m, l in runs])
        ax.axhline(0, color="#000000", lw=0.6)
        ax.set_ylabel("FC change against the baseline [%]")
        ax.margins(y=0.12)
        # legend above the axes, clear of the bars
        ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.01), ncols=min(3, len(names)), fontsize=8,
                  borderaxespad=0.0)
    n_names = len(set(comp.loc[comp["role"] == "variant", "vehicle"]))
    top = 0.3 + 0.2 * max(1, -(-n_names // 3))
    return _render(build, fig_id, 7.5, 3.6 + top, bottom_in=0.7, top_in=top, font_size=9.0)

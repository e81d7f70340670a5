"""The audit report's SVG chart writer (pipeline.report.svgchart) and the figures drawn with it."""
import re
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

from pipeline.report import plots
from pipeline.report.svgchart import Chart, colormap, nice_ticks, tick_text

SVG = "{http://www.w3.org/2000/svg}"


def _paths(svg: str) -> list[str]:
    return [e.attrib["d"] for e in ET.fromstring(svg).iter(f"{SVG}path")]


def _points(d: str) -> list[list[tuple[float, float]]]:
    """Sub-paths of an M/L path as lists of points."""
    out = []
    for cmd, x, y in re.findall(r"([ML])(-?[\d.]+) (-?[\d.]+)", d):
        if cmd == "M":
            out.append([])
        out[-1].append((float(x), float(y)))
    return out


@pytest.mark.parametrize("lo, hi, nbins, integer, expected", [
    (0.0, 97.0, 5, False, [0, 20, 40, 60, 80, 100]),      # (97 - 0) / 5 = 19.4 -> step 20
    (-0.3, 1.7, 4, False, [-0.5, 0, 0.5, 1.0, 1.5, 2.0]),  # 2.0 / 4 = 0.5
    (0.0, 230.0, 9, False, [0, 50, 100, 150, 200, 250]),  # 25.6 > 25: the next step of 1, 2, 2.5, 5 × 10 is 50
    (0.0, 3.2, 8, True, [0, 1, 2, 3, 4]),                 # 0.4 -> integers only: step 1
])
def test_nice_ticks_round_steps(lo, hi, nbins, integer, expected):
    assert nice_ticks(lo, hi, nbins, integer).tolist() == pytest.approx(expected)


def test_nice_ticks_fuel_levels_use_1_2_5_steps():
    # 1234..61234 g/h in at most 10 intervals: 6000 -> step 10 000 (2.5 is not a contour step)
    assert plots.fuel_levels(1234.0, 61234.0).tolist() == [10000, 20000, 30000, 40000, 50000, 60000]


def test_tick_text_fewest_decimals_and_minus_sign():
    assert tick_text([0, 0.5, 1]) == ["0.0", "0.5", "1.0"]
    assert tick_text([-1000, 0, 1000]) == ["\u22121000", "0", "1000"]
    assert tick_text([2.5, 5.0, 7.5]) == ["2.5", "5.0", "7.5"]
    assert tick_text([-0.0]) == ["0"]


def test_colormap_matches_matplotlib_within_six_of_255():
    from matplotlib import colormaps

    for name in ("viridis", "plasma"):
        for x in np.linspace(0, 1, 101):
            ref = np.array(colormaps[name](float(x))[:3]) * 255
            got = np.array([int(colormap(name, x)[k:k + 2], 16) for k in (1, 3, 5)])
            assert np.abs(got - ref).max() <= 6, (name, x, got, ref)
    assert colormap("viridis", -1) == colormap("viridis", 0) == "#440154"
    assert colormap("viridis", 2) == "#fde725"


def test_line_maps_data_to_the_panel_box():
    chart = Chart(5.0, 3.0)  # 360 × 216 pt
    ax = chart.panel(1.0, 0.5, 0.5, 0.25)  # box: x 72..324, y 18..180 [pt]
    ax.xlim, ax.ylim = (0.0, 10.0), (0.0, 10.0)
    ax.plot([0.0, 5.0, 10.0], [0.0, 5.0, 10.0], "#ff0000")
    line = [d for d in _paths(chart.svg("f")) if d.startswith("M72 180")]
    assert _points(line[0]) == [[(72.0, 180.0), (198.0, 99.0), (324.0, 18.0)]]


def test_non_finite_points_break_the_line_and_steps_hold_the_value():
    chart = Chart(5.0, 3.0)
    ax = chart.panel(1.0, 0.5, 0.5, 0.25)
    ax.xlim, ax.ylim = (0.0, 4.0), (0.0, 4.0)
    ax.plot([0.0, 1.0, 2.0, 3.0, 4.0], [1.0, 1.0, np.nan, 1.0, 1.0], "#ff0000")
    ax.plot([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], "#00ff00", step=True)
    svg = chart.svg("f")
    red = [e.attrib["d"] for e in ET.fromstring(svg).iter(f"{SVG}path") if e.attrib.get("stroke") == "#ff0000"]
    assert len(_points(red[0])) == 2  # two pieces, none through the gap
    green = [e.attrib["d"] for e in ET.fromstring(svg).iter(f"{SVG}path") if e.attrib.get("stroke") == "#00ff00"]
    # x: 0, 1, 2 -> 72, 135, 198 pt; y: 1, 2, 3 -> 139.5, 99, 58.5 pt (box height 162 pt over 4 units)
    assert _points(green[0]) == [[(72.0, 139.5), (135.0, 139.5), (135.0, 99.0), (198.0, 99.0), (198.0, 58.5)]]


def test_automatic_range_adds_five_percent_and_ticks_inside():
    chart = Chart(5.0, 3.0)
    ax = chart.panel(1.0, 0.5, 0.5, 0.25)
    ax.plot([0.0, 100.0], [-20.0, 20.0], "#000000")
    (x0, x1), (y0, y1) = ax.limits()
    assert (x0, x1) == pytest.approx((-5.0, 105.0)) and (y0, y1) == pytest.approx((-22.0, 22.0))
    xt, _ = ax._ticks("x", (x0, x1))
    assert xt and all(x0 <= v <= x1 for v in xt) and 0.0 in xt and 100.0 in xt


def test_svg_is_valid_deterministic_escaped_and_ids_prefixed():
    def make():
        chart = Chart(4.0, 3.0)
        ax = chart.panel(0.75, 0.55, 0.2, 0.15)
        ax.plot([0, 1, 2], [3, 1, 2], "#0072B2", label="a < b & c")
        ax.scatter([0.5, 1.5, np.nan], [1, 2, 3], "#D55E00", label="points")
        ax.xlabel, ax.ylabel = "x [s]", "y \"quoted\" [m]"
        ax.legend("upper right")
        return chart.svg("fig-x")

    a, b = make(), make()
    assert a == b
    root = ET.fromstring(a)
    texts = [t.text for t in root.iter(f"{SVG}text")]
    assert "a < b & c" in texts and 'y "quoted" [m]' in texts and "x [s]" in texts
    assert all(i.startswith("fig-x-") for i in re.findall(r'\bid="([^"]+)"', a))
    assert root.attrib["aria-labelledby"] == "fig-x-caption"
    # the two finite scatter points: two circles (each two arcs) in one path
    marker = [e.attrib["d"] for e in root.iter(f"{SVG}path") if e.attrib.get("fill") == "#D55E00"]
    assert marker[0].count("M") == 2 and marker[0].count("a") == 4


def test_horizontal_bars_are_proportional_and_start_at_zero():
    chart = Chart(5.0, 3.0)
    ax = chart.panel(1.0, 0.5, 0.5, 0.25)
    ax.xlim, ax.ylim = (-10.0, 30.0), (-0.5, 1.5)
    ax.bars([0.0, 1.0], [30.0, -10.0], 0.5, "#123456", horizontal=True)
    d = [e.attrib["d"] for e in ET.fromstring(chart.svg("f")).iter(f"{SVG}path") if e.attrib.get("fill") == "#123456"]
    rects = re.findall(r"M(-?[\d.]+) (-?[\d.]+)H(-?[\d.]+)V(-?[\d.]+)H", d[0])
    # x: -10 .. 30 over 72 .. 324 pt: zero at 135 pt, 30 at 324 pt, -10 at 72 pt
    assert [(float(a), float(c)) for a, _, c, _ in rects] == [(135.0, 324.0), (72.0, 135.0)]


def test_fuel_map_contours_of_a_plane_are_straight_lines_at_the_levels():
    # fuel = 20 · speed [g/h]: the contour of level L is the vertical line speed = L / 20
    n = np.arange(600.0, 2201.0, 100.0)
    t = np.arange(0.0, 2001.0, 250.0)
    nn, tt = np.meshgrid(n, t)
    grid = pd.DataFrame({"engine_speed_rpm": nn.ravel(), "torque_nm": tt.ravel(), "fuel_g_per_h": 20.0 * nn.ravel()})
    c = plots.FuelMapContours(grid)
    assert c.levels.tolist() == [15000.0, 20000.0, 25000.0, 30000.0, 35000.0, 40000.0]
    for level, segs in zip(c.levels, c.allsegs):
        pts = np.concatenate(segs)
        assert pts[:, 0] == pytest.approx(level / 20.0)
        assert pts[:, 1].min() == pytest.approx(0.0) and pts[:, 1].max() == pytest.approx(2000.0)
    # the filled bands tile the map: band areas sum to the map's area
    area = 0.0
    for rings in c.bands:
        for r in rings:
            x, y = r[:, 0], r[:, 1]
            area += 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))
    assert area == pytest.approx((2200.0 - 600.0) * 2000.0)


def test_trace_figure_keeps_the_extremes_of_the_trace():
    s = np.linspace(0.0, 10000.0, 501)
    v = np.full_like(s, 80.0)
    v[250] = 12.5  # one dip
    svg = plots.speed_altitude_svg("fig-t", s, v, v, None)
    root = ET.fromstring(svg)
    lines = [e.attrib["d"] for e in root.iter(f"{SVG}path") if e.attrib.get("stroke") == plots.COLOURS[0]]
    ys = [y for piece in _points(lines[0]) for _, y in piece]
    # the dip is the lowest point drawn, 67.5 km/h below the cruise line
    assert max(ys) > min(ys) + 50
    texts = {t.text for t in root.iter(f"{SVG}text")}
    assert {"distance [km]", "speed [km/h]", "altitude/gradient not recorded", "target speed"} <= texts

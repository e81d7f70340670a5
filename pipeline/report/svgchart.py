"""Small, deterministic SVG charts for the audit report: axes with round ticks, lines, steps, scatter,
bars, filled polygons, text, legends and colour bars, written as SVG text directly.

The audit report draws 15-25 plain charts per vehicle.  Laying them out with matplotlib cost about
0.15 s of CPU each (tick and text objects, layout, the SVG backend), most of a report job's time; the
charts here need none of that: the margins are fixed [in], the tick positions are round numbers computed
once per axis (:func:`nice_ticks`), and every element is one ``<path>`` or ``<text>`` line.

Conventions of the output (the same as the matplotlib figures they replace): sizes in points (72 per
inch, ``width``/``height`` in ``pt`` and a ``viewBox`` of the same numbers), text as ``<text>`` elements
(searchable, printable) in DejaVu Sans, colours as given, coordinates rounded to 0.01 pt, every ``id``
prefixed with the figure id (many SVGs in one HTML page).  The same data give the same bytes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from html import escape

import numpy as np

PT_PER_IN = 72.0
FONT = "DejaVu Sans, Bitstream Vera Sans, Arial, sans-serif"
#: Average advance width of a character of DejaVu Sans [em]: width estimate of a legend's or tick's text.
CHAR_EM = 0.56
GRID_COLOUR = "#b0b0b0"
GRID_OPACITY = 0.35
TEXT_COLOUR = "#000000"
TICK_LEN = 3.5
MARGIN = 0.05  # share of the data range added at each side of an automatic axis range (as matplotlib)

# Colour maps as anchor colours at 0, 1/16, ..., 1 (matplotlib's viridis and plasma, CC0), interpolated linearly.
COLORMAPS = {
    "viridis": ("#440154", "#48186a", "#472d7b", "#424086", "#3b528b", "#33638d", "#2c728e", "#26828e", "#21918c",
                "#1fa088", "#28ae80", "#3fbc73", "#5ec962", "#84d44b", "#addc30", "#d8e219", "#fde725"),
    "plasma": ("#0d0887", "#310597", "#4c02a1", "#6600a7", "#7e03a8", "#9511a1", "#aa2395", "#bc3587", "#cc4778",
               "#da5a6a", "#e66c5c", "#f0804e", "#f89540", "#fdac33", "#fdc527", "#f8df25", "#f0f921"),
}


def colormap(name: str, x: float) -> str:
    """Colour ``#rrggbb`` of the colour map ``name`` at ``x`` in [0, 1] (linear between the anchors)."""
    anchors = COLORMAPS[name]
    x = min(1.0, max(0.0, float(x))) if math.isfinite(x) else 0.0
    pos = x * (len(anchors) - 1)
    i = min(int(pos), len(anchors) - 2)
    f = pos - i
    a, b = anchors[i], anchors[i + 1]
    rgb = [round(int(a[k:k + 2], 16) * (1 - f) + int(b[k:k + 2], 16) * f) for k in (1, 3, 5)]
    return "#" + "".join(f"{c:02x}" for c in rgb)


def nice_ticks(lo: float, hi: float, nbins: int = 6, integer: bool = False,
               steps: tuple[float, ...] = (1, 2, 2.5, 5, 10)) -> np.ndarray:
    """Round tick values: multiples of the smallest step of ``steps`` × 10^k (integers only with
    ``integer``) that divides [lo, hi] into at most ``nbins`` intervals, from the multiple at or below
    ``lo`` to the one at or above ``hi`` (callers drop the ones outside their axis range)."""
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return np.zeros(0)
    if hi < lo:
        lo, hi = hi, lo
    if hi - lo <= 1e-12 * max(1.0, abs(lo), abs(hi)):
        pad = max(abs(lo) * 0.05, 0.5 if integer else 1e-3)
        lo, hi = lo - pad, hi + pad
    nbins = max(1, int(nbins))
    raw = (hi - lo) / nbins
    k = math.floor(math.log10(raw))
    step = None
    for mult in (tuple(m for m in steps if float(m).is_integer()) if integer else steps):
        s = mult * 10.0 ** k
        if integer and s < 1:
            continue
        if s >= raw * (1 - 1e-9):
            step = s
            break
    step = step if step is not None else 10.0 ** (k + 1)
    first = math.floor(lo / step + 1e-9)
    last = math.ceil(hi / step - 1e-9)
    return np.arange(first, last + 1) * step


def tick_text(values) -> list[str]:
    """Labels of tick values: the fewest decimals that show every value exactly (up to 6); minus sign
    U+2212 as in print."""
    vals = [float(v) for v in values]
    dec = 0
    while dec < 6 and any(abs(v * 10 ** dec - round(v * 10 ** dec)) > 1e-6 * max(1.0, abs(v * 10 ** dec))
                          for v in vals):
        dec += 1
    out = []
    for v in vals:
        t = f"{v:.{dec}f}"
        if float(t) == 0:
            t = t.lstrip("-")
        out.append(t.replace("-", "\u2212"))
    return out


def text_width(text: str, size: float) -> float:
    """Estimated width [pt] of ``text`` at font size ``size`` [pt]."""
    return len(text) * CHAR_EM * size


def _num(x: float) -> str:
    t = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if t in ("-0", "") else t


def _attrs(**kw) -> str:
    """SVG attributes of the keyword arguments not ``None`` (``stroke_width`` -> ``stroke-width``)."""
    return "".join(f' {k.rstrip("_").replace("_", "-")}="{_num(v) if isinstance(v, float) else escape(str(v))}"'
                   for k, v in kw.items() if v is not None)


STROKE = ("stroke", "stroke_width", "stroke_dasharray", "stroke_opacity")
FILL = ("fill", "fill_opacity", "stroke", "stroke_width")


def _style(style: dict, keys: tuple[str, ...]) -> str:
    """SVG attributes of the entries ``keys`` of a layer's style."""
    return _attrs(**{k: style.get(k) for k in keys})


def _text(x: float, y: float, s: str, size: float, anchor: str = "start", baseline: str = "auto",
          colour: str = TEXT_COLOUR, rotate: float | None = None, halo: bool = False, weight: str | None = None) -> str:
    """One ``<text>`` element; ``baseline`` "auto" (y = baseline), "middle" or "hanging" (y = top)."""
    dy = {"auto": 0.0, "middle": 0.35 * size, "hanging": 0.8 * size}[baseline]
    transform = f"rotate({_num(rotate)} {_num(x)} {_num(y)})" if rotate else None
    extra = ' style="paint-order: stroke" stroke="#ffffff" stroke-width="2.2" stroke-linejoin="round"' if halo else ""
    return (f'<text x="{_num(x)}" y="{_num(y + dy)}"{_attrs(transform=transform)} font-size="{_num(size)}"'
            f'{_attrs(font_weight=weight)} text-anchor="{anchor}" fill="{colour}"{extra}>{escape(s)}</text>')


def _path_d(xs: np.ndarray, ys: np.ndarray) -> str:
    """Path data through the points; non-finite points break the line."""
    parts = []
    pen_down = False
    for x, y in zip(xs.tolist(), ys.tolist()):
        if not (math.isfinite(x) and math.isfinite(y)):
            pen_down = False
            continue
        parts.append(f"{'L' if pen_down else 'M'}{_num(x)} {_num(y)}")
        pen_down = True
    return "".join(parts)


@dataclass
class _Layer:
    kind: str
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    style: dict = field(default_factory=dict)


@dataclass
class Handle:
    """One legend entry: ``kind`` "line", "marker" or "patch" with its style, and the text."""

    kind: str
    label: str
    style: dict


class Panel:
    """One axes of a :class:`Chart`: a box [pt] (left, top, width, height) in the figure, data layers in
    data coordinates, limits and ticks automatic unless set."""

    def __init__(self, chart: "Chart", left: float, top: float, width: float, height: float, index: int):
        self.chart, self.index = chart, index
        self.left, self.top, self.width, self.height = left, top, width, height
        self.layers: list[_Layer] = []
        self.handles: list[Handle] = []
        self.xlim: tuple[float, float] | None = None
        self.ylim: tuple[float, float] | None = None
        self.xticks: tuple[list[float], list[str]] | None = None
        self.yticks: tuple[list[float], list[str]] | None = None
        self.x_integer = self.y_integer = False
        self.x_margin, self.y_margin = MARGIN, MARGIN
        self.xlabel = self.ylabel = self.title = None
        self.show_xticklabels = True
        self.grid = True
        self.invert_y = False
        self.legend_spec: dict | None = None
        self._bounds: list[tuple[str, float, float]] = []  # ("x"/"y", lo, hi) of the data drawn
        self.colourbar: dict | None = None

    # -- data --------------------------------------------------------------------------------------
    def _extent(self, x, y) -> None:
        for ax, a in (("x", x), ("y", y)):
            a = np.asarray(a, dtype=float)
            a = a[np.isfinite(a)]
            if a.size:
                self._bounds.append((ax, float(a.min()), float(a.max())))

    def plot(self, x, y, colour: str, width: float = 1.0, dash: str | None = None, label: str | None = None,
             step: bool = False, opacity: float | None = None) -> None:
        """A line through (x, y); ``step``: held until the next x (``where="post"``)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if step and x.size >= 2:
            xs = np.repeat(x, 2)[1:]
            ys = np.repeat(y, 2)[:-1]
            x, y = xs, ys
        self._extent(x, y)
        style = {"stroke": colour, "stroke_width": width, "stroke_dasharray": dash, "stroke_opacity": opacity}
        self.layers.append(_Layer("line", x, y, style))
        if label:
            self.handles.append(Handle("line", label, style))

    def scatter(self, x, y, colour: str | list[str], size: float = 2.0, edge: str | None = None,
                edge_width: float = 0.4, opacity: float | None = None, label: str | None = None) -> None:
        """Markers (circles of radius ``size`` [pt]) at (x, y); ``colour`` one colour or one per point."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        self._extent(x, y)
        style = {"fill": colour, "r": size, "stroke": edge, "stroke_width": edge_width if edge else None,
                 "fill_opacity": opacity}
        self.layers.append(_Layer("scatter", x, y, style))
        if label:
            self.handles.append(Handle("marker", label, dict(style, fill=colour if isinstance(colour, str) else
                                                              colour[0])))

    def bars(self, pos, values, thickness: float, colour: str, horizontal: bool = False,
             label: str | None = None) -> None:
        """Bars from 0 to ``values`` centred at ``pos`` (vertical unless ``horizontal``)."""
        pos, values = np.asarray(pos, dtype=float), np.asarray(values, dtype=float)
        lo, hi = pos - thickness / 2, pos + thickness / 2
        if horizontal:
            self._extent(np.concatenate([values, [0.0]]), np.concatenate([lo, hi]))
        else:
            self._extent(np.concatenate([lo, hi]), np.concatenate([values, [0.0]]))
        style = {"fill": colour, "thickness": thickness, "horizontal": horizontal}
        self.layers.append(_Layer("bars", pos, values, style))
        if label:
            self.handles.append(Handle("patch", label, {"fill": colour}))

    def polygons(self, paths: list[tuple[np.ndarray, np.ndarray]], colour: str, opacity: float | None = None) -> None:
        """Filled area bounded by closed rings (x, y); holes by the even-odd rule."""
        for x, y in paths:
            self._extent(x, y)
        self.layers.append(_Layer("polygons", None, None, {"paths": paths, "fill": colour, "fill_opacity": opacity}))

    def hline(self, y: float, colour: str, width: float = 1.0, dash: str | None = None,
              label: str | None = None) -> None:
        """A horizontal line across the panel at ``y`` (counts towards the y range)."""
        self._bounds.append(("y", float(y), float(y)))
        style = {"stroke": colour, "stroke_width": width, "stroke_dasharray": dash}
        self.layers.append(_Layer("hline", None, np.array([float(y)]), style))
        if label:
            self.handles.append(Handle("line", label, style))

    def vline(self, x: float, colour: str, width: float = 1.0) -> None:
        self._bounds.append(("x", float(x), float(x)))
        self.layers.append(_Layer("vline", np.array([float(x)]), None, {"stroke": colour, "stroke_width": width}))

    def text(self, x: float, y: float, s: str, size: float | None = None, colour: str = TEXT_COLOUR,
             anchor: str = "start", dx: float = 0.0, dy: float = 0.0, halo: bool = False,
             baseline: str = "middle") -> None:
        """Text at data (x, y), shifted by (dx, dy) [pt] (dy upwards)."""
        self.layers.append(_Layer("text", np.array([float(x)]), np.array([float(y)]),
                                  {"s": s, "size": size or self.chart.font_size, "colour": colour, "anchor": anchor,
                                   "dx": dx, "dy": dy, "halo": halo, "baseline": baseline}))

    def no_data(self, text: str) -> None:
        """A grey note in the middle of an empty panel, no ticks."""
        self.layers.append(_Layer("note", None, None, {"s": text}))
        self.xticks = self.yticks = ([], [])

    def legend(self, loc: str = "upper right", ncols: int = 1, outside: bool = False,
               size: float | None = None) -> None:
        """Legend of the labelled layers inside the panel at ``loc``, or with ``outside`` above it (aligned
        left or right by ``loc``)."""
        self.legend_spec = {"loc": loc, "ncols": ncols, "outside": outside, "size": size}

    def colour_bar(self, label: str, cmap: str, lo: float, hi: float, levels: list[float] | None = None,
                   ticks: list[float] | None = None, width: float = 9.0, gap: float = 10.0) -> None:
        """A vertical colour bar right of the panel from ``lo`` to ``hi``: bands between ``levels`` (ticks
        at ``ticks``, default the levels) or a continuous gradient (round ticks)."""
        self.colourbar = {"label": label, "cmap": cmap, "lo": float(lo), "hi": float(hi), "levels": levels,
                          "ticks": ticks, "width": width, "gap": gap}

    # -- layout ------------------------------------------------------------------------------------
    def limits(self) -> tuple[tuple[float, float], tuple[float, float]]:
        out = []
        for ax, lim, margin in (("x", self.xlim, self.x_margin), ("y", self.ylim, self.y_margin)):
            if lim is None:
                b = [(lo, hi) for a, lo, hi in self._bounds if a == ax]
                if b:
                    lo, hi = min(v[0] for v in b), max(v[1] for v in b)
                else:
                    lo, hi = 0.0, 1.0
                if hi - lo <= 1e-12 * max(1.0, abs(lo)):
                    pad = max(abs(lo) * 0.05, 0.5)
                    lo, hi = lo - pad, hi + pad
                else:
                    span = hi - lo
                    lo, hi = lo - margin * span, hi + margin * span
                lim = (lo, hi)
            out.append((float(lim[0]), float(lim[1])))
        return out[0], out[1]

    def _ticks(self, axis: str, lim: tuple[float, float]) -> tuple[list[float], list[str]]:
        given = self.xticks if axis == "x" else self.yticks
        if given is not None:
            return list(given[0]), list(given[1])
        length = self.width if axis == "x" else self.height
        nbins = max(2, min(9, int(length / (55.0 if axis == "x" else 28.0))))
        lo, hi = min(lim), max(lim)
        eps = 1e-9 * max(1.0, hi - lo)
        for n in range(nbins, nbins + 4):  # at least three ticks inside the range, when a few more bins give them
            vals = [float(v) for v in nice_ticks(lo, hi, n, self.x_integer if axis == "x" else self.y_integer)
                    if lo - eps <= v <= hi + eps]
            if len(vals) >= 3:
                break
        return vals, tick_text(vals)


class Chart:
    """A figure of ``width_in`` × ``height_in`` inches holding panels; :meth:`svg` writes it."""

    def __init__(self, width_in: float, height_in: float, font_size: float = 8.0):
        self.width, self.height = width_in * PT_PER_IN, height_in * PT_PER_IN
        self.font_size = font_size
        self.panels: list[Panel] = []
        self.figure_legend: dict | None = None

    def panel(self, left_in: float, bottom_in: float, right_in: float, top_in: float) -> Panel:
        """A panel whose box lies ``left_in``, ``bottom_in`` [in] from the figure's left and bottom edges
        and ``right_in``, ``top_in`` from its right and top edges."""
        left, top = left_in * PT_PER_IN, top_in * PT_PER_IN
        p = Panel(self, left, top, self.width - left - right_in * PT_PER_IN,
                  self.height - top - bottom_in * PT_PER_IN, len(self.panels))
        self.panels.append(p)
        return p

    def legend(self, handles: list[Handle], ncols: int, bottom_in: float = 0.05, size: float | None = None) -> None:
        """A legend of ``handles`` centred at the bottom of the figure."""
        self.figure_legend = {"handles": handles, "ncols": ncols, "bottom": bottom_in * PT_PER_IN, "size": size}

    # -- output ------------------------------------------------------------------------------------
    def svg(self, fig_id: str) -> str:
        """The SVG text (no XML prolog), ids prefixed with ``fig_id``, labelled by ``<fig_id>-caption``."""
        w, h = _num(self.width), _num(self.height)
        out = [f'<svg role="img" aria-labelledby="{escape(fig_id)}-caption" xmlns="http://www.w3.org/2000/svg" '
               f'width="{w}pt" height="{h}pt" viewBox="0 0 {w} {h}" version="1.1">',
               f'<g id="{escape(fig_id)}-figure" font-family="{FONT}" stroke-linejoin="round" stroke-linecap="butt">',
               f'<rect x="0" y="0" width="{w}" height="{h}" fill="#ffffff"/>']
        for p in self.panels:
            out.extend(self._panel_svg(p, fig_id))
        if self.figure_legend:
            fl = self.figure_legend
            size = fl["size"] or self.font_size - 0.5
            rows = self._legend_rows(fl["handles"], fl["ncols"], size)
            lw, lh = self._legend_size(rows, size)
            out.extend(self._legend_svg(rows, (self.width - lw) / 2, self.height - fl["bottom"] - lh, size))
        out.append("</g>")
        out.append("</svg>")
        return "\n".join(out) + "\n"

    def _panel_svg(self, p: Panel, fig_id: str) -> list[str]:
        (x0, x1), (y0, y1) = p.limits()
        if p.invert_y:
            y0, y1 = y1, y0
        sx = p.width / (x1 - x0) if x1 != x0 else 1.0
        sy = p.height / (y1 - y0) if y1 != y0 else 1.0

        def X(v):
            return p.left + (np.asarray(v, dtype=float) - x0) * sx

        def Y(v):
            return p.top + p.height - (np.asarray(v, dtype=float) - y0) * sy

        fs = self.font_size
        clip = f"{fig_id}-clip{p.index}"
        out = [f'<g id="{escape(fig_id)}-axes{p.index}">',
               f'<clipPath id="{escape(clip)}"><rect x="{_num(p.left)}" y="{_num(p.top)}" width="{_num(p.width)}" '
               f'height="{_num(p.height)}"/></clipPath>']
        xt, xl = p._ticks("x", (x0, x1))
        yt, yl = p._ticks("y", (y0, y1))
        if p.grid:
            d = "".join(f"M{_num(float(X(v)))} {_num(p.top)}V{_num(p.top + p.height)}" for v in xt)
            d += "".join(f"M{_num(p.left)} {_num(float(Y(v)))}H{_num(p.left + p.width)}" for v in yt)
            if d:
                out.append(f'<path d="{d}" fill="none" stroke="{GRID_COLOUR}" stroke-opacity="{GRID_OPACITY}" '
                           'stroke-width="0.8"/>')
        out.append(f'<g clip-path="url(#{escape(clip)})">')
        for layer in p.layers:
            s = layer.style
            if layer.kind == "line":
                d = _path_d(X(layer.x), Y(layer.y))
                if d:
                    out.append(f'<path d="{d}" fill="none"{_style(s, STROKE)}/>')
            elif layer.kind == "scatter":
                xs, ys = X(layer.x), Y(layer.y)
                r = s["r"]
                ok = np.isfinite(xs) & np.isfinite(ys)
                if isinstance(s["fill"], str):
                    d = "".join(f"M{_num(a - r)} {_num(b)}a{_num(r)} {_num(r)} 0 1 0 {_num(2 * r)} 0"
                                f"a{_num(r)} {_num(r)} 0 1 0 {_num(-2 * r)} 0"
                                for a, b in zip(xs[ok].tolist(), ys[ok].tolist()))
                    if d:
                        out.append(f'<path d="{d}"{_style(s, FILL)}/>')
                else:
                    for a, b, c in zip(xs.tolist(), ys.tolist(), s["fill"]):
                        if math.isfinite(a) and math.isfinite(b):
                            out.append(f'<circle cx="{_num(a)}" cy="{_num(b)}" r="{_num(r)}" fill="{c}"'
                                       f'{_style(s, FILL[1:])}/>')
            elif layer.kind == "bars":
                t = s["thickness"]
                d = []
                for c, v in zip(layer.x.tolist(), layer.y.tolist()):
                    if not math.isfinite(v):
                        continue
                    if s["horizontal"]:
                        ya, yb = sorted((float(Y(c - t / 2)), float(Y(c + t / 2))))
                        xa, xb = sorted((float(X(0.0)), float(X(v))))
                    else:
                        xa, xb = sorted((float(X(c - t / 2)), float(X(c + t / 2))))
                        ya, yb = sorted((float(Y(0.0)), float(Y(v))))
                    d.append(f"M{_num(xa)} {_num(ya)}H{_num(xb)}V{_num(yb)}H{_num(xa)}Z")
                if d:
                    out.append(f'<path d="{"".join(d)}" fill="{s["fill"]}"/>')
            elif layer.kind == "polygons":
                d = "".join(_path_d(X(x), Y(y)) + "Z" for x, y in s["paths"] if len(x) >= 3)
                if d:
                    out.append(f'<path d="{d}" fill-rule="evenodd"{_style(s, FILL[:2])}/>')
            elif layer.kind == "hline":
                yy = float(Y(layer.y[0]))
                out.append(f'<path d="M{_num(p.left)} {_num(yy)}H{_num(p.left + p.width)}" fill="none"'
                           f'{_style(s, STROKE)}/>')
            elif layer.kind == "vline":
                xx = float(X(layer.x[0]))
                out.append(f'<path d="M{_num(xx)} {_num(p.top)}V{_num(p.top + p.height)}" fill="none"'
                           f'{_style(s, STROKE)}/>')
        out.append("</g>")
        # text layers are not clipped (labels at line ends may reach into the margin)
        for layer in p.layers:
            s = layer.style
            if layer.kind == "text":
                xx, yy = float(X(layer.x[0])) + s["dx"], float(Y(layer.y[0])) - s["dy"]
                if math.isfinite(xx) and math.isfinite(yy):
                    out.append(_text(xx, yy, s["s"], s["size"], s["anchor"], s["baseline"], s["colour"],
                                     halo=s["halo"]))
            elif layer.kind == "note":
                out.append(_text(p.left + p.width / 2, p.top + p.height / 2, s["s"], fs, "middle", "middle",
                                 "#666666"))
        # frame, ticks, tick labels
        out.append(f'<rect x="{_num(p.left)}" y="{_num(p.top)}" width="{_num(p.width)}" height="{_num(p.height)}" '
                   'fill="none" stroke="#000000" stroke-width="0.8"/>')
        bottom = p.top + p.height
        d = "".join(f"M{_num(float(X(v)))} {_num(bottom)}v{_num(TICK_LEN)}" for v in xt)
        d += "".join(f"M{_num(p.left)} {_num(float(Y(v)))}h{_num(-TICK_LEN)}" for v in yt)
        if d:
            out.append(f'<path d="{d}" fill="none" stroke="#000000" stroke-width="0.8"/>')
        if p.show_xticklabels:
            for v, lab in zip(xt, xl):
                lines = lab.split("\n")
                for k, line in enumerate(lines):
                    out.append(_text(float(X(v)), bottom + TICK_LEN + 2 + k * 1.2 * fs, line, fs, "middle",
                                     "hanging"))
        ytw = 0.0
        for v, lab in zip(yt, yl):
            out.append(_text(p.left - TICK_LEN - 2.5, float(Y(v)), lab, fs, "end", "middle"))
            ytw = max(ytw, text_width(lab, fs))
        if p.xlabel and p.show_xticklabels:
            nlines = max([len(lab.split("\n")) for lab in xl] or [1])
            out.append(_text(p.left + p.width / 2, bottom + TICK_LEN + 4 + nlines * 1.2 * fs, p.xlabel, fs, "middle",
                             "hanging"))
        if p.ylabel:
            xx = p.left - TICK_LEN - 6 - ytw - 0.3 * fs
            out.append(_text(xx, p.top + p.height / 2, p.ylabel, fs, "middle", "auto", rotate=-90))
        if p.title:
            out.append(_text(p.left + p.width / 2, p.top - 5, p.title, fs + 1, "middle"))
        if p.legend_spec and p.handles:
            out.extend(self._panel_legend(p))
        if p.colourbar:
            out.extend(self._colour_bar(p, fig_id))
        out.append("</g>")
        return out

    # -- legends -----------------------------------------------------------------------------------
    @staticmethod
    def _legend_rows(handles: list[Handle], ncols: int, size: float) -> list[list[Handle]]:
        ncols = max(1, int(ncols))
        return [handles[i:i + ncols] for i in range(0, len(handles), ncols)]

    @staticmethod
    def _entry_width(h: Handle, size: float) -> float:
        return 2.0 * size + 0.6 * size + text_width(h.label, size)

    def _legend_size(self, rows, size) -> tuple[float, float]:
        ncols = max(len(r) for r in rows)
        cols = [max(self._entry_width(r[c], size) for r in rows if c < len(r)) for c in range(ncols)]
        return sum(cols) + 1.5 * size * (ncols - 1), len(rows) * 1.4 * size

    def _legend_svg(self, rows, left: float, top: float, size: float) -> list[str]:
        ncols = max(len(r) for r in rows)
        cols = [max(self._entry_width(r[c], size) for r in rows if c < len(r)) for c in range(ncols)]
        out = []
        for i, row in enumerate(rows):
            yy = top + (i + 0.5) * 1.4 * size
            xx = left
            for c, h in enumerate(row):
                st = h.style
                if h.kind == "line":
                    out.append(f'<path d="M{_num(xx)} {_num(yy)}h{_num(2 * size)}" fill="none"'
                               f'{_style(st, STROKE)}/>')
                elif h.kind == "marker":
                    out.append(f'<circle cx="{_num(xx + size)}" cy="{_num(yy)}" r="{_num(max(st["r"], 2.0))}"'
                               f'{_style(st, FILL)}/>')
                else:
                    out.append(f'<rect x="{_num(xx)}" y="{_num(yy - 0.35 * size)}" width="{_num(2 * size)}" '
                               f'height="{_num(0.7 * size)}" fill="{st["fill"]}"/>')
                out.append(_text(xx + 2.6 * size, yy, h.label, size, "start", "middle"))
                xx += cols[c] + 1.5 * size
        return out

    def _panel_legend(self, p: Panel) -> list[str]:
        spec = p.legend_spec
        size = spec["size"] or self.font_size - 0.5
        rows = self._legend_rows(p.handles, spec["ncols"], size)
        lw, lh = self._legend_size(rows, size)
        pad = 0.5 * size
        right = "right" in spec["loc"]
        left = p.left + p.width - lw - pad if right else p.left + pad
        if spec["outside"]:
            top = p.top - lh - 2.0
        elif "upper" in spec["loc"]:
            top = p.top + pad
        else:
            top = p.top + p.height - lh - pad
        out = []
        if not spec["outside"]:
            out.append(f'<rect x="{_num(left - 0.4 * size)}" y="{_num(top - 0.2 * size)}" '
                       f'width="{_num(lw + 0.8 * size)}" height="{_num(lh + 0.4 * size)}" fill="#ffffff" '
                       'fill-opacity="0.8"/>')
        return out + self._legend_svg(rows, left, top, size)

    def _colour_bar(self, p: Panel, fig_id: str) -> list[str]:
        cb = p.colourbar
        fs = self.font_size
        x = p.left + p.width + cb["gap"]
        top, height = p.top + 0.05 * p.height, 0.9 * p.height
        lo, hi = cb["lo"], cb["hi"]
        span = hi - lo if hi != lo else 1.0

        def Yc(v):
            return top + height - (v - lo) / span * height

        out = []
        if cb["levels"]:
            lv = list(cb["levels"])
            for a, b in zip(lv[:-1], lv[1:]):
                c = colormap(cb["cmap"], ((a + b) / 2 - lo) / span)
                out.append(f'<rect x="{_num(x)}" y="{_num(Yc(b))}" width="{_num(cb["width"])}" '
                           f'height="{_num(Yc(a) - Yc(b))}" fill="{c}"/>')
            ticks = lv if cb["ticks"] is None else list(cb["ticks"])
        else:
            gid = f"{fig_id}-cbar{p.index}"
            stops = "".join(f'<stop offset="{_num(k / 8)}" stop-color="{colormap(cb["cmap"], k / 8)}"/>'
                            for k in range(9))
            out.append(f'<linearGradient id="{escape(gid)}" x1="0" y1="1" x2="0" y2="0">{stops}</linearGradient>')
            out.append(f'<rect x="{_num(x)}" y="{_num(top)}" width="{_num(cb["width"])}" height="{_num(height)}" '
                       f'fill="url(#{escape(gid)})"/>')
            ticks = [v for v in nice_ticks(lo, hi, max(2, int(height / 28))) if lo <= v <= hi]
        out.append(f'<rect x="{_num(x)}" y="{_num(top)}" width="{_num(cb["width"])}" height="{_num(height)}" '
                   'fill="none" stroke="#000000" stroke-width="0.8"/>')
        labels = tick_text(ticks)
        tw = 0.0
        for v, lab in zip(ticks, labels):
            yy = Yc(float(v))
            out.append(f'<path d="M{_num(x + cb["width"])} {_num(yy)}h{_num(TICK_LEN)}" stroke="#000000" '
                       'stroke-width="0.8"/>')
            out.append(_text(x + cb["width"] + TICK_LEN + 2, yy, lab, fs, "start", "middle"))
            tw = max(tw, text_width(lab, fs))
        xx = x + cb["width"] + TICK_LEN + 4 + tw + 0.8 * fs
        out.append(_text(xx, top + height / 2, cb["label"], fs, "middle", "auto", rotate=-90))
        return out

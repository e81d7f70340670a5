"""Steady-state engine fuel map: Delaunay triangulation with linear interpolation (seed §3.3.5).

VECTO interpolates the fuel consumption of every time step from the steady-state map with the
"Delaunay triangulation method" (seed §3.3.5; VECTO user manual ``3-simulation-models/Engine_FC.md``).
Here the measured points are triangulated (:class:`scipy.spatial.Delaunay`) in *normalised* coordinates,
speed and torque each scaled by the span of the measured points to [0, 1], so that the triangles do not
depend on the units (rpm against N·m).  Inside a triangle the fuel flow is the linear (barycentric)
interpolation of its three corners, which reproduces the measured values at the points exactly.

Outside the convex hull of the points the map follows an explicit ``extrapolation`` policy, shown in
``repr`` and stored in the artifact metadata (``hdv_co2.extrapolation``):

``"error"``
    raise :class:`MapRangeError` naming the points outside the hull;
``"clamp"``
    the value at the nearest point of the hull boundary (linear along the nearest hull edge);
``"linear"``
    the plane of the boundary triangle that owns the nearest hull edge, extended beyond the hull.

``"clamp"`` and ``"linear"`` count the evaluations outside the hull in ``extrapolation_count`` (a
warning counter; the simulation reports it).  The same machinery (:class:`TriangulatedMap`) serves the
WHR electrical power map (:mod:`pipeline.models.whr`).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

EXTRAPOLATION_POLICIES = ("error", "clamp", "linear")

#: Tolerance of the coverage check of :func:`coverage_report`: a point of the full-load or motoring curve
#: counts as covered when its distance to the hull of the map points is at most this, in normalised
#: coordinates (each axis scaled by the span of the map points), i.e. 0.5 % of the speed and torque spans.
COVERAGE_TOLERANCE = 0.005

#: Number of speeds at which the full-load and motoring curves are sampled for the coverage check.
COVERAGE_SAMPLES = 2001

#: Tolerance of the inside-triangle test of :meth:`scipy.spatial.Delaunay.find_simplex`, normalised units.
_HULL_TOL = 1e-9


class MapRangeError(ValueError):
    """A map with ``extrapolation="error"`` was evaluated outside the convex hull of its points."""

    def __init__(self, message: str, x=None, y=None):
        super().__init__(message)
        self.x = x
        self.y = y


class TriangulatedMap:
    """Linear interpolation on the Delaunay triangles of scattered 2-D points (normalised coordinates).

    Parameters
    ----------
    x, y : array_like
        Coordinates of the points (any units; normalised internally by their spans).
    z : array_like
        Values at the points.
    extrapolation : {"error", "clamp", "linear"}
        Policy outside the convex hull (see module docstring).
    names : tuple of str
        Names of x, y and z for messages and ``repr``.

    Raises
    ------
    ValueError
        Fewer than 3 points, non-finite values, duplicate points, points all on one line, or an unknown
        policy.
    """

    def __init__(self, x, y, z, extrapolation: str = "clamp", names=("x", "y", "z")):
        if extrapolation not in EXTRAPOLATION_POLICIES:
            raise ValueError(f"extrapolation must be one of {EXTRAPOLATION_POLICIES}, got {extrapolation!r}")
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        z = np.asarray(z, dtype=float).ravel()
        if not (x.size == y.size == z.size):
            raise ValueError("x, y and z must have the same length")
        if x.size < 3:
            raise ValueError("a triangulated map needs at least 3 points")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ValueError("map points must be finite")
        if np.unique(np.c_[x, y], axis=0).shape[0] != x.size:
            raise ValueError("map points must be unique")
        self.names = tuple(names)
        self.extrapolation = extrapolation
        self.x, self.y, self.z = x, y, z
        self._origin = np.array([x.min(), y.min()])
        span = np.array([x.max() - x.min(), y.max() - y.min()])
        if np.any(span <= 0):
            raise ValueError("map points lie on one line (zero span in one coordinate)")
        self._span = span
        pts = self._normalise(x, y)
        from scipy.spatial import Delaunay  # imported here: ~0.5 s that most subcommands do not need

        try:
            self._tri = Delaunay(pts)
        except Exception as exc:  # scipy.spatial.QhullError: degenerate input
            raise ValueError(f"Delaunay triangulation failed: {exc}") from exc
        if len(self._tri.coplanar):
            raise ValueError("some points are not vertices of the triangulation (coincident points)")
        # boundary edges of the hull (pairs of point indices) and the triangle owning each edge
        edges, owners = [], []
        for s, nbrs in enumerate(self._tri.neighbors):
            for j in range(3):
                if nbrs[j] == -1:
                    verts = [v for k, v in enumerate(self._tri.simplices[s]) if k != j]
                    edges.append(verts)
                    owners.append(s)
        self._edges = np.array(edges, dtype=int)
        self._edge_owner = np.array(owners, dtype=int)
        #: True for points on the boundary of the convex hull (ends of boundary edges)
        self.hull_vertex = np.zeros(x.size, dtype=bool)
        self.hull_vertex[np.unique(self._edges)] = True
        self.extrapolation_count = 0

    # -- geometry -------------------------------------------------------------------------------
    def _normalise(self, x, y) -> np.ndarray:
        return np.column_stack([(np.asarray(x, float).ravel() - self._origin[0]) / self._span[0],
                                (np.asarray(y, float).ravel() - self._origin[1]) / self._span[1]])

    def _nearest_edge(self, q: np.ndarray):
        """Nearest hull edge of normalised points ``q``: (edge index, parameter t in [0, 1], distance)."""
        p = self._tri.points
        a = p[self._edges[:, 0]]
        b = p[self._edges[:, 1]]
        ab = b - a
        ab2 = np.einsum("ij,ij->i", ab, ab)
        d = q[:, None, :] - a[None, :, :]
        t = np.clip(np.einsum("mki,ki->mk", d, ab) / ab2[None, :], 0.0, 1.0)
        proj = a[None, :, :] + t[..., None] * ab[None, :, :]
        dist2 = np.sum((q[:, None, :] - proj) ** 2, axis=2)
        k = np.argmin(dist2, axis=1)
        rows = np.arange(q.shape[0])
        return k, t[rows, k], np.sqrt(dist2[rows, k])

    def _barycentric_value(self, simplex: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Value of the plane of triangle ``simplex`` at normalised points ``q`` (also outside it)."""
        tr = self._tri.transform[simplex]
        d0 = q[:, 0] - tr[:, 2, 0]
        d1 = q[:, 1] - tr[:, 2, 1]
        b0 = tr[:, 0, 0] * d0 + tr[:, 0, 1] * d1
        b1 = tr[:, 1, 0] * d0 + tr[:, 1, 1] * d1
        z = self.z[self._tri.simplices[simplex]]
        return b0 * z[:, 0] + b1 * z[:, 1] + (1.0 - (b0 + b1)) * z[:, 2]

    def inside_hull(self, x, y) -> np.ndarray:
        """True where (x, y) lies in the convex hull of the points (boundary included)."""
        shape = np.broadcast(np.asarray(x), np.asarray(y)).shape
        xx, yy = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        q = self._normalise(xx, yy)
        return (self._tri.find_simplex(q, tol=_HULL_TOL) >= 0).reshape(shape)

    def distance_outside(self, x, y) -> np.ndarray:
        """Distance of (x, y) to the hull in normalised coordinates (0 inside). [-]"""
        shape = np.broadcast(np.asarray(x), np.asarray(y)).shape
        xx, yy = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        q = self._normalise(xx, yy)
        out = np.zeros(q.shape[0])
        outside = self._tri.find_simplex(q, tol=_HULL_TOL) < 0
        if np.any(outside):
            out[outside] = self._nearest_edge(q[outside])[2]
        return out.reshape(shape)

    # -- evaluation -----------------------------------------------------------------------------
    def _scalar(self, x: float, y: float):
        """Fast path for one point inside the hull: (value, True), or (None, False) when outside."""
        qx = (x - self._origin[0]) / self._span[0]
        qy = (y - self._origin[1]) / self._span[1]
        if not (qx == qx and qy == qy):  # NaN
            return float("nan"), True
        s = int(self._tri.find_simplex(np.array([qx, qy]), tol=_HULL_TOL))
        if s < 0:
            return None, False
        tr = self._tri.transform[s]
        dx, dy = qx - tr[2, 0], qy - tr[2, 1]
        b0 = tr[0, 0] * dx + tr[0, 1] * dy
        b1 = tr[1, 0] * dx + tr[1, 1] * dy
        i, j, k = self._tri.simplices[s]
        z = self.z
        return b0 * z[i] + b1 * z[j] + (1.0 - b0 - b1) * z[k], True

    def __call__(self, x, y) -> np.ndarray:
        if np.ndim(x) == 0 and np.ndim(y) == 0:
            value, inside = self._scalar(float(x), float(y))
            if inside:
                return np.float64(value)
        return self.evaluate(x, y)[0]

    def evaluate(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Values at (x, y), as :meth:`__call__`, and where (x, y) lies in the convex hull, as :meth:`inside_hull`
        (one triangle search for both)."""
        shape = np.broadcast(np.asarray(x), np.asarray(y)).shape
        xx, yy = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        q = self._normalise(xx, yy)
        finite = np.all(np.isfinite(q), axis=1)
        if finite.all():
            s = self._tri.find_simplex(q, tol=_HULL_TOL)
        else:
            s = np.full(q.shape[0], -1, dtype=int)
            s[finite] = self._tri.find_simplex(q[finite], tol=_HULL_TOL)
        inside = s >= 0
        if inside.all():  # the usual case: no masks to gather and scatter
            return self._barycentric_value(s, q).reshape(shape), inside.reshape(shape)
        out = np.full(q.shape[0], np.nan)
        if np.any(inside):
            out[inside] = self._barycentric_value(s[inside], q[inside])
        outside = finite & ~inside
        if np.any(outside):
            if self.extrapolation == "error":
                xo, yo = xx.ravel()[outside], yy.ravel()[outside]
                shown = ", ".join(f"({a:g}, {b:g})" for a, b in list(zip(xo, yo))[:5])
                more = f" (+{xo.size - 5} more)" if xo.size > 5 else ""
                raise MapRangeError(
                    f"{xo.size} point(s) ({self.names[0]}, {self.names[1]}) outside the convex hull of the "
                    f"map with extrapolation='error': {shown}{more}", xo, yo)
            qo = q[outside]
            k, t, _ = self._nearest_edge(qo)
            if self.extrapolation == "clamp":
                za = self.z[self._edges[k, 0]]
                zb = self.z[self._edges[k, 1]]
                out[outside] = za + t * (zb - za)
            else:  # linear
                out[outside] = self._barycentric_value(self._edge_owner[k], qo)
            self.extrapolation_count += int(outside.sum())
        return out.reshape(shape), inside.reshape(shape)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.x.size} points, {len(self._tri.simplices)} triangles, "
                f"{self.names[2]}({self.names[0]}, {self.names[1]}), extrapolation='{self.extrapolation}')")


class FuelMap(TriangulatedMap):
    """Engine fuel map fuel_g_per_h(engine_speed_rpm, torque_nm) (seed §3.3.5).

    Build with :meth:`from_points`; call with speed [rpm] and torque [N·m] to get the fuel flow [g/h].

    Examples
    --------
    >>> fm = FuelMap.from_points([600, 2000, 600, 2000], [0, 0, 2000, 2000], [1000, 8000, 20000, 50000])
    >>> float(fm(1300.0, 0.0))
    4500.0
    >>> fm
    FuelMap(4 points, 2 triangles, fuel_g_per_h(engine_speed_rpm, torque_nm), extrapolation='clamp')
    """

    @classmethod
    def from_points(cls, speed_rpm, torque_nm, fuel_g_per_h, extrapolation: str = "clamp") -> "FuelMap":
        """Delaunay fuel map of measured points.

        Parameters
        ----------
        speed_rpm : array_like
            Engine speed of the points. [rpm]
        torque_nm : array_like
            Engine torque of the points. [N·m]
        fuel_g_per_h : array_like
            Fuel mass flow at the points (>= 0). [g/h]
        extrapolation : {"error", "clamp", "linear"}
            Policy outside the convex hull of the points.
        """
        return cls(speed_rpm, torque_nm, fuel_g_per_h, extrapolation,
                   names=("engine_speed_rpm", "torque_nm", "fuel_g_per_h"))

    @classmethod
    def from_frame(cls, df: pd.DataFrame, extrapolation: str = "clamp") -> "FuelMap":
        """From a frame with ``engine_speed_rpm, torque_nm, fuel_g_per_h`` (e.g. ``fuel_map.parquet``)."""
        return cls.from_points(df["engine_speed_rpm"].to_numpy(float), df["torque_nm"].to_numpy(float),
                               df["fuel_g_per_h"].to_numpy(float), extrapolation)

    @property
    def speed_rpm(self) -> np.ndarray:
        return self.x

    @property
    def torque_nm(self) -> np.ndarray:
        return self.y

    @property
    def fuel_g_per_h(self) -> np.ndarray:
        return self.z


def load_fuel_map(path, extrapolation: str | None = None) -> FuelMap:
    """Read a ``fuel_map.parquet`` artifact (written by ``fit-fuel-map``) into a :class:`FuelMap`.

    The policy is the one recorded in the artifact (``hdv_co2.extrapolation``) unless ``extrapolation``
    overrides it.
    """
    from ..provenance import read_artifact

    df, meta = read_artifact(path)
    policy = extrapolation or (meta.get("extrapolation") or {}).get("policy", "clamp")
    return FuelMap.from_frame(df, policy)


def engine_fuel_rate(fuel_map: FuelMap, full_load, speed_rpm, torque_nm):
    """Fuel flow of the engine at (speed, torque), zero in motoring (seed §3.3.5, §4.3.4.1 fn. 19).

    Parameters
    ----------
    fuel_map : FuelMap
        Steady-state map.
    full_load : pipeline.models.full_load.FullLoadCurve
        Gives the motoring torque at each speed.
    speed_rpm : array_like
        Engine speed. [rpm]
    torque_nm : array_like
        Engine torque. [N·m]

    Returns
    -------
    fuel_g_per_h : numpy.ndarray
        Fuel flow [g/h]: 0 where ``torque <= motoring torque`` at that speed (fuel cut-off while the
        engine is motored), otherwise the map value (with the map's extrapolation policy), floored at 0
        (a linear extrapolation can fall below zero; a fuel flow cannot).
    outside_map : numpy.ndarray of bool
        True where a fired point lies outside the convex hull of the map points.
    """
    if np.ndim(speed_rpm) == 0 and np.ndim(torque_nm) == 0:  # fast path for time-step loops
        n, t = float(speed_rpm), float(torque_nm)
        if t <= float(full_load.motoring_torque(n)):
            return np.float64(0.0), np.bool_(False)
        value, inside = fuel_map._scalar(n, t)
        if not inside:
            value = float(fuel_map(n, t))
        return np.float64(max(value, 0.0)), np.bool_(not inside)
    n, t = np.broadcast_arrays(np.asarray(speed_rpm, dtype=float), np.asarray(torque_nm, dtype=float))
    motoring = t <= full_load.motoring_torque(n)
    fuel = np.zeros(n.shape)
    outside = np.zeros(n.shape, dtype=bool)
    fired = ~motoring
    if np.any(fired):
        value, inside = fuel_map.evaluate(n[fired], t[fired])
        fuel[fired] = np.maximum(value, 0.0)
        outside[fired] = ~inside
    return fuel, outside


def _runs(mask: np.ndarray, values: np.ndarray) -> list[tuple[float, float]]:
    """Contiguous runs of True in ``mask`` as (first value, last value) pairs."""
    runs = []
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return runs
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    for a, b in zip(starts, ends):
        runs.append((float(values[a]), float(values[b])))
    return runs


def coverage_report(fuel_map: TriangulatedMap, full_load, idle_speed_rpm: float,
                    tolerance: float = COVERAGE_TOLERANCE, samples: int = COVERAGE_SAMPLES) -> dict:
    """Does the map cover the full-load and motoring curves from idle speed to the last full-load speed?

    Both curves are sampled at ``samples`` equally spaced speeds from ``idle_speed_rpm`` to
    ``full_load.n_max``; a sample is covered when its distance to the convex hull of the map points is at
    most ``tolerance`` in normalised coordinates (:data:`COVERAGE_TOLERANCE`).

    Returns
    -------
    dict
        ``covered`` (bool), ``idle_speed_rpm``, ``n_max_rpm``, ``tolerance_normalised``, ``samples``,
        ``max_distance_normalised`` per curve, and ``uncovered_speed_ranges_rpm`` per curve (list of
        [from, to] speed ranges whose samples are outside the tolerance).
    """
    n = np.linspace(float(idle_speed_rpm), float(full_load.n_max), int(samples))
    report = {
        "rule": "the fuel map must cover the full-load and motoring curves from idle speed to the highest "
                "full-load speed (distance to the convex hull of the map points <= tolerance in normalised "
                "coordinates)",
        "idle_speed_rpm": float(idle_speed_rpm),
        "n_max_rpm": float(full_load.n_max),
        "tolerance_normalised": float(tolerance),
        "samples": int(samples),
        "max_distance_normalised": {},
        "uncovered_speed_ranges_rpm": {},
    }
    covered = True
    for curve, torque in (("full_load", full_load.max_torque(n)), ("motoring", full_load.motoring_torque(n))):
        d = fuel_map.distance_outside(n, torque)
        bad = d > tolerance
        report["max_distance_normalised"][curve] = float(d.max())
        report["uncovered_speed_ranges_rpm"][curve] = [list(r) for r in _runs(bad, n)]
        covered &= not bool(bad.any())
    report["covered"] = bool(covered)
    return report


def fuel_map_grid(fuel_map: FuelMap, full_load, idle_speed_rpm: float, n_speed: int = 60,
                  n_torque: int = 60) -> pd.DataFrame:
    """Dense regular grid of the map for plots and checks.

    Speeds from idle to ``full_load.n_max`` and torques from the lowest motoring torque to the highest
    full-load torque, ``n_speed`` × ``n_torque`` nodes.  ``fuel_g_per_h`` is the map value with the map's
    policy (NaN outside the hull when the policy is ``"error"``); ``inside_hull`` flags nodes inside the
    convex hull of the points, ``above_full_load`` / ``below_motoring`` flag nodes the engine cannot reach
    (torque above the full-load curve, or below the motoring curve, at that speed).
    """
    speeds = np.linspace(float(idle_speed_rpm), float(full_load.n_max), int(n_speed))
    torques = np.linspace(float(full_load.motoring_torque_nm.min()), float(full_load.max_torque_nm.max()),
                          int(n_torque))
    nn, tt = np.meshgrid(speeds, torques, indexing="ij")
    nn, tt = nn.ravel(), tt.ravel()
    inside = fuel_map.inside_hull(nn, tt)
    fuel = np.full(nn.size, np.nan)
    if fuel_map.extrapolation == "error":
        fuel[inside] = fuel_map(nn[inside], tt[inside])
    else:
        before = fuel_map.extrapolation_count
        fuel = fuel_map(nn, tt)
        fuel_map.extrapolation_count = before  # the grid is a plot aid, not a simulation
    return pd.DataFrame({
        "engine_speed_rpm": nn,
        "torque_nm": tt,
        "fuel_g_per_h": fuel,
        "inside_hull": inside,
        "above_full_load": tt > full_load.max_torque(nn) + 1e-9,
        "below_motoring": tt < full_load.motoring_torque(nn) - 1e-9,
    })


# ----------------------------------------------------------------------------------------------------------
# Plausibility of a measured fuel map
# ----------------------------------------------------------------------------------------------------------
#: Highest plausible brake efficiency ``P / (m_fuel * LHV)`` of a map point. [-]  Well below the air-standard
#: limit of a compression-ignition cycle (``1 - r^(1-gamma)`` = 0.70 at compression ratio r = 20,
#: gamma = 1.4) and above the best heavy-duty diesel brake efficiencies demonstrated (about 0.50-0.55,
#: US DOE SuperTruck II); for diesel (11.78 kWh/kg, seed Table 5) it means BSFC >= 141 g/kWh.
BRAKE_EFFICIENCY_MAX = 0.60

#: Lowest plausible brake efficiency of a map point at a torque of at least
#: :data:`BSFC_CHECK_MIN_TORQUE_FRACTION` of the engine's peak full-load torque. [-]  At a quarter of the peak
#: torque (about 5 bar BMEP) a heavy-duty diesel runs at roughly 0.30-0.38; 0.10 (diesel: BSFC <= 849 g/kWh)
#: only rejects a fuel flow several times too high (a unit mix-up, a wrong column), not a poor engine.
BRAKE_EFFICIENCY_MIN = 0.10

#: Fraction of the peak full-load torque from which :data:`BRAKE_EFFICIENCY_MIN` applies (at low torque the
#: BSFC grows without bound as the power goes to zero). [-]
BSFC_CHECK_MIN_TORQUE_FRACTION = 0.25


def brake_efficiency(speed_rpm, torque_nm, fuel_g_per_h, lhv_kwh_per_kg) -> np.ndarray:
    """Brake efficiency of map points, ``eta = P / (m_fuel LHV)`` with ``P = T 2 pi n / 60``. [-]

    NaN where the torque or the fuel flow is not positive.

    >>> round(float(brake_efficiency(1200, 2000, 50000, 11.78)[0]), 4)   # 251.3 kW, 199 g/kWh
    0.4267
    """
    n = np.asarray(speed_rpm, dtype=float).ravel()
    t = np.asarray(torque_nm, dtype=float).ravel()
    f = np.asarray(fuel_g_per_h, dtype=float).ravel()
    p_kw = t * n * (2.0 * np.pi / 60.0) / 1000.0
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = p_kw / (f / 1000.0 * float(lhv_kwh_per_kg))
    return np.where((t > 0) & (f > 0), eta, np.nan)


def implausible_efficiency(speed_rpm, torque_nm, fuel_g_per_h, lhv_kwh_per_kg, peak_torque_nm,
                           eta_max: float = BRAKE_EFFICIENCY_MAX, eta_min: float = BRAKE_EFFICIENCY_MIN,
                           min_torque_fraction: float = BSFC_CHECK_MIN_TORQUE_FRACTION):
    """Map points whose brake efficiency lies outside the physical band (see the constants above).

    Returns
    -------
    too_efficient, too_wasteful : numpy.ndarray of bool
        ``eta > eta_max`` (any positive torque) and ``eta < eta_min`` (torque >= ``min_torque_fraction`` of
        ``peak_torque_nm``).
    eta : numpy.ndarray
        The brake efficiency of every point (NaN where undefined).
    """
    eta = brake_efficiency(speed_rpm, torque_nm, fuel_g_per_h, lhv_kwh_per_kg)
    t = np.asarray(torque_nm, dtype=float).ravel()
    high = np.nan_to_num(eta, nan=0.0) > eta_max
    low = (t >= min_torque_fraction * float(peak_torque_nm)) & (np.nan_to_num(eta, nan=np.inf) < eta_min)
    return high, low, eta

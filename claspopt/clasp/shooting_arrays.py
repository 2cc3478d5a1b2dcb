"""The arrays of the ideal clasp's shooting (``options.shooting.arrays = true``), fast.

Formulation (unchanged from :mod:`claspopt.clasp.shooting`): on each half of the u-interval
the geometry is sampled at points uniform in its angle t (``n_points`` per contact segment,
ordered by increasing u, the shared point u = 1/2 once); the arc lengths and x-coordinates are
the Chebyshev series' integrals from the small-u end (one product with a cached matrix); the
grid diagnostics (chord length, x-force) use the *integrated* x-coordinates.

How it is fast (issue 12, item 1) without changing a bit of the outputs:

* the geometry of both halves is one evaluation of one expanded CasADi function (the rows the
  arrays need, both halves, into a buffer): the same SX operations as
  :func:`claspopt.clasp.geometry.evaluate_matrix`, without the per-point call overhead of a map;
* every assembled curve (full centrelines with their straight strands, chords, the closed
  contact line, the contact set and the arc lengths along the centrelines) is a *signed copy*
  of a coordinate of the half-segment arrays or of the strands: the mirror images are sign
  flips (exact), the reversals and concatenations are an index map. All of them are therefore
  one gather ``src[index] * sign`` into one buffer with an index map cached per
  ``n_points``; each output is a view of its own slice of that buffer.
* the derived rows (coordinates from the integrals, physical units, the contact line's
  coordinates) are computed a block of rows per NumPy operation straight into the gather's
  source vector, with the same floating-point operations as the per-array formulas;
* :meth:`claspopt.result.Result.check_finite` covers the views of one buffer by one sum;
* interpolants are built on first access (:class:`LazySplines`).

Assumptions: as the shooting's (D = 1 inside, physical units on output).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator, Mapping

import casadi as ca
import numpy as np
from scipy.interpolate import CubicSpline

from ..numerics.chebyshev import cumulative_matrix
from . import geometry as G
from .kinematics import INTEGRANDS, ClaspHalves

__all__ = ["grid", "add_arrays", "LazySplines", "interpolants", "GRID_ROWS", "STRAND"]

#: the rows of :func:`geometry.half_functions` that the arrays need
GRID_ROWS = ("u", "y", "z", "kappa_A", "kappa_B", "beta_A", "beta_B", "lam_A", "lam_B")
#: 19 points of a straight strand from its outer end (1) to the touch-down (0, excluded)
STRAND = np.linspace(1.0, 0.0, 20)[:-1]


def split(n_points: int) -> tuple[int, int]:
    """Points of half B (u in [0, 1/2]) and of half A ([1/2, 1]), sharing u = 1/2."""
    nb = n_points // 2 + 1
    return nb, n_points - nb + 1


#: above this many points the grid function keeps the map over the points as a map (an MX
#: graph built in milliseconds) instead of expanding it into one flat SX function, whose
#: construction grows with the points (n_points = 20001: ~20-60 s of CasADi, stop 12)
EXPAND_MAX = 1001


@functools.lru_cache(maxsize=16)
def grid_function(n_points: int) -> ca.Function:
    """``F(t_B, t_A[1:], p, q) -> GRID_ROWS`` on the whole grid, row-major (rows contiguous):
    one flat SX function (the map over the points expanded) up to :data:`EXPAND_MAX` points,
    the map itself above."""
    nb, na = split(n_points)
    ts, ps, qs = ca.SX.sym("t"), ca.SX.sym("p"), ca.SX.sym("q")
    sym = ca.SX if n_points <= EXPAND_MAX else ca.MX
    p, q = sym.sym("p"), sym.sym("q")
    idx = [G.OUTPUTS.index(r) for r in GRID_ROWS]
    inputs, blocks = [], []
    for half, n in (("B", nb), ("A", na - 1)):
        t = sym.sym(f"t_{half}", n)
        rows = ca.Function(f"grid_rows_{half}", [ts, ps, qs],
                           [G.half_functions()[half](ts, ps, qs)[idx]])
        inputs.append(t)
        blocks.append(rows.map(n)(t.T, p, q))  # (len(GRID_ROWS), n)
    out = ca.vec(ca.horzcat(*blocks).T)  # row after row
    return ca.Function(f"eqt_grid_{n_points}", [*inputs, p, q], [out],
                       ["t_B", "t_A", "p", "q"], ["rows"],
                       G._CSE if sym is ca.SX else {})


@functools.lru_cache(maxsize=16)
def _arange(n: int) -> np.ndarray:
    return np.arange(0.0, n)


def _linspace(t0: float, t1: float, n: int, out: np.ndarray, first: int = 0) -> None:
    """``numpy.linspace(t0, t1, n)[first:]`` into ``out``, bit for bit (the same operations:
    ``arange * step + t0``, the last point ``t1``), without its ~10 us of Python."""
    step = (t1 - t0) / (n - 1)
    if step == 0.0 or n < 2:  # linspace's special cases
        out[:] = np.linspace(t0, t1, n)[first:]
        return
    np.multiply(_arange(n)[first:], step, out=out)
    out += t0
    out[-1] = t1


def grid(h: ClaspHalves, n_points: int) -> dict[str, np.ndarray]:
    """Geometry (:data:`GRID_ROWS`) and cumulative integrals ``cum_<integrand>`` on the grid
    (D = 1), by increasing u."""
    nb, na = split(n_points)
    ev, args, res = G._buffer(("grid_rows", n_points), lambda: grid_function(n_points))
    _linspace(h.B.t0, h.B.t1, nb, args[0])
    _linspace(h.A.t0, h.A.t1, na, args[1], first=1)
    args[2][0], args[3][0] = h.p, h.q
    ev()
    rows = res.reshape(len(GRID_ROWS), n_points).copy()
    cum = np.empty((4, n_points))
    cum[:, :nb] = (cumulative_matrix(h.B.degree, nb) @ h.B.coef).T
    # the whole product, then the shared point dropped (a product's rounding may depend on
    # its shape)
    cum[:, nb:] = (cumulative_matrix(h.A.degree, na) @ h.A.coef).T[:, 1:] + h.B.total()[:, None]
    out = dict(zip(GRID_ROWS, rows, strict=True))
    out.update(zip((f"cum_{k}" for k in INTEGRANDS), cum, strict=True))
    out.update(rows=rows, cum=cum)  # the same, as matrices (for add_arrays)
    return out


# ----------------------------------------------------------------- the assembled curves
#: source rows of the gather (each n_points long, physical units), then the strands; the
#: per-tube arrays are copied as they are (into the one buffer, see :func:`add_arrays`)
_PLAIN = ("u", "s_A", "s_B", "curvature_A", "curvature_B", "beta_A", "beta_B",
          "line_pressure_A", "line_pressure_B")
_SRC = ("s_A", "s_B", "x_A", "x_B", "y", "z", "u", "curvature_A", "curvature_B", "beta_A",
        "beta_B", "line_pressure_A", "line_pressure_B", "cx", "cy", "cz")
_NS = STRAND.size
#: the assembled outputs and their shapes' trailing size (1: a 1-D array)
_ASSEMBLED = (*((k, 1) for k in _PLAIN), ("chord_A", 3), ("chord_B", 3),
              ("centreline_A", 3), ("arc_A", 1), ("centreline_B", 3), ("arc_B", 1),
              ("contact_line", 3), ("contact_set", 2))


@functools.lru_cache(maxsize=16)
def _index_map(n: int) -> tuple[np.ndarray, np.ndarray, tuple[tuple[str, int, int, int], ...]]:
    """(index, sign, layout) of every assembled output in the source vector of
    :func:`add_arrays` (rows of :data:`_SRC`, then strand A (19, 3), strand B (19, 3), the arc
    lengths along strand A, along strand B, and a zero); ``layout`` holds (name, start,
    rows, columns) of each output in the gathered buffer."""
    row = {k: (np.arange(n) + i * n, np.ones(n)) for i, k in enumerate(_SRC)}
    base = len(_SRC) * n
    zero = (np.full(n, base + 6 * _NS + 2 * _NS), np.ones(n))

    def strand(offset: int, width: int) -> tuple[np.ndarray, np.ndarray]:
        i = base + offset + np.arange(_NS * width).reshape(_NS, width)
        return (i if width > 1 else i[:, 0]), np.ones(i.shape if width > 1 else _NS)

    def pts(*cols):  # (index, sign) of an (m, k) point array from (index, sign) columns
        return np.stack([c[0] for c in cols], 1), np.stack([c[1] for c in cols], 1)

    def neg(a, cols=slice(None)):
        s = a[1].copy()
        s[..., cols] *= -1
        return a[0], s

    def rev(a):
        return a[0][::-1], a[1][::-1]

    def tail(a):
        return a[0][1:], a[1][1:]

    def cat(*parts):
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    rA, rB = pts(row["x_A"], row["y"], zero), pts(row["x_B"], zero, row["z"])
    stA, stB = strand(0, 3), strand(3 * _NS, 3)
    sstA, sstB = strand(6 * _NS, 1), strand(7 * _NS, 1)
    sA, sB = row["s_A"], row["s_B"]
    segA = rev(rA)
    cl = pts(row["cx"], row["cy"], row["cz"])
    out = {
        **{k: row[k] for k in _PLAIN},
        "chord_A": rA, "chord_B": rB,
        # full centrelines: strand -> touch-down (+) -> apex -> touch-down (-) -> strand
        "centreline_A": cat(stA, segA, tail(rev(neg(segA, 1))), rev(neg(stA, 1))),
        "arc_A": cat(sstA, rev(sA), tail(neg(sA)), rev(neg(sstA))),
        "centreline_B": cat(stB, rB, tail(rev(neg(rB, 2))), rev(neg(stB, 2))),
        "arc_B": cat(sstB, sB, tail(rev(neg(sB))), rev(neg(sstB))),
        # loop: A+B+ (u 1->0), A-B+ (0->1), A-B- (1->0), A+B- (0->1), closed
        "contact_line": cat(rev(cl), tail(neg(cl, 1)), tail(rev(neg(cl, slice(1, 3)))),
                            tail(neg(cl, 2))),
        "contact_set": cat(rev(pts(sA, sB)), tail(neg(pts(sA, sB), 0)),
                           tail(rev(neg(pts(sA, sB)))), tail(neg(pts(sA, sB), 1))),
    }
    layout, start = [], 0
    for name, width in _ASSEMBLED:
        m = out[name][0].shape[0]
        layout.append((name, start, m, width))
        start += m * width
    index = np.concatenate([out[k][0].ravel() for k, _ in _ASSEMBLED])
    sign = np.concatenate([out[k][1].ravel() for k, _ in _ASSEMBLED])
    return index, sign, tuple(layout)


def _strands(src: np.ndarray, R: np.ndarray, strand: float, thA: float, thB: float) -> None:
    """The straight strands and their arc lengths into the tail of the source vector."""
    strand_s = strand * STRAND  # arc length along a straight strand, outer end first
    dirA = np.array([-np.cos(thA / 2), np.sin(thA / 2), 0.0])
    dirB = np.array([np.cos(thB / 2), 0.0, np.sin(thB / 2)])
    row = {k: i for i, k in enumerate(_SRC)}
    tdA = np.array([R[row["x_A"], -1], R[row["y"], -1], 0.0])  # A's touch-down (u = 1)
    tdB = np.array([R[row["x_B"], 0], 0.0, R[row["z"], 0]])  # B's touch-down (u = 0)
    tail = src[R.size:]
    # tdA + outer(strand_s, dirA): the same products as numpy.outer
    np.add(tdA, strand_s[:, None] * dirA, out=tail[:3 * _NS].reshape(_NS, 3))
    np.add(tdB, strand_s[:, None] * dirB, out=tail[3 * _NS:6 * _NS].reshape(_NS, 3))
    np.add(R[row["s_A"], -1], strand_s, out=tail[6 * _NS:7 * _NS])
    np.add(R[row["s_B"], 0], strand_s, out=tail[7 * _NS:8 * _NS])
    tail[-1] = 0.0


def _matrices(g: dict) -> tuple[np.ndarray, np.ndarray]:
    """The geometry (:data:`GRID_ROWS`) and cumulative integrals of a grid as matrices."""
    geo = g["rows"] if "rows" in g else np.stack([g[k] for k in GRID_ROWS])
    cum = g["cum"] if "cum" in g else np.stack([g[f"cum_{k}"] for k in INTEGRANDS])
    return geo, cum


def add_arrays(res, g: dict, D: float, TA: float, TB: float, rho: float,
               strand: float, thA: float, thB: float, eA: float) -> None:
    """Grid diagnostics (into ``res.values``), arrays and lazy interpolants from the grid
    ``g`` (D = 1; :func:`grid`, or the ``arclength`` parametrisation's grid) into ``res``.

    Rows are computed a block at a time (one operation for rows that get the same one),
    written straight into the source vector of the gather; every element is the result of
    the same floating-point operations as the per-array formulas in the comments."""
    geo, cum = _matrices(g)
    n = cum.shape[1]
    tot = cum[:, -1]
    # s_B = L_B - cum (from B's apex, u = 1), x_A = sin(theta_A/2) + X_A - cum, x_B = X_B -
    # cum (x_B = 0 at B's apex); s_A = cum (from A's apex, u = 0)
    sxx = np.array([tot[1], np.sin(thA / 2) + tot[2], tot[3]])[:, None] - cum[1:]
    yz = geo[1:3]
    # invariants along the solution, from the *integrated* x-coordinates
    dx = sxx[1] - sxx[2]
    p = np.sin(eA / 2)
    sines = np.sin(np.arctan2(yz, dx))
    fx = sines[0] + (TB / TA) * sines[1]
    sq = yz**2
    y, z = yz
    res.values.update({
        "theta_A_end_deg": float(np.degrees(np.pi - 2 * np.arctan2(y[-1], dx[-1]))),
        "theta_B_end_deg": float(np.degrees(np.pi - 2 * np.arctan2(z[0], dx[0]))),
        "chord_length_error": float(np.max(np.abs(np.sqrt(dx**2 + sq[0] + sq[1]) - 1.0))),
        "x_force_error": float(np.max(np.abs(fx - p)) / p),
    })
    src = np.empty(len(_SRC) * n + 8 * _NS + 1)
    R = src[:len(_SRC) * n].reshape(len(_SRC), n)  # rows in the order of _SRC
    np.multiply(cum[0], D, out=R[0])  # s_A * D
    np.multiply(sxx, D, out=R[1:4])  # s_B, x_A, x_B times D
    np.multiply(yz, D, out=R[4:6])  # y, z times D
    R[6] = geo[0]  # u
    np.divide(geo[3:5], D, out=R[7:9])  # curvature = kappa / D
    R[9:11] = geo[5:7]  # beta
    np.divide(np.array([[TA], [TB]]) * geo[7:9], D, out=R[11:13])  # T lam / D
    # the contact line divides each chord in the ratio R_A : R_B: r_A + rho (r_B - r_A) of
    # the chord A+B+ and its mirror images: cx = x_A + rho (x_B - x_A), cy = y + rho (0 - y)
    # = y - rho y, cz = rho z (per coordinate, the same operations)
    np.multiply(np.subtract(R[3], R[2], out=R[13]), rho, out=R[13])
    R[13] += R[2]
    np.subtract(R[4], np.multiply(R[4], rho, out=R[14]), out=R[14])
    np.multiply(R[5], rho, out=R[15])
    _strands(src, R, strand, thA, thB)
    index, sign, layout = _index_map(n)
    # every array is a view of its own slice of one buffer (Result.check_finite sums it once)
    buf = src[index]
    buf *= sign
    arrays = {}
    for name, start, m, width in layout:
        v = buf[start:start + m * width]
        arrays[name] = v.reshape(m, width) if width > 1 else v
    res.arrays = arrays
    res.interpolants = interpolants(arrays)


class LazySplines(Mapping):
    """Cubic-spline interpolants, each built on first access (they cost more than the solve)."""

    def __init__(self, factories: dict[str, Callable[[], CubicSpline]]):
        self._factories = factories
        self._built: dict[str, CubicSpline] = {}

    def __getitem__(self, key: str) -> CubicSpline:
        if key not in self._built:
            self._built[key] = self._factories[key]()
        return self._built[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._factories)

    def __len__(self) -> int:
        return len(self._factories)


def interpolants(arr: dict[str, np.ndarray]) -> Mapping[str, CubicSpline]:
    """Cubic-spline interpolants of the per-tube profiles against arc length from the apex:
    ``curvature_A(s_A)``, ``beta_A``, ``line_pressure_A``, the same for B, ``s_B_of_s_A``.
    Outside the sampled range (0 <= s <= the contact half-length) they return NaN: the
    profiles are not defined beyond touch-down, and a spline would extrapolate wildly."""
    sA, sB = arr["s_A"], arr["s_B"][::-1]
    fac: dict[str, Callable[[], CubicSpline]] = {}
    for key in ("curvature", "beta", "line_pressure"):
        fac[f"{key}_A"] = lambda k=key: CubicSpline(sA, arr[f"{k}_A"], extrapolate=False)
        fac[f"{key}_B"] = lambda k=key: CubicSpline(sB, arr[f"{k}_B"][::-1],
                                                    extrapolate=False)
    fac["s_B_of_s_A"] = lambda: CubicSpline(sA, arr["s_B"], extrapolate=False)
    return LazySplines(fac)

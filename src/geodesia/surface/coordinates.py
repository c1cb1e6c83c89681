"""Generalized barycentric coordinates of a planar cage: mean value and harmonic coordinates.

A *cage* is a simple polygon given by its ``k`` vertices ``(k, 2)`` in order (either
orientation; the last vertex connects back to the first). Coordinates ``w (p, k)`` of
points ``x (p, 2)`` sum to one and reproduce the points, ``w @ cage = x``: moving the cage
vertices then moves the points (:mod:`geodesia.surface.warp`).

- :func:`mean_value_coordinates` (Floater 2003), in the closed form of Hormann and Floater
  (2006, "Mean value coordinates for arbitrary planar polygons", eq. 11 with signed
  angles): defined everywhere in the plane for any simple polygon, convex or not, inside
  and outside; smooth away from the vertices, linear on the edges, a Kronecker delta at
  the vertices. They can be negative (inside a non-convex cage and outside).
- :func:`harmonic_coordinates` (Joshi, Meyer, DeRose, Green and Sanocki 2007): each
  coordinate function solves Laplace's equation inside the cage with piecewise-linear
  boundary data (1 at its vertex, 0 at the others). They are non-negative and defined
  inside the cage only; here they are piecewise-linear finite elements on a constrained
  Delaunay triangulation of the interior (Shewchuk's Triangle), so that linear precision
  holds up to the discretisation error, which shrinks with ``max_area``.

The coordinates are invariant under a swap of the two axes: cages and points may be in
numpy ``(row, col)`` order, as everywhere in geodesia, or in ``(x, y)``, as long as both
use the same order.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import triangle

from .._validate import as_numeric, first_index
from ..mesh.trimesh import TriMesh
from .factor import DirichletSolver
from .operators import laplacian

__all__ = [
    "HarmonicCoordinates",
    "as_cage",
    "cage_contains",
    "harmonic_coordinates",
    "mean_value_coordinates",
    "mean_value_coordinates_3d",
]

_TOL = 1e-13  # distance to a vertex or an edge, relative to the cage's coordinates, counted as zero
_CHUNK = 2**20  # entries (points x cage vertices) per vectorised block


def as_cage(name: str, cage: object) -> np.ndarray:
    """A simple polygon as a C-contiguous ``(k, 2)`` float64 array, checked.

    ``k >= 3`` finite vertices, no zero-length edge, no two edges crossing or touching
    other than consecutive edges at their shared vertex, and a non-zero area. Raises
    ``ValueError`` (``TypeError`` for non-numeric input) whose message starts with
    ``name``.

    Examples
    --------
    >>> as_cage("cage", [[0, 0], [1, 0], [0, 1]]).shape
    (3, 2)
    >>> as_cage("cage", [[0, 0], [1, 1], [1, 0], [0, 1]])
    Traceback (most recent call last):
    ...
    ValueError: cage: the polygon intersects itself (edges 0 and 2 cross); a cage must be a simple polygon
    """
    c = as_numeric(name, cage).astype(np.float64)
    if c.ndim != 2 or c.shape[1] != 2 or c.shape[0] < 3:
        raise ValueError(f"{name}: expected shape (k, 2) with k >= 3 polygon vertices, got {c.shape}")
    bad = ~np.isfinite(c).all(axis=1)
    if bad.any():
        i = first_index(bad)
        raise ValueError(f"{name}: {int(bad.sum())} vertex(es) are not finite, the first is {name}[{i}] = {c[i].tolist()}")
    edge = np.roll(c, -1, axis=0) - c
    zero = ~np.any(edge != 0, axis=1)
    if zero.any():
        i = first_index(zero)
        raise ValueError(f"{name}: {int(zero.sum())} zero-length edge(s), the first joins vertices {i} and {(i + 1) % len(c)} (repeated vertex)")
    pair = _crossing_edges(c)
    if pair is not None:
        raise ValueError(f"{name}: the polygon intersects itself (edges {pair[0]} and {pair[1]} cross); a cage must be a simple polygon")
    return np.ascontiguousarray(c)


def _crossing_edges(c: np.ndarray) -> tuple[int, int] | None:
    """The first pair of edges of the polygon that intersect improperly, or None."""
    k = len(c)
    a, b = c, np.roll(c, -1, axis=0)
    i, j = np.triu_indices(k, 1)
    adjacent = (j == i + 1) | ((i == 0) & (j == k - 1))

    def orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))

    def on_segment(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:  # r on segment pq, given collinear
        return np.all((np.minimum(p, q) <= r) & (r <= np.maximum(p, q)), axis=1)

    o1, o2 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    o3, o4 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    cross = (o1 * o2 < 0) & (o3 * o4 < 0)
    touch = ((o1 == 0) & on_segment(a[i], b[i], a[j])) | ((o2 == 0) & on_segment(a[i], b[i], b[j]))
    touch |= ((o3 == 0) & on_segment(a[j], b[j], a[i])) | ((o4 == 0) & on_segment(a[j], b[j], b[i]))
    # consecutive edges meet at their shared vertex; they overlap only when they fold back
    fold = (o1 == 0) & (o2 == 0) & (np.einsum("ij,ij->i", b[i] - a[i], b[j] - a[j]) < 0)
    bad = np.where(adjacent, fold, cross | touch)
    if not bad.any():
        return None
    f = first_index(bad)
    return int(i[f]), int(j[f])


def _as_query(points: object, dim: int = 2) -> np.ndarray:
    p = as_numeric("points", points).astype(np.float64)
    if p.ndim == 1 and p.shape == (dim,):
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != dim:
        raise ValueError(f"points: expected shape (p, {dim}), got {p.shape}")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = first_index(bad)
        raise ValueError(f"points: {int(bad.sum())} point(s) are not finite, the first is points[{i}] = {p[i].tolist()}")
    return p


def _chunks(p: int, k: int) -> list[slice]:
    step = max(1, _CHUNK // k)
    return [slice(s, min(s + step, p)) for s in range(0, p, step)]


def _polar(cage: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per point and edge i = (v_i, v_i+1): r_i, r_i+1, 2 A_i (signed area x 2), D_i (dot)."""
    nxt = np.roll(np.arange(len(cage)), -1)
    sx = cage[None, :, 0] - x[:, 0, None]
    sy = cage[None, :, 1] - x[:, 1, None]
    sx1, sy1 = sx[:, nxt], sy[:, nxt]
    r = np.hypot(sx, sy)
    a2 = sx * sy1
    a2 -= sy * sx1
    d = sx * sx1
    d += sy * sy1
    return r, r[:, nxt], a2, d


def _boundary(cage: np.ndarray, r: np.ndarray, r1: np.ndarray, a2: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boolean (p, k) masks: the point is cage vertex i; the point is inside edge i.

    Both tests compare a distance with ``_TOL`` times the size of the cage's coordinates
    (the rounding of ``v_i - x`` is absolute): the distance to the vertex, and the
    distance to the edge's line (``|2 A_i| / |edge|``) with the edge seen at an obtuse angle.
    """
    scale = _TOL * float(max(np.abs(cage).max(), np.ptp(cage, axis=0).max()))
    length = np.linalg.norm(np.roll(cage, -1, axis=0) - cage, axis=1)
    at_vertex = r <= scale
    on_edge = (d < 0) & (np.abs(a2) <= scale * length)
    return at_vertex, on_edge


def mean_value_coordinates(cage: object, points: object) -> np.ndarray:
    """Mean value coordinates of points with respect to a polygon (any simple polygon).

    With ``s_i = v_i - x``, ``r_i = |s_i|`` and ``alpha_i`` the *signed* angle from
    ``s_i`` to ``s_i+1``, the weights are ``w_i = (tan(alpha_i-1 / 2) + tan(alpha_i / 2)) /
    r_i`` and the coordinates ``w / sum(w)`` (Hormann and Floater 2006, which prove that
    the sum never vanishes off the boundary). ``tan(alpha / 2)`` is computed as ``2 A /
    (r_i r_i+1 + D)`` or ``(r_i r_i+1 - D) / (2 A)`` (``A`` the signed area, ``D`` the dot
    product), whichever has no cancellation. A point at a cage vertex gets that vertex's
    Kronecker delta, a point on an edge the linear interpolation of its two end points.

    Parameters
    ----------
    cage : array_like, shape (k, 2)
        Polygon vertices in order, either orientation, convex or not (see :func:`as_cage`).
    points : array_like, shape (p, 2)
        Query points, anywhere in the plane, in the cage's coordinate order.

    Returns
    -------
    ndarray, shape (p, k)
        Coordinates: each row sums to one and ``w @ cage`` equals ``points`` (to rounding).

    Examples
    --------
    >>> import numpy as np
    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> w = mean_value_coordinates(square, [[0.5, 0.5], [0.25, 0.0], [1, 1], [2.0, 0.5]])
    >>> np.round(w, 6).tolist()[:3]
    [[0.25, 0.25, 0.25, 0.25], [0.75, 0.25, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    >>> bool(np.allclose(w @ np.asarray(square, float), [[0.5, 0.5], [0.25, 0], [1, 1], [2, 0.5]]))
    True
    """
    c = as_cage("cage", cage)
    x = _as_query(points)
    out = np.empty((len(x), len(c)))
    for sl in _chunks(len(x), len(c)):
        out[sl] = _mvc_block(c, x[sl])
    return out


def _mvc_block(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    r, r1, a2, d = _polar(c, x)
    at_vertex, on_edge = _boundary(c, r, r1, a2, d)
    rr = r * r1
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d >= 0, a2 / (rr + d), (rr - d) / a2)  # tan(alpha_i / 2), signed
        w = (np.roll(t, 1, axis=1) + t) / r
        w /= w.sum(axis=1, keepdims=True)
    edge_rows = np.flatnonzero(on_edge.any(axis=1) & ~at_vertex.any(axis=1))
    if edge_rows.size:
        e = np.argmax(on_edge[edge_rows], axis=1)
        ra, rb = r[edge_rows, e], r1[edge_rows, e]
        w[edge_rows] = 0.0
        w[edge_rows, e] = rb / (ra + rb)
        w[edge_rows, (e + 1) % c.shape[0]] = ra / (ra + rb)
    vertex_rows = np.flatnonzero(at_vertex.any(axis=1))
    if vertex_rows.size:
        w[vertex_rows] = 0.0
        w[vertex_rows, np.argmax(at_vertex[vertex_rows], axis=1)] = 1.0
    return w


def cage_contains(cage: object, points: object) -> np.ndarray:
    """True for the points inside the polygon or on its boundary.

    The winding number (the sum of the signed angles the edges subtend, over ``2 pi``) is
    1 or -1 inside a simple polygon and 0 outside; points on an edge or at a vertex (to
    rounding) count as inside.

    Examples
    --------
    >>> cage_contains([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2]], [[1, 0.5], [1, 1.5], [2, 1]]).tolist()
    [True, False, True]
    """
    c = as_cage("cage", cage)
    x = _as_query(points)
    out = np.empty(len(x), dtype=bool)
    for sl in _chunks(len(x), len(c)):
        r, r1, a2, d = _polar(c, x[sl])
        at_vertex, on_edge = _boundary(c, r, r1, a2, d)
        winding = np.arctan2(a2, d).sum(axis=1) / (2 * np.pi)
        out[sl] = (np.abs(winding) > 0.5) | at_vertex.any(axis=1) | on_edge.any(axis=1)
    return out


def mean_value_coordinates_3d(cage: TriMesh, points: object) -> np.ndarray:
    """Mean value coordinates of points with respect to a closed triangle mesh (Ju, Schaefer
    and Warren 2005, "Mean value coordinates for closed triangular meshes", their robust
    form), inside or outside.

    Each face adds to its three vertices the integral of ``1 / |p - x|`` over its central
    projection on the unit sphere around ``x``; angles are taken as ``2 atan2(|u - v|,
    |u + v|)`` (accurate at every angle). A point at a cage vertex gets its Kronecker
    delta, a point on a face the face's barycentric coordinates (linear on the edges).
    Inside the cage linear precision holds to rounding (1e-12); outside, the closed form
    loses digits with the distance, as faces seen at small solid angles or edge-on cancel
    (an icosphere cage of radius 1: 4e-12 at radius 1.1, 2e-10 at 2, 4e-7 at 8).

    Parameters
    ----------
    cage : TriMesh
        A closed, consistently oriented triangle mesh (its vertices are the cage's).
    points : array_like, shape (p, 3)

    Returns
    -------
    ndarray, shape (p, k)
        ``k = cage.n_vertices``; rows sum to one and ``w @ cage.vertices = points``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> cube = TriMesh.icosphere(0)
    >>> w = mean_value_coordinates_3d(cube, [[0.1, 0.2, -0.3], [3.0, 0.0, 0.0]])
    >>> bool(np.allclose(w.sum(axis=1), 1)), bool(np.allclose(w @ cube.vertices, [[0.1, 0.2, -0.3], [3, 0, 0]]))
    (True, True)
    """
    if not isinstance(cage, TriMesh):
        raise TypeError(f"cage: expected a geodesia.TriMesh (a closed triangle cage), got {type(cage).__name__}")
    if not cage.is_closed or not cage.is_oriented:
        raise ValueError("cage: a 3-D cage must be a closed, consistently oriented triangle mesh")
    x = _as_query(points, 3)
    v, f = cage.vertices, cage.faces
    out = np.empty((len(x), len(v)))
    for sl in _chunks(len(x), 9 * len(f)):
        out[sl] = _mvc3_block(v, f, x[sl])
    return out


def _mvc3_block(v: np.ndarray, f: np.ndarray, x: np.ndarray) -> np.ndarray:
    scale = _TOL * float(max(np.abs(v).max(), np.ptp(v, axis=0).max()))
    s = v[None, :, :] - x[:, None, :]
    d = np.linalg.norm(s, axis=2)  # (p, k)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (s / d[..., None])[:, f]  # (p, m, 3 corners, 3)
        dc = d[:, f]
        a, b = np.roll(u, -1, axis=2), np.roll(u, 1, axis=2)  # the two other corners: theta_i faces corner i
        theta = 2 * np.arctan2(np.linalg.norm(a - b, axis=3), np.linalg.norm(a + b, axis=3))
        h = 0.5 * theta.sum(axis=2)
        sin = np.sin(theta)
        sin1, sin2 = np.roll(sin, -1, axis=2), np.roll(sin, 1, axis=2)
        c = 2 * np.sin(h)[..., None] * np.sin(h[..., None] - theta) / (sin1 * sin2) - 1
        sign = np.sign(np.einsum("pmi,pmi->pm", u[:, :, 0], np.cross(u[:, :, 1], u[:, :, 2])))
        sc = sign[..., None] * np.sqrt(np.maximum(1 - c * c, 0))
        c1, c2 = np.roll(c, -1, axis=2), np.roll(c, 1, axis=2)
        t1, t2 = np.roll(theta, -1, axis=2), np.roll(theta, 1, axis=2)
        w = (theta - c1 * t2 - c2 * t1) / (dc * sin1 * np.roll(sc, 1, axis=2))
    on_face = np.pi - h <= 1e-12
    in_plane = ~np.isfinite(w).all(axis=2) | (np.abs(sc) <= 1e-12).any(axis=2)  # x in the face's plane, outside it
    w[in_plane | on_face] = 0.0
    corners = sp.csr_matrix((np.ones(f.size), (np.arange(f.size), f.reshape(-1))), shape=(f.size, len(v)))
    out = np.asarray((corners.T @ w.reshape(len(x), -1).T).T)
    with np.errstate(divide="ignore", invalid="ignore"):
        out /= out.sum(axis=1, keepdims=True)
    rows, faces = np.nonzero(on_face)
    if rows.size:  # on a face: its barycentric coordinates, sin(theta_i) d_i-1 d_i+1
        bary = sin[rows, faces] * np.roll(dc[rows, faces], -1, axis=1) * np.roll(dc[rows, faces], 1, axis=1)
        out[rows] = 0.0
        out[rows[:, None], f[faces]] = bary / bary.sum(axis=1, keepdims=True)
    vr, vc = np.nonzero(d <= scale)
    out[vr] = 0.0
    out[vr, vc] = 1.0
    return out


class HarmonicCoordinates:
    """Harmonic coordinates of a cage, solved once on a triangulation of its interior.

    The interior is triangulated by Triangle (constrained Delaunay, minimum angle
    ``min_angle``, no triangle larger than ``max_area``), so that the cotangent
    Laplacian's weights on interior edges are non-negative and the discrete maximum
    principle holds: the coordinates lie in [0, 1]. One Laplace problem per cage vertex,
    with the piecewise-linear boundary data (1 at the vertex, falling linearly to 0 at its
    neighbours along the two edges), is solved with one factorisation of the Dirichlet
    Laplacian (:class:`~geodesia.surface.factor.DirichletSolver`, ``k`` right-hand sides).
    Calling the object interpolates the solution linearly in the triangle containing each
    point.

    Parameters
    ----------
    cage : array_like, shape (k, 2)
        A simple polygon (see :func:`as_cage`).
    max_area : float, optional
        Largest triangle area of the triangulation; default ``area(cage) / 4000`` (a few
        thousand vertices). The error of linear precision falls about linearly with it.
    min_angle : float
        Smallest triangle angle in degrees (Triangle's quality bound, at most 33).

    Attributes
    ----------
    cage : ndarray (k, 2)
    mesh : TriMesh
        The triangulation, in the plane ``z = 0``; its first ``k`` vertices are the cage's.
    values : ndarray (n, k)
        The coordinate functions at the mesh vertices.

    Examples
    --------
    >>> import numpy as np
    >>> h = HarmonicCoordinates([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2]], max_area=0.01)
    >>> w = h([[1.0, 0.5], [0.5, 1.0]])
    >>> bool(np.allclose(w.sum(axis=1), 1)), bool(w.min() >= 0)
    (True, True)
    >>> h([[1.0, 1.5]])
    Traceback (most recent call last):
    ...
    ValueError: points: 1 point(s) lie outside the cage (harmonic coordinates are defined inside only), the first is points[0] = [1.0, 1.5]
    """

    def __init__(self, cage: object, *, max_area: float | None = None, min_angle: float = 30.0) -> None:
        c = as_cage("cage", cage)
        area = 0.5 * abs(float(np.sum(c[:, 0] * np.roll(c[:, 1], -1) - np.roll(c[:, 0], -1) * c[:, 1])))
        if max_area is None:
            max_area = area / 4000
        if isinstance(max_area, bool) or not isinstance(max_area, int | float | np.integer | np.floating) or not max_area > 0:
            raise ValueError(f"max_area: expected a number > 0, got {max_area!r}")
        if max_area < area * 1e-7:
            raise ValueError(f"max_area: {max_area:g} would make over 10**7 triangles (cage area {area:g})")
        if isinstance(min_angle, bool) or not isinstance(min_angle, int | float | np.integer | np.floating) or not 0 <= min_angle <= 33:
            raise ValueError(f"min_angle: expected degrees in [0, 33] (Triangle's quality bound), got {min_angle!r}")
        k = len(c)
        segments = np.stack([np.arange(k), (np.arange(k) + 1) % k], axis=1)
        tri = triangle.triangulate({"vertices": c, "segments": segments}, f"pq{_decimal(min_angle)}a{_decimal(max_area)}Q")
        v2 = np.asarray(tri["vertices"], dtype=np.float64)
        self.cage: np.ndarray = c
        self.mesh: TriMesh = TriMesh(np.column_stack([v2, np.zeros(len(v2))]), np.asarray(tri["triangles"], dtype=np.int64))
        fixed = np.flatnonzero(np.asarray(tri["vertex_markers"]).reshape(-1) != 0)
        boundary_values = mean_value_coordinates(c, v2[fixed])  # linear along the edges, delta at vertices
        solver = DirichletSolver(laplacian(self.mesh, kind="cotan"), fixed)
        self.values: np.ndarray = np.asarray(solver.solve(boundary_values))

    def __repr__(self) -> str:
        return f"HarmonicCoordinates(k={len(self.cage)}, n_vertices={self.mesh.n_vertices}, n_faces={self.mesh.n_faces})"

    def __call__(self, points: object) -> np.ndarray:
        """Coordinates ``(p, k)`` of points inside the cage (``ValueError`` naming ``points`` outside)."""
        x = _as_query(points)
        outside = ~cage_contains(self.cage, x)
        if outside.any():
            i = first_index(outside)
            raise ValueError(
                f"points: {int(outside.sum())} point(s) lie outside the cage (harmonic coordinates are defined inside "
                f"only), the first is points[{i}] = {x[i].tolist()}"
            )
        face, bary = _locate_points(self.mesh, x)
        f = self.mesh.faces[face]
        return np.einsum("pj,pjk->pk", bary, self.values[f])


def _decimal(x: float) -> str:
    """A number as Triangle's switches read it (digits and a point: no exponent)."""
    return np.format_float_positional(float(x), trim="-")


def _locate_points(mesh: TriMesh, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The face of a planar mesh (``z = 0``) containing each point, and its barycentric
    coordinates ``(p, 3)``; ``ValueError`` naming ``points`` for a point in no face.

    Candidates are the faces whose centroids are nearest (a k-d tree), 8, then 64; the
    points still unplaced (graded meshes) are tested against every face, in blocks, and
    take the best face when within rounding of it (barycentric coordinates clipped at 0:
    the callers pass points already found inside the cage, to rounding).
    """
    from scipy.spatial import cKDTree

    v, f = mesh.vertices[:, :2], mesh.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tol = 1e-12

    def bary(cand: np.ndarray, x: np.ndarray) -> np.ndarray:  # cand (q, j) faces, x (q, 2) -> (q, j, 3)
        ax = a[cand] - x[:, None, :]
        bx = b[cand] - x[:, None, :]
        cx = c[cand] - x[:, None, :]
        la = (bx[..., 0] * cx[..., 1] - bx[..., 1] * cx[..., 0]) / det[cand]
        lb = (cx[..., 0] * ax[..., 1] - cx[..., 1] * ax[..., 0]) / det[cand]
        return np.stack([la, lb, 1 - la - lb], axis=-1)

    face = np.full(len(points), -1, dtype=np.int64)
    coords = np.zeros((len(points), 3))
    tree = cKDTree((a + b + c) / 3)
    for kk in (8, 64, len(f)):
        kk, last = min(kk, len(f)), kk >= len(f)
        todo = np.flatnonzero(face < 0)
        for s in range(0, todo.size, max(1, _CHUNK // kk)):
            rows = todo[s : s + max(1, _CHUNK // kk)]
            cand = np.broadcast_to(np.arange(kk), (len(rows), kk)) if last else tree.query(points[rows], k=kk)[1].reshape(len(rows), kk)
            lam = bary(cand, points[rows])
            pick = np.argmax(lam.min(axis=2), axis=1)
            lam = lam[np.arange(len(rows)), pick]
            ok = lam.min(axis=1) >= (-1e-6 if last else -tol)
            if last:  # within rounding of its nearest face: clip onto it
                lam = np.maximum(lam, 0.0)
                lam /= lam.sum(axis=1, keepdims=True)
            face[rows[ok]] = cand[np.arange(len(rows)), pick][ok]
            coords[rows[ok]] = lam[ok]
    missing = face < 0
    if missing.any():
        i = first_index(missing)
        raise ValueError(f"points: {int(missing.sum())} point(s) lie in no face of the mesh, the first is points[{i}] = {points[i].tolist()}")
    return face, coords


def harmonic_coordinates(cage: object, points: object, *, max_area: float | None = None) -> np.ndarray:
    """Harmonic coordinates (Joshi et al. 2007) of points inside a polygon.

    A shortcut for ``HarmonicCoordinates(cage, max_area=max_area)(points)``; build the
    :class:`HarmonicCoordinates` once to query many point sets.

    Parameters
    ----------
    cage : array_like, shape (k, 2)
        A simple polygon (see :func:`as_cage`).
    points : array_like, shape (p, 2)
        Points inside the cage or on its boundary; ``ValueError`` naming ``points`` for a
        point outside.
    max_area : float, optional
        Largest triangle of the discretisation (default ``area(cage) / 4000``).

    Returns
    -------
    ndarray, shape (p, k)
        Non-negative coordinates summing to one.

    Examples
    --------
    >>> import numpy as np
    >>> w = harmonic_coordinates([[0, 0], [1, 0], [1, 1], [0, 1]], [[0.5, 0.5], [1.0, 0.25]], max_area=0.001)
    >>> np.round(w, 2).tolist()
    [[0.25, 0.25, 0.25, 0.25], [0.0, 0.75, 0.25, 0.0]]
    """
    return HarmonicCoordinates(cage, max_area=max_area)(points)

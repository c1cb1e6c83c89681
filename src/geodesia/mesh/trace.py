"""Geodesic paths on triangle meshes: descent across faces from a point to its seed.

The path follows the characteristics of the distance map of a
:class:`~geodesia.MeshFront`, face by face, each step a straight segment inside one face
(in the face's intrinsic layout from its metric edge lengths, so unit, weighted and
tensor metrics are treated alike). In a face, the characteristic is the straight line
towards the face's *virtual source*: the point at distances ``u_a - v0`` and
``u_b - v0`` from the face's two lowest vertices (v0 the seed value), on the far side of
their edge, the same model as the march's update; for a point source on a flat strip it
is exact, so paths are straight there, whatever the triangles' shape. Where there is no
virtual source (circles that do not meet), the path follows ``-G^-1 grad u`` of the linear
interpolant. Where two faces flow into their shared edge (a valley) the path runs along
the edge; at a vertex it leaves through the face whose flow points into it, through the
virtual acute triangle of an unfolded obtuse corner, or else along the steepest edge. Once
the path is in a face that holds its seed, it goes straight to the seed.
"""

from __future__ import annotations

import numpy as np

from .._result import FrontBase
from .path import MeshPath, as_surface_points
from .trimesh import TriMesh

__all__ = ["face_flows", "trace_mesh_path"]


def face_flows(front: FrontBase) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per face: the virtual source (m, 2) in the face layout (NaN: none), and the flow
    -G^-1 grad u of the linear interpolant in the basis (p1 - p0, p2 - p0) (m, 2)."""
    metric = front.metric
    mesh = metric.mesh
    lay = metric.face_layout
    u = front.distance[mesh.faces]
    if front.labels is not None:
        lab = front.labels[mesh.faces]
        v0 = np.where(lab >= 0, front.seed_values[np.maximum(lab, 0)], np.nan)
        same = (lab == lab[:, :1]).all(axis=1)
    else:
        v0 = np.broadcast_to(front.seed_values[0], u.shape)
        same = np.full(len(u), bool(np.all(front.seed_values == front.seed_values[0])))
    r = u - v0
    order = np.argsort(np.where(np.isfinite(u), u, np.inf), axis=1)
    rows = np.arange(len(u))
    ia, ib, ic = order[:, 0], order[:, 1], order[:, 2]
    A, B, C = lay[rows, ia], lay[rows, ib], lay[rows, ic]
    ra, rb, rc = r[rows, ia], r[rows, ib], r[rows, ic]
    e = B - A
    ell = np.linalg.norm(e, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = ((ra - rb) * (ra + rb) + ell**2) / (2 * ell)
        h = np.sqrt(np.maximum((ra - t) * (ra + t), 0.0))
        h[(ra - t) * (ra + t) < -1e-12 * ra**2] = np.nan  # the circles do not meet
        n = np.stack([-e[:, 1], e[:, 0]], axis=1) / ell[:, None]
        foot = A + t[:, None] * e / ell[:, None]
        S1, S2 = foot + h[:, None] * n, foot - h[:, None] * n
        # of the two intersections, the one whose distance to the third vertex fits best
        m1 = np.abs(np.linalg.norm(C - S1, axis=1) - rc)
        m2 = np.abs(np.linalg.norm(C - S2, axis=1) - rc)
        S = np.where((m1 <= m2)[:, None], S1, S2)
    ok = same & np.isfinite(S).all(axis=1) & (ra >= 0) & (rb >= 0) & np.isfinite(u).all(axis=1)
    S[~ok] = np.nan
    L = metric.lengths
    g11, g22 = L[:, 2] ** 2, L[:, 1] ** 2
    g12 = 0.5 * (g11 + g22 - L[:, 0] ** 2)
    det = g11 * g22 - g12 * g12
    with np.errstate(invalid="ignore"):
        d1, d2 = u[:, 1] - u[:, 0], u[:, 2] - u[:, 0]
        grad = np.stack([-(g22 * d1 - g12 * d2) / det, -(-g12 * d1 + g11 * d2) / det], axis=1)
    return S, grad, lay


def _direction(g: int, b: np.ndarray, S: np.ndarray, grad: np.ndarray, lay: np.ndarray) -> np.ndarray:
    """Flow at the point b of face g, as a barycentric direction (sums to 0)."""
    if np.isfinite(S[g]).all():
        P = b @ lay[g]
        w = S[g] - P
        E = np.stack([lay[g, 1] - lay[g, 0], lay[g, 2] - lay[g, 0]], axis=1)
        a = np.linalg.solve(E, w)
    else:
        a = grad[g]
    return np.array([-(a[0] + a[1]), a[0], a[1]])


def trace_mesh_path(
    front: FrontBase, start: object, barycentric: object = None, *, max_steps: int | None = None, straighten: bool = True
) -> MeshPath:
    """Geodesic path from a vertex or a surface point down to its seed.

    Parameters
    ----------
    front : MeshFront
        A solved map (with ``labels=True`` the path ends at the labelled seed; otherwise
        at the first seed vertex it reaches).
    start : int
        A vertex index, or, with ``barycentric``, a face index.
    barycentric : array_like, shape (3,), optional
        Barycentric coordinates of the start point in face ``start``.
    max_steps : int, optional
        Give up after this many steps (default: 4 times the number of faces); the path
        is then returned with ``seed = -1``.
    straighten : bool
        Then pull the path taut inside the strip of faces it crosses: each point on an
        edge between two consecutive faces of the path slides along its edge to the
        point where the two segments meeting there unfold into a straight line (the
        shortest path in the strip, by Gauss-Seidel sweeps). Unit metric only; other
        metrics keep the traced path.

    Returns
    -------
    MeshPath

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> front = geodesia.march(sphere, 0)
    >>> far = int(np.argmin(sphere.vertices @ sphere.vertices[0]))
    >>> path = front.geodesic(far)
    >>> path.complete, bool(abs(path.length - np.pi) < 0.02)
    (True, True)
    """
    face, bary = _start_point(front.metric.mesh, start, barycentric)
    d0 = float(np.where(bary > 0, front.distance[front.metric.mesh.faces[face]], 0.0) @ bary)
    if not np.isfinite(d0):
        raise ValueError("start: the front did not reach this point (its distance is inf)")
    trace = _Trace(front, face, bary)
    trace.run(4 * trace.mesh.n_faces if max_steps is None else int(max_steps))
    return _as_path(front, trace, d0, straighten)


def _start_point(mesh: TriMesh, start: object, barycentric: object) -> tuple[int, np.ndarray]:
    """The face and barycentric coordinates of the start (a vertex: one of its corners)."""
    if barycentric is not None:
        if isinstance(start, bool) or not isinstance(start, int | np.integer):
            raise TypeError(f"start: expected a face index (int) with barycentric, got {type(start).__name__}")
        fi, b = as_surface_points(mesh, [start], [barycentric])
        return int(fi[0]), b[0]
    if isinstance(start, bool) or not isinstance(start, int | np.integer):
        raise TypeError(f"start: expected a vertex index (int), got {type(start).__name__}")
    if not 0 <= int(start) < mesh.n_vertices:
        raise ValueError(f"start: vertex {int(start)} is out of range [0, {mesh.n_vertices})")
    v = int(start)
    vstart, vcorners = mesh.vertex_corners
    if vstart[v] == vstart[v + 1]:
        raise ValueError(f"start: vertex {v} is in no face")
    c = int(vcorners[vstart[v]])
    return c // 3, np.eye(3)[c % 3]


def _as_path(front: FrontBase, trace: _Trace, d0: float, straighten: bool) -> MeshPath:
    """The traced points as a MeshPath, pulled taut first where asked (unit metric)."""
    mesh, metric = trace.mesh, front.metric
    fa = np.asarray(trace.out_f, dtype=np.int64)
    ba = np.asarray(trace.out_b)
    if straighten and metric.cost is None and metric.tensors is None and len(fa) > 2:
        ba = _straighten(mesh, fa, ba)
    pts = np.einsum("kj,kjd->kd", ba, mesh.vertices[mesh.faces[fa]])
    reached = trace.reached
    end_value = float(front.seed_values[int(np.flatnonzero(front.seeds == reached)[0])]) if reached >= 0 else 0.0
    return MeshPath(faces=fa, barycentric=ba, points=pts, seed=reached, geodesic_length=d0 - end_value)


class _Trace:
    """The state of one descent: the current face and barycentric point, the direction
    imposed on the next step (``forced``, when leaving a vertex), the points so far
    (``out_f``, ``out_b``) and the seed reached (-1 until then)."""

    def __init__(self, front: FrontBase, face: int, bary: np.ndarray) -> None:
        self.mesh = mesh = front.metric.mesh
        self.F, self.u = mesh.faces, front.distance
        self.vstart, self.vcorners = mesh.vertex_corners
        self.S, self.grad, self.lay = front.face_flows  # computed once per front, for many paths
        self.opposite = mesh.topology.opposite.reshape(-1)
        self.split = front.metric.split_table
        seeds = set(front.seeds.tolist())
        if front.labels is not None:  # the labelled seed only
            lab = int(front.labels[self.F[face]][np.argmax(bary)])
            seeds = {int(front.seeds[lab])} if lab >= 0 else seeds
        self.seeds = seeds
        self.face, self.bary = face, bary
        self.out_f, self.out_b = [face], [bary.copy()]
        self.forced: np.ndarray | None = None
        self.reached = -1

    def run(self, max_steps: int) -> None:
        for _ in range(max_steps):
            if not self.step():
                break

    def push(self, f: int, b: np.ndarray) -> None:
        self.out_f.append(f)
        self.out_b.append(b.copy())

    def seed_in(self, f: int) -> int:
        """The corner of face f that is a seed, or -1."""
        for k in range(3):
            if int(self.F[f, k]) in self.seeds:
                return k
        return -1

    def direction(self, g: int, b: np.ndarray) -> np.ndarray:
        return _direction(g, b, self.S, self.grad, self.lay)

    def step(self) -> bool:
        """One step of the descent; False once it ends (at a seed, or stuck)."""
        k = self.seed_in(self.face)
        if k >= 0:  # straight to the seed
            if self.bary[k] < 1 - 1e-12:
                self.push(self.face, np.eye(3)[k])
            self.reached = int(self.F[self.face, k])
            return False
        nz = np.flatnonzero(self.bary > 1e-12)
        if len(nz) == 1 and self.forced is None:
            moved = self.leave_vertex(int(self.F[self.face, nz[0]]))
            if moved is not None:
                return moved
        return self.move_in_face()

    def leave_vertex(self, v: int) -> bool | None:
        """At vertex v, choose the face to leave through. None: the face and the direction
        of this step are set (``forced``); True: moved to a corner (of a face holding a
        seed, or down the steepest edge); False: a local minimum that is not a seed."""
        star = [(int(c) // 3, int(c) % 3) for c in self.vcorners[self.vstart[v] : self.vstart[v + 1]]]
        hit = next(((g, j) for g, j in star if self.seed_in(g) >= 0), None)
        if hit is not None:
            self.face, self.bary = hit[0], np.eye(3)[hit[1]]
            return True
        best = self.flowing_exit(star)
        if best is None:
            best = _virtual_exit(v, star, *self.split, self.lay, self.u)
        if best is None:
            return self.down_steepest_edge(v, star)
        g, j, self.forced = best
        self.face, self.bary = g, np.eye(3)[j]
        return None

    def flowing_exit(self, star: list) -> tuple | None:
        """The face of the star whose flow at v points into it, the fastest descent of
        these: (face, corner, direction), or None."""
        u, F, lay = self.u, self.F, self.lay
        best, best_rate = None, 0.0
        for g, j in star:
            dr = self.direction(g, np.eye(3)[j])
            if not np.isfinite(dr).all():
                continue
            o1, o2 = (j + 1) % 3, (j + 2) % 3
            if dr[j] < 0 and dr[o1] >= -1e-12 * abs(dr[j]) and dr[o2] >= -1e-12 * abs(dr[j]):
                # rate: decrease of u per unit metric length along the direction
                w = dr @ lay[g]
                rate = -(dr @ u[F[g]]) / max(np.hypot(*w), 1e-300)
                if rate > best_rate:
                    best, best_rate = (g, j, np.clip(dr, [-np.inf] * 3, None)), rate
        return best

    def down_steepest_edge(self, v: int, star: list) -> bool:
        """Move from v to the far end of its steepest edge down; False if none goes down."""
        u, F, lay = self.u, self.F, self.lay
        cand = [(float((u[v] - u[F[g, o]]) / np.hypot(*(lay[g, o] - lay[g, j]))), g, o)
                for g, j in star for o in ((j + 1) % 3, (j + 2) % 3)]
        slope, g, o = max(cand)
        if not slope > 0:
            return False  # a local minimum that is not a seed
        self.face, self.bary = g, np.eye(3)[o]
        self.push(self.face, self.bary)
        return True

    def move_in_face(self) -> bool:
        """Go straight along the flow (or the forced direction) to the face's boundary,
        then across the edge met, or along it; False where the flow stops."""
        dr = self.forced if self.forced is not None else self.direction(self.face, self.bary)
        self.forced = None
        if not np.isfinite(dr).all() or not np.abs(dr).max() > 0:
            return False
        bary = self.bary
        tiny = (np.abs(dr) < 1e-9 * np.abs(dr).max()) & (bary <= 1e-12)
        if tiny.any():  # along an edge: rounding must not leave it through a zero coordinate
            dr = np.where(tiny, 0.0, dr)
            m = int(np.argmin(dr))
            dr[m] -= dr.sum()
        neg = dr < -1e-15 * np.abs(dr).max()
        if not neg.any():
            return False
        t = np.where(neg, -bary / np.where(neg, dr, -1.0), np.inf)
        i = int(np.argmin(t))
        nb = np.clip(bary + t[i] * dr, 0.0, None)
        nb[i] = 0.0
        nb /= nb.sum()
        if t[i] > 0:
            self.push(self.face, nb)
        self.bary = nb
        if (nb > 1e-12).sum() != 1:  # not arrived at a vertex: on an edge
            self.cross_edge(i, nb)
        return True

    def cross_edge(self, i: int, nb: np.ndarray) -> None:
        """At the point nb on the edge opposite corner i: into the next face if its flow
        leads away from the edge (or it holds a seed), else (a boundary edge, or a valley:
        both faces flow into the edge) along the edge to its lower end."""
        F, face = self.F, self.face
        c = self.opposite[3 * face + i]
        p, q = (i + 1) % 3, (i + 2) % 3
        if c >= 0:
            g, j = int(c) // 3, int(c) % 3
            gb = np.zeros(3)
            for kk in (p, q):
                gb[int(np.flatnonzero(F[g] == F[face, kk])[0])] = nb[kk]
            if self.seed_in(g) >= 0 or self.direction(g, gb)[j] > 0:
                self.face, self.bary = g, gb
                return
        end = p if self.u[F[face, p]] <= self.u[F[face, q]] else q
        self.bary = np.eye(3)[end]
        self.push(face, self.bary)


def _straighten(mesh: TriMesh, fa: np.ndarray, ba: np.ndarray, sweeps: int = 200) -> np.ndarray:
    """Slide the path's edge points along their edges until the path is taut in its strip.

    Point i (on edge pq of face fa[i]) joins segment i-1 -> i (in fa[i]) and i -> i+1 (in
    fa[i+1], across pq). With A = point i-1 and B = point i+1, the shortest A-X-B with X on
    pq is where the unfolded segment AB crosses pq: in along-edge coordinates s and
    distances h to the line, s* = s_A + (s_B - s_A) h_A / (h_A + h_B), clipped to the edge.
    """
    F, V = mesh.faces, mesh.vertices
    k = len(fa)
    ba = ba.copy()
    inner = np.arange(1, k - 1)
    on_edge = ((ba[inner] <= 1e-12).sum(axis=1) == 1) & (fa[inner + 1] != fa[inner])
    idx = inner[on_edge]
    if len(idx) == 0:
        return ba
    zero = np.argmin(ba[idx], axis=1)
    pi, qi = (zero + 1) % 3, (zero + 2) % 3
    P, Q = V[F[fa[idx], pi]], V[F[fa[idx], qi]]
    # the edge must be shared by the next face (the path crossed it there)
    nxt = F[fa[idx + 1]]
    shared = ((nxt == F[fa[idx], pi][:, None]).any(axis=1)) & ((nxt == F[fa[idx], qi][:, None]).any(axis=1))
    idx, pi, qi, P, Q = idx[shared], pi[shared], qi[shared], P[shared], Q[shared]
    if len(idx) == 0:
        return ba
    E = Q - P
    L = np.linalg.norm(E, axis=1)
    T = E / L[:, None]
    pts = np.einsum("kj,kjd->kd", ba, V[F[fa]])
    order = [np.array([j for j, i in enumerate(idx) if i % 2 == r], dtype=np.int64) for r in (0, 1)]
    for _ in range(sweeps):
        moved = 0.0
        for part in order:  # red-black Gauss-Seidel: neighbours of a part are fixed
            if len(part) == 0:
                continue
            i = idx[part]
            A, B = pts[i - 1] - P[part], pts[i + 1] - P[part]
            sa, sb = np.einsum("ij,ij->i", A, T[part]), np.einsum("ij,ij->i", B, T[part])
            ha = np.linalg.norm(A - sa[:, None] * T[part], axis=1)
            hb = np.linalg.norm(B - sb[:, None] * T[part], axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                s_new = np.where(ha + hb > 0, sa + (sb - sa) * ha / (ha + hb), 0.5 * (sa + sb))
            s_new = np.clip(s_new, 0.0, L[part])
            new = P[part] + s_new[:, None] * T[part]
            moved = max(moved, float(np.abs(new - pts[i]).max()))
            pts[i] = new
        if moved < 1e-13 * (1 + L.max()):
            break
    t = np.clip(np.einsum("ij,ij->i", pts[idx] - P, T) / L, 0.0, 1.0)
    ba[idx] = 0.0
    ba[idx, pi] = 1 - t
    ba[idx, qi] = t
    return ba


def _virtual_exit(v: int, star: list, lookup: np.ndarray, svert: np.ndarray, sgram: np.ndarray, lay: np.ndarray,
                  u: np.ndarray) -> tuple | None:
    """Leave vertex v along the virtual edge to the split vertex of one of its obtuse
    corners (straight across the obtuse face), when that vertex is lower."""
    best, best_val = None, u[v] + 1e-12 * (1 + abs(u[v]))
    for g, j in star:
        sp = lookup[3 * g + j]
        if sp < 0:
            continue
        d = int(svert[sp])
        val = u[d] + np.sqrt(sgram[sp, 0])
        if not (u[d] < u[v] and val <= best_val):
            continue
        A, B = lay[g, (j + 1) % 3] - lay[g, j], lay[g, (j + 2) % 3] - lay[g, j]
        G = np.array([[A @ A, A @ B], [A @ B, B @ B]])
        cd = np.linalg.solve(G, sgram[sp, 1:])  # x -> d in the basis (x -> a, x -> b)
        dr = np.zeros(3)
        dr[(j + 1) % 3], dr[(j + 2) % 3] = np.clip(cd, 0.0, None)
        dr[j] = -dr.sum()
        best, best_val = (g, j, dr), val
    return best

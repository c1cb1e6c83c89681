"""The boundary of a disk-topology mesh: its loop, and maps of it onto a circle or a square.

A fixed-boundary parameterization (Tutte, harmonic) pins the boundary loop onto a convex
curve and solves for the interior. :func:`disk_boundary` checks that a mesh is a
topological disk (one connected component, one boundary loop, Euler characteristic 1,
consistently oriented faces) and returns its boundary loop, oriented so that the mesh is on
its left (the loop runs counter-clockwise when the faces' normals point at the viewer):
mapped counter-clockwise onto a convex curve, the faces keep their orientation.
:func:`map_to_circle` and :func:`map_to_square` place the loop on the unit circle or the
unit square, spaced by 3-D edge length (``speed="chord"``) or evenly (``"uniform"``).
:func:`farthest_boundary_pair` picks the two boundary vertices farthest apart in 3-D (the
pins of a free-boundary map).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..mesh.trimesh import TriMesh

__all__ = ["boundary_parameter", "disk_boundary", "farthest_boundary_pair", "map_to_circle", "map_to_square"]

Speed = Literal["uniform", "chord"]


def disk_boundary(mesh: TriMesh) -> np.ndarray:
    """The boundary loop of a disk-topology mesh, checked, with the mesh on its left.

    Parameters
    ----------
    mesh : TriMesh
        A connected, consistently oriented mesh with one boundary loop and Euler
        characteristic 1 (a topological disk), every vertex in a face.

    Returns
    -------
    ndarray of int64
        The boundary vertices in order; consecutive entries (and the last and the first)
        are boundary edges, traversed in the direction of their face.

    Raises
    ------
    TypeError
        ``mesh`` is not a :class:`~geodesia.TriMesh`.
    ValueError
        The mesh is not a disk: the message says what it is (a closed surface, several
        boundary loops, a handle, several components, vertices in no face, faces not
        consistently oriented).

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> disk_boundary(square).tolist()
    [0, 1, 2, 3]
    >>> disk_boundary(TriMesh.icosphere(1))
    Traceback (most recent call last):
    ...
    ValueError: mesh: a closed surface (no boundary, Euler characteristic 2); cut it to a disk first
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    used = np.zeros(mesh.n_vertices, dtype=bool)
    used[mesh.faces.ravel()] = True
    if not used.all():
        unused = np.flatnonzero(~used)
        raise ValueError(
            f"mesh: {len(unused)} vertex(es) in no face, the first is vertex {int(unused[0])}; "
            "parameterize needs every vertex in a face (drop them first)"
        )
    n_comp, oriented, chi = _topology(mesh)
    if n_comp > 1:
        raise ValueError(f"mesh: {n_comp} connected components; parameterize needs one (a disk): split the mesh first")
    if not oriented:
        raise ValueError("mesh: the faces are not consistently oriented; parameterize needs an oriented disk (reorient the faces first)")
    loops = mesh.boundary_loops
    need = "parameterize needs a disk (one boundary loop, Euler characteristic 1)"
    if not loops:
        raise ValueError(f"mesh: a closed surface (no boundary, Euler characteristic {chi}); cut it to a disk first")
    if len(loops) > 1:
        raise ValueError(f"mesh: {len(loops)} boundary loops (Euler characteristic {chi}); {need}")
    if chi != 1:
        genus = (1 - chi) // 2
        raise ValueError(f"mesh: one boundary loop but Euler characteristic {chi} (genus {genus}); {need}: cut it to a disk first")
    return loops[0]


def _topology(mesh: TriMesh) -> tuple[int, bool, int]:
    """Connected components, consistent orientation and Euler characteristic, from the core's
    corner adjacency (``mesh.topology.opposite``: the corner across each corner's edge)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    f = mesh.faces
    m = len(f)
    opp = np.asarray(mesh.topology.opposite).reshape(-1).astype(np.int64)
    inner = np.flatnonzero(opp >= 0)
    across = opp[inner]
    graph = csr_matrix((np.ones(len(inner)), (inner // 3, across // 3)), shape=(m, m))
    n_comp = int(connected_components(graph, directed=False)[0])
    # the edge opposite corner k runs from corner k+1 to corner k+2; across, the other way
    flat = f.reshape(-1)

    def nxt(c: np.ndarray) -> np.ndarray:  # the next corner of the same face
        return 3 * (c // 3) + (c % 3 + 1) % 3

    oriented = bool(np.array_equal(flat[nxt(inner)], flat[nxt(nxt(across))]))
    n_edges = (3 * m + (len(opp) - len(inner))) // 2
    return n_comp, oriented, mesh.n_vertices - n_edges + m


def _as_loop(mesh: TriMesh, loop: object) -> np.ndarray:
    b = np.asarray(loop)
    if b.ndim != 1 or not np.issubdtype(b.dtype, np.integer):
        raise TypeError(f"loop: expected a 1-D array of vertex indices, got {b.dtype} with shape {b.shape}")
    if len(b) < 3:
        raise ValueError(f"loop: expected at least 3 vertices, got {len(b)}")
    if b.min() < 0 or b.max() >= mesh.n_vertices:
        raise ValueError(f"loop: vertex indices out of range [0, {mesh.n_vertices})")
    return b.astype(np.int64)


def boundary_parameter(mesh: TriMesh, loop: object, speed: Speed = "chord") -> np.ndarray:
    """Where each loop vertex sits along the loop, in [0, 1): ``t[0] = 0``.

    ``speed="chord"`` spaces the vertices by the 3-D length of the boundary edges (the
    fraction of the loop's length before each vertex), ``"uniform"`` evenly (``i / k``).

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> boundary_parameter(m, [0, 1, 2, 3]).tolist()
    [0.0, 0.3333333333333333, 0.5, 0.8333333333333334]
    >>> boundary_parameter(m, [0, 1, 2, 3], "uniform").tolist()
    [0.0, 0.25, 0.5, 0.75]
    """
    b = _as_loop(mesh, loop)
    if speed == "uniform":
        return np.arange(len(b)) / len(b)
    if speed != "chord":
        raise ValueError(f"speed: expected 'uniform' or 'chord', got {speed!r}")
    v = mesh.vertices[b]
    seg = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
    if not (seg > 0).all():
        raise ValueError("loop: two consecutive vertices coincide (a zero-length boundary edge)")
    return np.concatenate([[0.0], np.cumsum(seg)[:-1]]) / seg.sum()


def map_to_circle(mesh: TriMesh, loop: object, *, speed: Speed = "chord", radius: float = 1.0) -> np.ndarray:
    """Positions (k, 2) of the loop's vertices on a circle about the origin, counter-clockwise.

    Vertex ``loop[0]`` goes to ``(radius, 0)``; the angles follow :func:`boundary_parameter`.

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> map_to_circle(m, [0, 1, 2, 3]).round(12).tolist()
    [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [-0.0, -1.0]]
    """
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius: expected a positive number, got {radius}")
    angle = 2 * np.pi * boundary_parameter(mesh, loop, speed)
    return radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)


def map_to_square(mesh: TriMesh, loop: object, *, speed: Speed = "chord", side: float = 1.0) -> np.ndarray:
    """Positions (k, 2) of the loop's vertices on the square ``[0, side]^2``, counter-clockwise.

    Four loop vertices become the corners: ``loop[0]`` at the origin and the vertices
    nearest a quarter, a half and three quarters of the way along the loop (in the
    :func:`boundary_parameter` sense) at ``(side, 0)``, ``(side, side)``, ``(0, side)``;
    the vertices between two corners are spaced along that side as they are along the
    loop. A face with its three vertices on one side of the square is flat in the map (a
    triangle of the mesh with two boundary edges whose middle vertex is not a corner).

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> map_to_square(m, [0, 1, 2, 3]).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    """
    if not (np.isfinite(side) and side > 0):
        raise ValueError(f"side: expected a positive number, got {side}")
    t = boundary_parameter(mesh, loop, speed)
    k = len(t)
    if k < 4:
        raise ValueError(f"loop: a square needs at least 4 boundary vertices, got {k}")
    corners = [0]
    for q in (0.25, 0.5, 0.75):  # nearest vertex to each quarter, leaving room for the corners still to come
        lo, hi = corners[-1] + 1, k - (4 - len(corners))
        corners.append(int(np.clip(np.argmin(np.abs(t - q)), lo, hi)))
    corners.append(k)
    tt = np.append(t, 1.0)
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    uv = np.empty((k, 2))
    for s in range(4):
        a, b = corners[s], corners[s + 1]
        frac = (tt[a:b] - tt[a]) / (tt[b] - tt[a])
        uv[a:b] = square[s] + frac[:, None] * (square[s + 1] - square[s])
    return side * uv


def farthest_boundary_pair(mesh: TriMesh, loop: object) -> tuple[int, int]:
    """The two loop vertices farthest apart in 3-D (exact, in blocks of the pairwise distances).

    Returns the vertex indices ``(i, j)`` with ``i`` first along the loop.

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [3, 0, 0], [3, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> farthest_boundary_pair(m, [0, 1, 2, 3])
    (0, 2)
    """
    b = _as_loop(mesh, loop)
    v = mesh.vertices[b]
    best, pair = -1.0, (0, 1)
    block = max(1, 2**22 // len(b))
    for s in range(0, len(b), block):
        d = np.sum((v[s : s + block, None, :] - v[None, :, :]) ** 2, axis=2)
        i, j = np.unravel_index(int(np.argmax(d)), d.shape)
        if d[i, j] > best:
            best, pair = float(d[i, j]), (s + int(i), int(j))
    i, j = sorted(pair)
    return int(b[i]), int(b[j])

"""Flatten a surface onto the plane and texture it with a checkerboard (no napari, no Qt).

The model behind the *Flatten surface* widget. A mesh comes from a Surface layer's
``(vertices, faces[, values])`` (:func:`mesh_from_surface`, in world units: the layer's
``scale`` applied) or from a 3-D mask (:func:`mesh_from_mask`: marching cubes through
:meth:`geodesia.TriMesh.from_volume`, the largest connected region). Only a topological
disk can be flattened; :func:`flatten` keeps the largest connected piece, can open a
closed surface by removing a small geodesic cap (:func:`open_closed`), and otherwise
reports what the mesh is (``geodesia.surface.parameterization``'s message: a closed surface,
several boundary loops, a handle). The result, a :class:`Flattening`, holds the flat mesh
(``uv`` scaled to the surface's area, same faces), the texture coordinates and per-vertex
checkerboard colour, and the per-face distortion.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.ndimage as ndi
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from geodesia.mesh.trimesh import TriMesh
from geodesia.surface.parameterization import Parameterization, parameterize
from geodesia.surface.texture import checker_pattern

__all__ = [
    "BOUNDARIES",
    "METHODS",
    "Flattening",
    "align_uv",
    "checker_texture",
    "describe",
    "flatten",
    "largest_piece",
    "mesh_from_mask",
    "mesh_from_surface",
    "open_closed",
]

#: The methods of :func:`geodesia.surface.parameterization.parameterize`, each with the
#: boundaries it takes (the first is its default).
BOUNDARIES: dict[str, tuple[str, ...]] = {
    "conformal": ("free", "circle", "square"),
    "lscm": ("free",),
    "spectral": ("free",),
    "harmonic": ("circle", "square"),
    "tutte": ("circle", "square"),
}
METHODS: tuple[str, ...] = tuple(BOUNDARIES)

Progress = Callable[[float], None]


def _quiet(_: float) -> None:
    return None


def mesh_from_surface(vertices: object, faces: object, *, scale: object = None) -> TriMesh:
    """A TriMesh from a Surface layer's data, in world units (``vertices * scale``).

    Parameters
    ----------
    vertices : array_like, shape (n, 3) or (n, 2)
        The layer's vertices (data coordinates); 2-D vertices ``(row, column)`` get a
        zero first coordinate (napari's broadcasting: ``(0, row, column)``).
    faces : array_like of int, shape (m, 3)
    scale : sequence of floats, optional
        The layer's scale (one per vertex coordinate); anisotropic scales change the
        geometry, so the mesh is flattened as it is seen.

    Raises
    ------
    ValueError
        Bad shapes, or a mesh that is not manifold (TriMesh's message). Degenerate and
        duplicate faces are dropped.

    Examples
    --------
    >>> m = mesh_from_surface([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], scale=(2.0, 1.0))
    >>> m.vertices.tolist()
    [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]
    """
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise ValueError(f"vertices: expected shape (n, 3) or (n, 2), got {v.shape}")
    if scale is not None:
        s = np.asarray(scale, dtype=np.float64).reshape(-1)
        if len(s) != v.shape[1] or not (np.isfinite(s).all() and (s > 0).all()):
            raise ValueError(f"scale: expected {v.shape[1]} positive numbers, got {s.tolist()}")
        v = v * s
    if v.shape[1] == 2:
        v = np.column_stack([np.zeros(len(v)), v])
    return TriMesh(v, faces, repair=True)


def mesh_from_mask(mask: object, *, spacing: object = None, label: int = 0, smooth: float = 0.0) -> TriMesh:
    """The boundary surface of the largest connected region of a 3-D mask.

    Parameters
    ----------
    mask : array_like, 3-D
        Labels (non-zero: inside, or ``== label`` when ``label`` is not 0) or a boolean mask.
    spacing : float or sequence of 3 floats, optional
        Voxel size; the vertices are in these units, numpy axis order, voxel ``i`` at
        ``i * spacing`` (the layer's data-to-world scale without its translate).
    label : int
        Which label is inside (0: every non-zero voxel).
    smooth : float
        Gaussian blur of the region's indicator, in voxels, before the surface is taken at
        level 0.5: a smooth surface instead of the voxels' staircase (0: none; the blur
        can erase parts thinner than about ``2 * smooth`` voxels).

    Returns
    -------
    TriMesh
        A closed surface (the mask is padded, so a region touching the border is closed
        too), faces oriented outwards; the largest component when the region has cavities.

    Raises
    ------
    ValueError
        Not 3-D, or no voxel inside.

    Examples
    --------
    >>> import numpy as np
    >>> box = np.zeros((6, 6, 6), bool)
    >>> box[1:4, 1:4, 1:4] = box[5, 5, 5] = True  # a cube and a lone voxel
    >>> m = mesh_from_mask(box)
    >>> m.is_closed, m.euler_characteristic, round(float(m.vertices[:, 0].max()), 1)
    (True, 2, 3.5)
    """
    data = np.asarray(mask)
    if data.ndim != 3:
        raise ValueError(f"mask: expected a 3-D volume, got {data.ndim} dimension(s); a 2-D mask is already flat")
    inside = data == label if label else data != 0
    regions, n = ndi.label(inside)
    if n == 0:
        raise ValueError("mask: no voxel inside" + (f" (label {label})" if label else " (every voxel is 0)"))
    sizes = np.bincount(regions.ravel())[1:]
    if not (isinstance(smooth, float | int) and 0 <= smooth <= 100):
        raise ValueError(f"smooth: expected a blur in voxels in [0, 100], got {smooth!r}")
    keep = np.pad(regions == 1 + int(np.argmax(sizes)), 1).astype(np.float32)
    if smooth > 0:
        keep = ndi.gaussian_filter(keep, float(smooth), mode="constant")
        if keep.max() <= 0.5:
            raise ValueError(f"smooth: a blur of {smooth} voxels erases the region (too thin); use a smaller one")
    mesh = TriMesh.from_volume(keep, 0.5, spacing=spacing)
    sp = np.broadcast_to(np.asarray(1.0 if spacing is None else spacing, dtype=np.float64), (3,))
    mesh = TriMesh(mesh.vertices - sp, mesh.faces)  # undo the padding's one-voxel shift
    return largest_piece(mesh)[0]


def largest_piece(mesh: TriMesh) -> tuple[TriMesh, np.ndarray]:
    """The connected component of largest area, and its vertices' indices in ``mesh``.

    Vertices in no face are dropped.

    Examples
    --------
    >>> import numpy as np
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [7, 0, 0], [5, 2, 0]]
    >>> piece, index = largest_piece(TriMesh(v, [[0, 1, 2], [3, 4, 5]]))
    >>> index.tolist(), piece.faces.tolist()
    ([3, 4, 5], [[0, 1, 2]])
    """
    comp = mesh.components[mesh.faces[:, 0]]
    area = np.bincount(comp, weights=mesh.face_areas)
    return _face_subset(mesh, comp == int(np.argmax(area)))


def _face_subset(mesh: TriMesh, keep: np.ndarray) -> tuple[TriMesh, np.ndarray]:
    used, faces = np.unique(mesh.faces[keep], return_inverse=True)
    return TriMesh(mesh.vertices[used], faces.reshape(-1, 3)), used


def describe(mesh: TriMesh) -> str:
    """What a mesh is, topologically: closed or with boundary loops, its Euler characteristic.

    Examples
    --------
    >>> describe(TriMesh.icosphere(1))
    'closed surface, 42 vertices, 80 faces, 0 boundary loops, Euler characteristic 2 (genus 0)'
    """
    loops, chi = mesh.boundary_loops, mesh.euler_characteristic
    kind = "closed surface" if not loops else ("disk" if len(loops) == 1 and chi == 1 else "open surface")
    genus = (2 - chi - len(loops)) // 2
    return (
        f"{kind}, {mesh.n_vertices} vertices, {mesh.n_faces} faces, {len(loops)} boundary loop{'s' * (len(loops) != 1)}, "
        f"Euler characteristic {chi} (genus {genus})"
    )


def open_closed(mesh: TriMesh, fraction: float = 0.02, *, at: int | None = None) -> tuple[TriMesh, np.ndarray]:
    """A closed surface opened by removing a geodesic cap: a disk when the surface is a sphere.

    The cap is the faces nearest (along the edges) to vertex ``at``, about ``fraction``
    of the surface's area, widened by the faces around any vertex where its rim would
    pinch the rest (two fans of faces meeting at one vertex). Its complement is then a topological disk on a genus-0
    surface; a surface with handles stays one (with one boundary loop) and is refused
    later by :func:`flatten` with its genus.

    Parameters
    ----------
    mesh : TriMesh
        A closed mesh.
    fraction : float
        The cap's share of the area, in (0, 0.5].
    at : int, optional
        The cap's centre; default: the vertex of largest first coordinate (the top of a
        volume along its first axis).

    Returns
    -------
    (TriMesh, ndarray)
        The opened mesh (its largest piece) and its vertices' indices in ``mesh``.

    Examples
    --------
    >>> disk, index = open_closed(TriMesh.icosphere(2), 0.05)
    >>> describe(disk)
    'disk, 159 vertices, 303 faces, 1 boundary loop, Euler characteristic 1 (genus 0)'
    """
    if not (isinstance(fraction, float | int) and 0 < fraction <= 0.5):
        raise ValueError(f"fraction: expected a number in (0, 0.5], got {fraction!r}")
    if not mesh.is_closed:
        raise ValueError(f"mesh: already open ({describe(mesh)}); only a closed surface needs a cap removed")
    start = int(np.argmax(mesh.vertices[:, 0])) if at is None else int(at)
    if not 0 <= start < mesh.n_vertices:
        raise ValueError(f"at: vertex {start} is not in [0, {mesh.n_vertices})")
    e = mesh.edges
    graph = coo_matrix((mesh.edge_lengths, (e[:, 0], e[:, 1])), shape=(mesh.n_vertices,) * 2).tocsr()
    near = dijkstra(graph, directed=False, indices=start)[mesh.faces].max(axis=1)
    order = np.argsort(near, kind="stable")
    cut = np.searchsorted(np.cumsum(mesh.face_areas[order]), fraction * mesh.face_areas.sum()) + 1
    keep = np.ones(mesh.n_faces, dtype=bool)
    keep[order[:cut]] = False
    for _ in range(mesh.n_faces):  # widen the cap where its rim pinches a vertex
        pinched = _pinched(mesh.faces[keep], mesh.n_vertices)
        if not pinched.any():
            break
        keep &= ~pinched[mesh.faces].any(axis=1)
    piece, used = _face_subset(mesh, keep)
    best, index = largest_piece(piece)
    return best, used[index]


def _pinched(faces: np.ndarray, n: int) -> np.ndarray:
    """Vertices where faces meet in several fans: more than two boundary edges."""
    e = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    edges, count = np.unique(e, axis=0, return_counts=True)
    rim = edges[count == 1].ravel()
    return np.bincount(rim, minlength=n) > 2


def checker_texture(squares: int, pixels: int = 16) -> np.ndarray:
    """An RGB checkerboard image, ``squares`` by ``squares`` squares of ``pixels`` pixels.

    Examples
    --------
    >>> t = checker_texture(2, pixels=1)
    >>> t.shape, (t[0, 0] == t[1, 1]).all(), (t[0, 0] == t[0, 1]).all()
    ((2, 2, 3), np.True_, np.False_)
    """
    if isinstance(squares, bool) or not isinstance(squares, int | np.integer) or squares < 1:
        raise ValueError(f"squares: expected a positive integer, got {squares!r}")
    side = int(squares) * int(pixels)
    centres = (np.arange(side) + 0.5) / side
    uu, vv = np.meshgrid(centres, centres)
    k = checker_pattern(np.stack([uu, vv], axis=-1), int(squares))
    palette = np.array([[240, 240, 232], [200, 60, 40]], dtype=np.uint8)
    return palette[k]


@dataclass(frozen=True, eq=False)
class Flattening:
    """A surface mapped onto the plane, ready to show.

    Attributes
    ----------
    mesh : TriMesh
        The piece that was flattened (world units): the largest component, opened when
        it was closed and ``open_fraction`` was given.
    vertex_index : ndarray of int64
        Index of each of ``mesh``'s vertices in the input mesh.
    uv : ndarray, shape (n, 2)
        The map, scaled so that the flat area equals the surface's and centred at 0:
        in the surface's units.
    texcoords : ndarray, shape (n, 2)
        ``uv`` moved and scaled uniformly into the unit square (squares stay square).
    checker : ndarray of int64, shape (n,)
        The checkerboard colour (0 or 1) of each vertex: ``(floor(k s) + floor(k t)) mod 2``
        for the texture coordinates ``(s, t)`` and ``k = squares``.
    squares : int
        Checkerboard squares across the longer side of the map.
    conformal : ndarray, shape (m,)
        Per-face ``sigma1 / sigma2`` (1: angles kept).
    area : ndarray, shape (m,)
        Per-face relative area ``sigma1 sigma2`` (1: the face keeps its share of the area).
    parameterization : Parameterization
        The library's result (method, boundary, distortion report).
    opened : bool
        Whether a cap was removed from a closed surface.
    """

    mesh: TriMesh
    vertex_index: np.ndarray
    uv: np.ndarray
    texcoords: np.ndarray
    checker: np.ndarray
    squares: int
    conformal: np.ndarray
    area: np.ndarray
    parameterization: Parameterization
    opened: bool

    def __repr__(self) -> str:
        p = self.parameterization
        return (
            f"Flattening(method={p.method!r}, boundary={p.boundary!r}, n_vertices={len(self.uv)}, "
            f"flipped={p.distortion.n_flipped}, mean_conformal={p.distortion.mean_conformal:.4g}, opened={self.opened})"
        )

    def flat_vertices(self) -> np.ndarray:
        """The flat mesh's vertices, shape (n, 3): ``(0, -v, u)`` in napari's axis order.

        The map lies in the plane of the last two axes (rows, columns), ``u`` to the right
        and ``v`` up on the screen, so that it is seen as it is, not mirrored.
        """
        return np.column_stack([np.zeros(len(self.uv)), -self.uv[:, 1], self.uv[:, 0]])

    def vertex_conformal(self) -> np.ndarray:
        """Per-vertex ``sigma1 / sigma2``: the area-weighted mean over its faces."""
        f, w = self.mesh.faces, self.mesh.face_areas
        n = self.mesh.n_vertices
        total = np.bincount(f.ravel(), weights=np.repeat(w * self.conformal, 3), minlength=n)
        return total / np.bincount(f.ravel(), weights=np.repeat(w, 3), minlength=n)

    def summary(self, units: str = "") -> str:
        """A status line: method, flips, area-weighted ``sigma1/sigma2`` and area distortion, units."""
        p, d = self.parameterization, self.parameterization.distortion
        unit = f" {units}" if units else " (layer units)"
        extent = self.uv.max(axis=0) - self.uv.min(axis=0)
        return (
            f"{p.method} ({p.boundary} boundary{', opened' if self.opened else ''}): {d.n_flipped} flipped of "
            f"{len(self.conformal)} faces; area-weighted sigma1/sigma2 {d.mean_conformal:.3f}, area distortion "
            f"{d.mean_area:.3f}; flat map {extent[0]:.3g} x {extent[1]:.3g}{unit}, same area as the surface"
        )


def _fit_area(mesh: TriMesh, uv: np.ndarray) -> np.ndarray:
    a, b, c = uv[mesh.faces[:, 0]], uv[mesh.faces[:, 1]], uv[mesh.faces[:, 2]]
    flat = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum()
    out = uv * np.sqrt(mesh.face_areas.sum() / flat)
    return out - 0.5 * (out.max(axis=0) + out.min(axis=0))


def align_uv(uv: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``uv`` turned about its centroid by the rotation (no mirror) that best matches ``target``.

    The orthogonal Procrustes problem restricted to rotations: ``argmin_R |(uv - c) R - (target - c')|``.

    Examples
    --------
    >>> square = np.array([[-1.0, -1], [1, -1], [1, 1], [-1, 1]])
    >>> align_uv(square @ [[0.0, 1], [-1, 0]], square).round(12).tolist()  # a quarter turn undone
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
    """
    uv, target = np.asarray(uv, dtype=np.float64), np.asarray(target, dtype=np.float64)
    if target.shape != uv.shape:
        raise ValueError(f"target: expected shape {uv.shape}, got {target.shape}")
    c, t = uv.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((uv - c).T @ (target - t))
    r = u @ np.diag([1.0, np.linalg.det(u @ vt)]) @ vt
    return (uv - c) @ r + c


def flatten(
    mesh: TriMesh,
    method: str = "conformal",
    boundary: str | None = None,
    *,
    squares: int = 16,
    open_fraction: float | None = None,
    facing: object = None,
    progress: Progress | None = None,
) -> Flattening:
    """Flatten the largest piece of ``mesh`` and texture it with a checkerboard.

    Parameters
    ----------
    mesh : TriMesh
        Any manifold mesh; its connected component of largest area is flattened.
    method, boundary : str
        As :func:`geodesia.surface.parameterization.parameterize` (see :data:`BOUNDARIES`);
        ``boundary=None``: the method's default.
    squares : int
        Checkerboard squares across the longer side of the map.
    open_fraction : float, optional
        When the piece is closed, remove a cap of this share of its area first
        (:func:`open_closed`); None: refuse closed surfaces.
    facing : array_like, shape (2, 3), optional
        The screen's right and up directions in the mesh's coordinates: the map is
        turned (:func:`align_uv`) to match the surface seen this way, ``u`` to the right
        and ``v`` up, so that the map and the squares read like the view. None: as the
        parameterization places it.
    progress : callable, optional
        Called with the fraction done between the steps (it may raise to cancel).

    Raises
    ------
    ValueError
        The piece is not a disk: the message starts with ``mesh:``, says what the
        piece is (:func:`describe`) and what to do; bad method, boundary or squares.

    Examples
    --------
    >>> import numpy as np
    >>> sphere = TriMesh.icosphere(3)
    >>> keep = (sphere.vertices[sphere.faces][:, :, 2] > 0).all(axis=1)
    >>> cap = largest_piece(TriMesh(sphere.vertices, sphere.faces[keep]))[0]
    >>> flat = flatten(cap, "lscm", squares=8)
    >>> flat.parameterization.distortion.n_flipped, flat.checker.shape == (cap.n_vertices,)
    (0, True)
    >>> round(float(np.ptp(flat.texcoords, axis=0).max()), 12)
    1.0
    >>> flatten(sphere)
    Traceback (most recent call last):
    ...
    ValueError: mesh: a closed surface (closed surface, 642 vertices, 1280 faces, 0 boundary loops, Euler characteristic 2 (genus 0)) cannot be flattened; cut it to a disk first (or open it: remove a cap)
    """
    report = progress or _quiet
    if isinstance(squares, bool) or not isinstance(squares, int | np.integer) or squares < 1:
        raise ValueError(f"squares: expected a positive integer, got {squares!r}")
    if method not in BOUNDARIES:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if boundary is not None and boundary not in BOUNDARIES[method]:
        raise ValueError(f"boundary: {method} takes {' or '.join(BOUNDARIES[method])}, not {boundary!r}")
    piece, index = largest_piece(mesh)
    opened = False
    if piece.is_closed:
        if open_fraction is None:
            raise ValueError(
                f"mesh: a closed surface ({describe(piece)}) cannot be flattened; cut it to a disk first (or open it: remove a cap)"
            )
        piece, inner = open_closed(piece, open_fraction)
        index, opened = index[inner], True
    report(0.1)
    try:
        p = parameterize(piece, method, boundary=boundary)  # type: ignore[arg-type]
    except ValueError as exc:
        raise ValueError(f"{exc} [{describe(piece)}]") from None
    report(0.9)
    uv = _fit_area(piece, np.asarray(p.uv))
    if facing is not None:
        axes = np.asarray(facing, dtype=np.float64)
        if axes.shape != (2, 3):
            raise ValueError(f"facing: expected the screen's right and up directions, shape (2, 3), got {axes.shape}")
        uv = align_uv(uv, piece.vertices @ axes.T)
    tex = (uv - uv.min(axis=0)) / float(np.ptp(uv, axis=0).max())
    d = p.distortion
    checker = checker_pattern(np.minimum(tex, np.nextafter(1.0, 0.0)), int(squares))  # the far edge: inside the last square
    return Flattening(piece, index, uv, tex, checker, int(squares), d.conformal, d.area, p, opened)

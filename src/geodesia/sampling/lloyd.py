"""Relaxing geodesic samples: Lloyd's method and the minimax centres of Voronoi cells."""

from __future__ import annotations

import numpy as np

from ..eikonal import march
from ..mesh.metric import MeshMetric
from .sampling import Sampling

__all__ = ["geodesic_lloyd"]

MAX_ITERATIONS = 10**6
"""The most relaxation iterations accepted (each is a march of the whole domain)."""


def iteration_count(name: str, value: object) -> int:
    """``value`` as a count of iterations in ``[0, MAX_ITERATIONS]``, or a ``ValueError``
    naming the argument ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not 0 <= value <= MAX_ITERATIONS:
        raise ValueError(f"{name}: expected an integer in [0, {MAX_ITERATIONS:,}], got {value!r}")
    return int(value)


def geodesic_lloyd(
    sampling: Sampling, iterations: int = 5, *, centre: str = "centroid", **march_kwargs: object
) -> Sampling:
    """Relax samples towards the centres of their geodesic Voronoi cells.

    Each iteration moves every sample to the point of its cell nearest to the cell's
    centre and recomputes the cells with one multi-seed march. ``centre="centroid"`` is
    Lloyd's method (the area-weighted centroid on meshes, the mean position on grids): it
    evens out the cells. ``centre="minimax"`` takes the centre of the smallest ball around
    the cell's points (Badoiu and Clarkson's iteration), which targets the covering radius
    itself; as the covering radius does not decrease at every iteration, the best
    configuration met is returned. Farthest-point samples are well spread but irregular:
    on the sphere their covering radius is 1.25-1.35 times Fejes Toth's lower bound of the
    optimum, and 10 minimax iterations bring it to 1.1-1.2 (``benchmarks/RESULTS_mesh.md``).

    Parameters
    ----------
    sampling : Sampling
    iterations : int
        At most ``MAX_ITERATIONS`` (10**6); the relaxation stops early once no sample
        moves (a fixed point: further iterations would change nothing).
    centre : {"centroid", "minimax"}
    **march_kwargs
        Grids: the arguments the sampling's marches used (``spacing``, ``mask``...).

    Examples
    --------
    >>> import geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> s = geodesia.farthest_point_sampling(sphere, 50)
    >>> bool(geodesia.geodesic_lloyd(s, 5, centre="minimax").covering_radius < s.covering_radius)
    True
    """
    iterations = iteration_count("iterations", iterations)
    if not isinstance(sampling, Sampling):
        raise TypeError(f"sampling: expected a Sampling, got {type(sampling).__name__}")
    if centre not in ("centroid", "minimax"):
        raise ValueError(f"centre: expected 'centroid' or 'minimax', got {centre!r}")
    domain, points, labels = sampling.domain, sampling.points.copy(), sampling.labels
    mesh_case = isinstance(domain, MeshMetric)
    weight, coords = _weights_and_coords(domain, labels, march_kwargs)
    n = len(points)
    front = None
    best = (sampling.covering_radius, sampling)
    for _ in range(iterations):
        lab = labels.reshape(-1)
        idx = np.flatnonzero(lab >= 0)
        li = lab[idx]
        if centre == "centroid":
            c = _centroids(li, weight[idx], coords[idx], n)
        else:
            seed_flat = points if mesh_case else np.ravel_multi_index(tuple(points.T), labels.shape)
            c = _minimax_centres(li, coords[idx], coords[seed_flat].astype(float))
        moved, front = _move_and_march(domain, points, labels.shape, idx, li, c, coords, march_kwargs)
        still = np.array_equal(moved, points) and np.array_equal(front.labels, labels)
        points = moved
        labels = front.labels
        radius = _covering_radius(front)
        if centre == "minimax" and radius < best[0]:
            best = (radius, (points, front))
        if still:  # a fixed point: the next iterations would repeat this one
            break
    if front is None:
        return sampling
    if centre == "minimax":  # the best configuration met (the covering radius is not monotone)
        if best[1] is sampling:
            return sampling
        points, front = best[1]
    radii = np.append(sampling.radii[:-1], _covering_radius(front))
    return Sampling(points, np.asarray(front.distance), front.labels, radii, domain)


def _weights_and_coords(domain: object, labels: np.ndarray, march_kwargs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Per point of the domain (flat order): its weight in a centroid (meshes: a third of
    the areas of the faces around a vertex; grids: 1) and its coordinates (meshes: the
    vertices; grids: the index times the spacing)."""
    if isinstance(domain, MeshMetric):
        mesh = domain.mesh
        weight = np.zeros(mesh.n_vertices)
        for k in range(3):
            np.add.at(weight, mesh.faces[:, k], mesh.face_areas / 3)
        return weight, mesh.vertices
    spacing = march_kwargs.get("spacing", getattr(domain, "spacing", None))
    scale = np.ones(labels.ndim) if spacing is None else np.broadcast_to(np.asarray(spacing, float), (labels.ndim,))
    coords = np.indices(labels.shape).reshape(labels.ndim, -1).T * scale
    return np.ones(len(coords)), coords


def _centroids(li: np.ndarray, w: np.ndarray, pts: np.ndarray, n: int) -> np.ndarray:
    """Weighted mean of each cell's points (``li``: the cell of each point) (n, d)."""
    total = np.bincount(li, weights=w, minlength=n)
    c = np.stack([np.bincount(li, weights=w * pts[:, d], minlength=n) for d in range(pts.shape[1])], 1)
    c /= np.maximum(total, 1e-300)[:, None]
    return c


def _minimax_centres(li: np.ndarray, pts: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Centre of the smallest ball around each cell's points, by Badoiu and Clarkson's
    iteration from the current samples ``c`` (n, d), updated in place."""
    order = np.argsort(li, kind="stable")
    ls, ps = li[order], pts[order]
    starts = np.flatnonzero(np.r_[True, ls[1:] != ls[:-1]])
    owner = ls[starts]
    pos = np.arange(len(ls))
    for t in range(1, 41):  # step towards the farthest point of the cell
        gap = np.linalg.norm(ps - c[ls], axis=1)
        top = np.repeat(np.maximum.reduceat(gap, starts), np.diff(np.r_[starts, len(ls)]))
        far = np.minimum.reduceat(np.where(gap == top, pos, len(ls)), starts)
        c[owner] += (ps[far] - c[owner]) / (t + 1)
    return c


def _move_and_march(domain: object, points: np.ndarray, shape: tuple, idx: np.ndarray, li: np.ndarray,
                    c: np.ndarray, coords: np.ndarray, march_kwargs: dict) -> tuple[np.ndarray, object]:
    """Move each sample to the point of its cell nearest to the cell's centre (``idx``:
    the flat indices of the labelled points, ``li`` their cells) and march from them."""
    gap = np.linalg.norm(coords[idx] - c[li], axis=1)
    first = _first_per_label(li, gap)
    moved = points.copy()
    cells = li[first]
    if isinstance(domain, MeshMetric):
        moved[cells] = idx[first]
        return moved, march(domain, moved, labels=True)
    moved[cells] = np.array(np.unravel_index(idx[first], shape)).T
    return moved, march(domain, moved.astype(float), labels=True, **march_kwargs)


def _covering_radius(front: object) -> float:
    return float(np.max(np.where(np.isfinite(front.distance), front.distance, -1.0)))


def _first_per_label(labels: np.ndarray, key: np.ndarray) -> np.ndarray:
    """Position of the smallest key of each label present."""
    order = np.lexsort((key, labels))
    return order[np.r_[True, labels[order][1:] != labels[order][:-1]]]

"""Relaxing geodesic samples: Lloyd's method and the minimax centres of Voronoi cells."""

from __future__ import annotations

import numpy as np

from ..eikonal import march
from ..mesh.metric import MeshMetric
from .sampling import Sampling

__all__ = ["geodesic_lloyd"]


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
    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 0:
        raise ValueError(f"iterations: expected an integer >= 0, got {iterations!r}")
    if not isinstance(sampling, Sampling):
        raise TypeError(f"sampling: expected a Sampling, got {type(sampling).__name__}")
    if centre not in ("centroid", "minimax"):
        raise ValueError(f"centre: expected 'centroid' or 'minimax', got {centre!r}")
    domain, points, labels = sampling.domain, sampling.points.copy(), sampling.labels
    mesh_case = isinstance(domain, MeshMetric)
    if mesh_case:
        mesh = domain.mesh
        weight = np.zeros(mesh.n_vertices)
        for k in range(3):
            np.add.at(weight, mesh.faces[:, k], mesh.face_areas / 3)
        coords = mesh.vertices
    else:
        spacing = march_kwargs.get("spacing", getattr(domain, "spacing", None))
        scale = np.ones(labels.ndim) if spacing is None else np.broadcast_to(np.asarray(spacing, float), (labels.ndim,))
        coords = np.indices(labels.shape).reshape(labels.ndim, -1).T * scale
        weight = np.ones(len(coords))
    n = len(points)
    front = None
    best = (sampling.covering_radius, sampling)
    for _ in range(int(iterations)):
        lab = labels.reshape(-1)
        idx = np.flatnonzero(lab >= 0)
        li = lab[idx]
        if centre == "centroid":
            w = weight[idx]
            total = np.bincount(li, weights=w, minlength=n)
            c = np.stack([np.bincount(li, weights=w * coords[idx, d], minlength=n) for d in range(coords.shape[1])], 1)
            c /= np.maximum(total, 1e-300)[:, None]
        else:
            seed_flat = points if mesh_case else np.ravel_multi_index(tuple(points.T), labels.shape)
            c = coords[seed_flat].astype(float)
            order = np.argsort(li, kind="stable")
            ls, ps = li[order], coords[idx[order]]
            starts = np.flatnonzero(np.r_[True, ls[1:] != ls[:-1]])
            owner = ls[starts]
            pos = np.arange(len(ls))
            for t in range(1, 41):  # Badoiu-Clarkson: step towards the farthest point of the cell
                gap = np.linalg.norm(ps - c[ls], axis=1)
                top = np.repeat(np.maximum.reduceat(gap, starts), np.diff(np.r_[starts, len(ls)]))
                far = np.minimum.reduceat(np.where(gap == top, pos, len(ls)), starts)
                c[owner] += (ps[far] - c[owner]) / (t + 1)
        gap = np.linalg.norm(coords[idx] - c[li], axis=1)
        first = _first_per_label(li, gap)
        moved = points.copy()
        cells = li[first]
        if mesh_case:
            moved[cells] = idx[first]
            front = march(domain, moved, labels=True)
        else:
            moved[cells] = np.array(np.unravel_index(idx[first], labels.shape)).T
            front = march(domain, moved.astype(float), labels=True, **march_kwargs)
        points, labels = moved, front.labels
        radius = float(np.max(np.where(np.isfinite(front.distance), front.distance, -1.0)))
        if centre == "minimax" and radius < best[0]:
            best = (radius, (points, front))
    if front is None:
        return sampling
    if centre == "minimax":  # the best configuration met (the covering radius is not monotone)
        if best[1] is sampling:
            return sampling
        points, front = best[1]
    radius = float(np.max(np.where(np.isfinite(front.distance), front.distance, -1.0)))
    radii = np.append(sampling.radii[:-1], radius)
    return Sampling(points, np.asarray(front.distance), front.labels, radii, domain)


def _first_per_label(labels: np.ndarray, key: np.ndarray) -> np.ndarray:
    """Position of the smallest key of each label present."""
    order = np.lexsort((key, labels))
    return order[np.r_[True, labels[order][1:] != labels[order][:-1]]]

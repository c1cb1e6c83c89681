"""The same geodesic statistics on triangle meshes (bending-invariant 3-D retrieval).

Distances come from mesh fast marching (:func:`geodesia.march` on a :class:`TriMesh`, one
march per source on all cores) from farthest-point samples; they are divided by
``sqrt(surface area)``. Per-vertex statistics (eccentricity, mean, median) are summarised
by area-weighted histograms and quantile vectors, compared like the 2-D ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_int
from ..embedding.distances import distances_from
from ..mesh.trimesh import TriMesh
from ..sampling.fps import farthest_point_sampling
from .compare import chi_square, wasserstein_1d
from .descriptors import QUANTILE_LEVELS

__all__ = ["MESH_HISTOGRAM_RANGES", "MeshDescriptor", "describe_mesh", "mesh_descriptor_distance"]

#: 32 bins over each range, in units of sqrt(surface area).
MESH_HISTOGRAM_RANGES = {"eccentricity": (0.0, 3.0), "mean": (0.0, 2.0), "median": (0.0, 2.0)}


@dataclass(frozen=True, repr=False)
class MeshDescriptor:
    """Area-weighted ``histograms`` and ``quantiles`` (at :data:`QUANTILE_LEVELS`) of the
    per-vertex statistics, and the ``sources`` used (vertex indices)."""

    histograms: dict[str, np.ndarray]
    quantiles: dict[str, np.ndarray]
    sources: np.ndarray

    def __repr__(self) -> str:
        q = self.quantiles["eccentricity"]
        return f"MeshDescriptor(sources={len(self.sources)}, eccentricity={q[0]:.3g}..{q[-1]:.3g})"


def _weighted_quantiles(v: np.ndarray, w: np.ndarray, levels: np.ndarray) -> np.ndarray:
    order = np.argsort(v)
    cw = np.cumsum(w[order])
    return np.interp(levels * cw[-1], cw - 0.5 * w[order], v[order])


def describe_mesh(mesh: TriMesh, n_sources: int = 64, *, workers: int | None = None) -> MeshDescriptor:
    """Geodesic statistics of a closed or open connected mesh.

    Parameters
    ----------
    mesh : TriMesh
    n_sources : int
        Farthest-point samples (at most the vertex count); each vertex's statistics are
        over its distances to them.
    workers : int, optional
        Marches at once (default all cores).

    Returns
    -------
    MeshDescriptor

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> d = describe_mesh(TriMesh.icosphere(2), 16)
    >>> q = d.quantiles["eccentricity"]      # a sphere looks the same from every point
    >>> bool(np.ptp(q) < 0.25 * q.mean()), bool(q.max() < np.pi / np.sqrt(4 * np.pi))
    (True, True)
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a TriMesh, got {type(mesh).__name__}")
    n_sources = as_int("n_sources", n_sources, low=2, high=mesh.n_vertices)
    src = np.asarray(farthest_point_sampling(mesh, n_sources).points, dtype=np.int64)
    d = distances_from(mesh, src, workers=workers)
    if not np.isfinite(d).all():
        raise ValueError("mesh: not connected (some vertices are unreachable from the samples)")
    fa = mesh.face_areas
    w = np.zeros(mesh.n_vertices)
    np.add.at(w, mesh.faces.ravel(), np.repeat(fa / 3.0, 3))
    d = d / np.sqrt(fa.sum())
    stats = {"eccentricity": d.max(axis=0), "mean": d.mean(axis=0), "median": np.median(d, axis=0)}
    hists, quants = {}, {}
    for name, v in stats.items():
        lo, hi = MESH_HISTOGRAM_RANGES[name]
        h = np.histogram(np.clip(v, lo, hi), bins=32, range=(lo, hi), weights=w)[0]
        hists[name] = h / h.sum()
        quants[name] = _weighted_quantiles(v, w, QUANTILE_LEVELS)
    return MeshDescriptor(hists, quants, src)


def mesh_descriptor_distance(a: MeshDescriptor, b: MeshDescriptor, *, kind: str = "wasserstein") -> float:
    """Distance between two mesh descriptors: the sum over the statistics of the 1-D
    Wasserstein distance of their quantiles (``kind="wasserstein"``) or of the chi-square
    distance of their histograms (``kind="chi_square"``).

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> s = describe_mesh(TriMesh.icosphere(2), 16)
    >>> mesh_descriptor_distance(s, s)
    0.0
    """
    if not isinstance(a, MeshDescriptor) or not isinstance(b, MeshDescriptor):
        raise TypeError("a, b: expected MeshDescriptor")
    if kind == "wasserstein":
        return float(sum(wasserstein_1d(a.quantiles[k], b.quantiles[k]) for k in a.quantiles))
    if kind == "chi_square":
        return float(sum(chi_square(a.histograms[k], b.histograms[k]) for k in a.histograms))
    raise ValueError(f"kind: expected 'wasserstein' or 'chi_square', got {kind!r}")

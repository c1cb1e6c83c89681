"""Riemannian metrics of parametric surfaces: geodesics on a surface from its parameter grid.

A surface ``phi: D -> R^3`` sampled on a 2-D parameter grid ``D`` (spacing ``du``) has the
first fundamental form ``I_ij = (d phi / du_i) . (d phi / du_j)``: a parameter step ``v``
has surface length ``sqrt(v^T I v)``, which is exactly :class:`~geodesia.RiemannianMetric`'s
convention. Marching that metric on the parameter grid gives geodesic distances on the
surface (Peyré's course, "Geodesic distance on parametric surfaces"; Mirebeau's HFM uses
the same construction for its height-map examples).
"""

from __future__ import annotations

import numpy as np

from .._validate import as_positive, as_spacing
from ..grid.riemannian import RiemannianMetric
from ._filters import as_image

__all__ = ["first_fundamental_form", "height_field_metric"]


def _derivatives(a: np.ndarray, spacing: tuple[float, ...], name: str) -> list[np.ndarray]:
    """Second-order differences (centred inside, one-sided second order at the borders)."""
    if min(a.shape[:2]) < 3:
        raise ValueError(f"{name}: the parameter grid needs at least 3 samples per axis, got {a.shape[:2]}")
    return list(np.gradient(a, *spacing, axis=(0, 1), edge_order=2))


def _metric(h: np.ndarray, spacing: tuple[float, ...], origin: object, max_anisotropy: float, name: str) -> RiemannianMetric:
    with np.errstate(over="ignore", invalid="ignore"):
        det = h[..., 0, 0] * h[..., 1, 1] - h[..., 0, 1] ** 2
        tr = h[..., 0, 0] + h[..., 1, 1]
        big = ~np.isfinite(det * tr * tr)
    if big.any():
        first = tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(big)[0]), big.shape))
        raise ValueError(
            f"{name}: the metric overflows at {int(big.sum())} point(s), the first at index {first}; "
            "rescale the coordinates (or heights) and the spacing together"
        )
    singular = ~(det > 1e-12 * tr * tr)
    if singular.any():
        first = tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(singular)[0]), singular.shape))
        raise ValueError(
            f"{name}: the parameterisation is singular (d phi/du_0 and d phi/du_1 parallel or zero) at "
            f"{int(singular.sum())} point(s), the first at index {first}; crop the parameter domain (e.g. a pole)"
        )
    return RiemannianMetric(h, spacing=spacing, origin=origin, max_anisotropy=max_anisotropy)


def first_fundamental_form(
    phi: object, *, spacing: object = None, origin: object = None, max_anisotropy: float = 1e3
) -> RiemannianMetric:
    """The metric ``I_ij = dphi/du_i · dphi/du_j`` of a parametric surface on its parameter grid.

    Parameters
    ----------
    phi : array_like, shape (3, n0, n1) or (n0, n1, 3)
        Surface points ``phi(u)`` for the parameter grid ``u = (i du_0, j du_1)``. When both
        the first and the last axes have length 3, the first is taken as the coordinates.
        Any embedding dimension works with the coordinates first (``(m, n0, n1)``); the
        trailing form needs ``m = 3``.
    spacing : float or (float, float), optional
        Parameter spacing ``du`` per axis (default 1).
    origin : (float, float), optional
        Parameter value at index (0, 0), carried by the metric.
    max_anisotropy : float
        Passed to :class:`~geodesia.RiemannianMetric`.

    Returns
    -------
    RiemannianMetric
        2-D tensors ``I`` (parameter units; a distance is a surface length). The
        derivatives are second-order finite differences (:func:`numpy.gradient` with
        ``edge_order=2``), so the metric is exact for surfaces quadratic in ``u``.

    Raises
    ------
    ValueError
        Where ``I`` is singular (a pole, a fold), naming the first index.

    Examples
    --------
    A cylinder of radius 2 parameterised by angle and height is developable: its geodesic
    distance is ``sqrt((R dtheta)**2 + dz**2)``.

    >>> import numpy as np, geodesia
    >>> theta, z = np.meshgrid(np.linspace(0, np.pi, 61), np.linspace(0, 3, 61), indexing="ij")
    >>> phi = np.stack([2 * np.cos(theta), 2 * np.sin(theta), z])
    >>> m = first_fundamental_form(phi, spacing=(np.pi / 60, 3 / 60))
    >>> d = geodesia.march(m, [[0, 0]]).distance
    >>> print(f"{d[60, 60]:.2f} vs {np.hypot(2 * np.pi, 3.0):.2f}")
    6.96 vs 6.96
    """
    arr = np.asarray(phi)
    if arr.ndim == 3 and arr.shape[0] != 3 and arr.shape[-1] == 3:
        arr = np.moveaxis(arr, -1, 0)
    if arr.ndim != 3 or arr.shape[0] < 2:
        raise ValueError(f"phi: expected shape (3, n0, n1) or (n0, n1, 3), got {np.shape(phi)}")
    coords, _ = as_image(np.moveaxis(arr, 0, -1), None, name="phi", ndims=(3,))
    spc = as_spacing(spacing, 2)
    as_positive("max_anisotropy", max_anisotropy)
    with np.errstate(over="ignore", invalid="ignore"):
        d0, d1 = _derivatives(coords, spc, "phi")
        h = np.empty((*coords.shape[:2], 2, 2))
        h[..., 0, 0] = np.einsum("...c,...c->...", d0, d0)
        h[..., 1, 1] = np.einsum("...c,...c->...", d1, d1)
        h[..., 0, 1] = h[..., 1, 0] = np.einsum("...c,...c->...", d0, d1)
    return _metric(h, spc, origin, max_anisotropy, "phi")


def height_field_metric(
    h: object, *, spacing: object = None, origin: object = None, max_anisotropy: float = 1e3
) -> RiemannianMetric:
    """The metric ``H = I + grad h grad h^T`` of the graph ``z = h(u)`` of a 2-D height map.

    It is :func:`first_fundamental_form` of ``phi(u) = (u_0, u_1, h(u))``: a step ``v`` in
    the plane has length ``sqrt(|v|**2 + (grad h . v)**2)`` on the surface.

    Parameters
    ----------
    h : array_like, 2-D
        Heights, in the same physical units as ``spacing``.
    spacing : float or (float, float), optional
        Physical sample spacing (numpy order); ``grad h`` is physical, by second-order
        differences (:func:`numpy.gradient`, ``edge_order=2``).
    origin, max_anisotropy : optional
        As for :func:`first_fundamental_form`. The anisotropy is
        ``sqrt(1 + |grad h|**2)``.

    Returns
    -------
    RiemannianMetric

    Examples
    --------
    On a tilted plane ``h = a x + b y`` the geodesic distance is the 3-D distance.

    >>> import numpy as np, geodesia
    >>> y, x = np.mgrid[:41, :41] * 0.05
    >>> m = height_field_metric(0.5 * x - 1.0 * y, spacing=0.05)
    >>> d = geodesia.march(m, [[0, 0]]).distance
    >>> print(f"{d[40, 40]:.2f} vs {np.sqrt(2 * 2.0**2 + (0.5 * 2 - 1.0 * 2) ** 2):.2f}")
    3.00 vs 3.00
    """
    z, spc = as_image(h, spacing, name="h", ndims=(2,))
    as_positive("max_anisotropy", max_anisotropy)
    with np.errstate(over="ignore", invalid="ignore"):
        g0, g1 = _derivatives(z, spc, "h")
        t = np.empty((*z.shape, 2, 2))
        t[..., 0, 0] = 1.0 + g0 * g0
        t[..., 1, 1] = 1.0 + g1 * g1
        t[..., 0, 1] = t[..., 1, 0] = g0 * g1
    return _metric(t, spc, origin, max_anisotropy, "h")

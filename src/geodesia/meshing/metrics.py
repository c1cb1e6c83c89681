"""Sizing fields for meshing images: Riemannian metrics whose unit balls are the triangles
wanted, as tensor fields ``(h, w, 2, 2)`` in ``(row, col)`` coordinates.

- :func:`hessian_metric`: ``|H|``, the absolute Hessian of the smoothed image, the metric
  for which the P1 interpolation error is equidistributed in L-inf (an edge of metric
  length 1 carries an error of about 1/8 of the unit); ``p`` gives the L^p-optimal
  variant ``det(|H|)^(-1/(2p+2)) |H|`` (Loseille and Alauzet, continuous mesh framework).
- :func:`edge_metric`: from the structure tensor: short across edges and textures, long
  along them, the anisotropy following the coherence.
- :func:`blend_metrics`: a weighted sum of metrics brought to the same vertex count.
- :func:`scale_to_budget`: the metric scaled (and bounded) so that a unit mesh of it has
  about ``n`` vertices: ``n ~ (2 / sqrt 3) * integral sqrt(det M)``.
- :func:`gradation`: bounded growth of the largest size, so that sizes vary slowly and the
  Delaunay triangulation of the samples conforms to the metric.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..metrics.orientation import structure_tensor

__all__ = ["blend_metrics", "edge_metric", "gradation", "hessian_metric", "image_metric", "metric_complexity",
           "scale_to_budget"]  # fmt: skip

_DENSITY = 2.0 / np.sqrt(3.0)  # vertices per unit area of a unit equilateral mesh


def _eig(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and unit eigenvectors (columns) of symmetric 2 x 2 tensors,
    in closed form (several times faster than ``numpy.linalg.eigh`` on stacks)."""
    a, b, d = m[..., 0, 0], m[..., 0, 1], m[..., 1, 1]
    half = 0.5 * (a - d)
    root = np.hypot(half, b)
    mean = 0.5 * (a + d)
    w = np.stack([mean - root, mean + root], axis=-1)
    theta = 0.5 * np.arctan2(2 * b, a - d)  # direction of the largest eigenvalue
    c, s = np.cos(theta), np.sin(theta)
    v = np.empty(m.shape)
    v[..., 0, 1], v[..., 1, 1] = c, s
    v[..., 0, 0], v[..., 1, 0] = -s, c
    return w, v


def _compose(w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``V diag(w) V^T``: each entry ``sum_k (v_ik w_k) v_jk`` (what
    ``einsum("...ik,...k,...jk->...ij")`` computes, to the bit, three times faster)."""
    out = np.empty(np.broadcast_shapes(v.shape, w.shape[:-1] + (2, 2)))
    vw = [v[..., :, k] * w[..., k, None] for k in range(2)]  # column k of V times w_k
    for i in range(2):
        for j in range(2):
            out[..., i, j] = vw[0][..., i] * v[..., j, 0] + vw[1][..., i] * v[..., j, 1]
    return out


def _as_image(image: object) -> np.ndarray:
    f = np.asarray(image, dtype=np.float64)
    if f.ndim != 2 or min(f.shape) < 2:
        raise ValueError(f"image: expected a 2-D array of at least 2 x 2 pixels, got shape {f.shape}")
    if not np.isfinite(f).all():
        raise ValueError("image: NaN or infinite values")
    return f


def hessian_metric(image: object, sigma: float = 1.0, *, p: float = np.inf, floor: float = 1e-6) -> np.ndarray:
    """The absolute Hessian ``|H| = V |Lambda| V^T`` of the image smoothed at ``sigma``.

    Parameters
    ----------
    image : array_like (h, w)
    sigma : float
        Gaussian scale of the derivatives (pixels), >= 0.8 (below, the sampled
        second-derivative kernels are wrong).
    p : float
        Norm the mesh is optimal for: ``inf`` (default) gives ``|H|``; a finite ``p``
        gives ``det(|H|)^(-1/(2p+2)) |H|`` (larger triangles where the image curves much).
    floor : float
        Smallest eigenvalue, relative to the largest in the image (keeps flat regions SPD).

    Returns
    -------
    ndarray (h, w, 2, 2)

    Examples
    --------
    >>> import numpy as np
    >>> r, c = np.mgrid[:16, :16].astype(float)
    >>> m = hessian_metric(3 * r**2 + c**2, sigma=1.0)      # H = diag(6, 2)
    >>> m[8, 8].round(1).tolist()                            # (sampled Gaussian derivatives: -2 %)
    [[6.0, 0.0], [0.0, 2.0]]
    """
    f = _as_image(image)
    if not sigma >= 0.8:
        raise ValueError(f"sigma: expected >= 0.8 pixels, got {sigma!r}")
    if not p > 0:
        raise ValueError(f"p: expected > 0 (or inf), got {p!r}")
    h = np.empty((*f.shape, 2, 2))
    h[..., 0, 0] = ndimage.gaussian_filter(f, sigma, order=(2, 0), mode="nearest")
    h[..., 1, 1] = ndimage.gaussian_filter(f, sigma, order=(0, 2), mode="nearest")
    h[..., 0, 1] = h[..., 1, 0] = ndimage.gaussian_filter(f, sigma, order=(1, 1), mode="nearest")
    w, v = _eig(h)
    w = np.abs(w)
    w = np.maximum(w, floor * max(float(w.max()), 1e-300))
    if np.isfinite(p):
        w = w * (w[..., :1] * w[..., 1:]) ** (-1.0 / (2 * p + 2))
    return _compose(w, v)


def edge_metric(image: object, sigma: float = 1.0, rho: float = 2.0, *, anisotropy: float = 6.0) -> np.ndarray:
    """A metric from the structure tensor: short steps across edges, long along them.

    With ``mu1 >= mu2`` the eigenvalues of the structure tensor and ``e1`` the gradient
    direction, the metric is ``s * (e1 e1^T + e2 e2^T / r^2)``: ``s = sqrt(mu1)`` (the
    local gradient magnitude) and an edge-length ratio ``r = 1 + (anisotropy - 1) * c``,
    ``c = ((mu1 - mu2) / (mu1 + mu2))^2`` the coherence.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((20, 20)); img[:, 10:] = 1.0           # a vertical edge
    >>> m = edge_metric(img, anisotropy=4.0)[10, 10]
    >>> bool(m[1, 1] > 10 * m[0, 0])                          # short across (along col)
    True
    """
    f = _as_image(image)
    if not anisotropy >= 1:
        raise ValueError(f"anisotropy: expected >= 1, got {anisotropy!r}")
    t = structure_tensor(f, sigma, rho)
    w, v = _eig(t)
    w = np.maximum(w, 0.0)
    mu2, mu1 = w[..., 0], w[..., 1]
    coherence = ((mu1 - mu2) / np.maximum(mu1 + mu2, 1e-300)) ** 2
    ratio = 1.0 + (anisotropy - 1.0) * coherence
    s = np.sqrt(mu1)
    s = np.maximum(s, 1e-6 * max(float(s.max()), 1e-300))
    return _compose(np.stack([s / ratio**2, s], axis=-1), v)


def metric_complexity(tensors: np.ndarray) -> float:
    """The vertex count a unit mesh of the metric has: ``(2 / sqrt 3) * sum sqrt(det M)``.

    Examples
    --------
    >>> import numpy as np
    >>> round(metric_complexity(np.broadcast_to(np.eye(2) * 3, (10, 10, 2, 2))), 6)  # 100 * 3 * 2 / sqrt 3
    346.410162
    """
    m = np.asarray(tensors, dtype=np.float64)
    det = m[..., 0, 0] * m[..., 1, 1] - m[..., 0, 1] ** 2
    return float(_DENSITY * np.sqrt(np.maximum(det, 0.0)).sum())


def _bound(m: np.ndarray, h_min: float, h_max: float, anisotropy: float) -> np.ndarray:
    w, v = _eig(m)
    w = np.clip(w, 1.0 / h_max**2, 1.0 / h_min**2)
    w[..., 0] = np.maximum(w[..., 0], w[..., 1] / anisotropy**2)
    return _compose(w, v)


def scale_to_budget(tensors: object, n: int, *, h_min: float = 1.0, h_max: float | None = None,
                    anisotropy: float = 10.0) -> np.ndarray:  # fmt: skip
    """The metric times the constant that gives a unit mesh of about ``n`` vertices,
    its sizes bounded to ``[h_min, h_max]`` pixels and its edge-length ratio to
    ``anisotropy`` (the constant is found again after bounding, a few times).

    Examples
    --------
    >>> import numpy as np
    >>> m = np.broadcast_to(np.eye(2), (64, 64, 2, 2))
    >>> round(metric_complexity(scale_to_budget(m, 200)))
    200
    """
    m = np.asarray(tensors, dtype=np.float64)
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"n: expected an integer >= 1, got {n!r}")
    if h_max is None:
        h_max = max(m.shape[:2]) / 2.0
    if not 0 < h_min <= h_max:
        raise ValueError(f"h_min, h_max: expected 0 < h_min <= h_max, got {h_min!r}, {h_max!r}")
    out = m
    scale = 1.0
    for _ in range(8):
        c = metric_complexity(_bound(m * scale, h_min, h_max, anisotropy))
        if c <= 0:
            break
        scale *= n / c
        out = _bound(m * scale, h_min, h_max, anisotropy)
        if abs(metric_complexity(out) - n) < 0.005 * n:
            break
    return out


def blend_metrics(a: object, b: object, weight: float = 0.5) -> np.ndarray:
    """``(1 - weight) * a + weight * b``, each first scaled to the same complexity (so the
    weight shares the vertices, whatever the units of ``a`` and ``b``).

    Examples
    --------
    >>> import numpy as np
    >>> a, b = np.broadcast_to(np.eye(2), (4, 4, 2, 2)), np.broadcast_to(9 * np.eye(2), (4, 4, 2, 2))
    >>> round(metric_complexity(blend_metrics(a, b, 0.5)) / metric_complexity(a / metric_complexity(a)), 6)
    1.0
    """
    ma, mb = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if ma.shape != mb.shape:
        raise ValueError(f"b: shape {mb.shape} differs from a's {ma.shape}")
    if not 0 <= weight <= 1:
        raise ValueError(f"weight: expected in [0, 1], got {weight!r}")
    ca, cb = metric_complexity(ma), metric_complexity(mb)
    return (1 - weight) * ma / max(ca, 1e-300) + weight * mb / max(cb, 1e-300)


def gradation(tensors: object, beta: float = 0.3) -> np.ndarray:
    """Bound the growth of the sizes: the largest size ``h = 1/sqrt(lambda_min)`` becomes
    ``min_y h(y) + beta |x - y|`` (a weighted distance transform, 8-neighbour chamfer),
    and ``lambda_min`` is raised to ``1/h^2`` where it was smaller.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.broadcast_to(np.eye(2) / 100.0, (32, 32, 2, 2)).copy()   # size 10
    >>> m[16, 16] = np.eye(2)                                           # size 1 at one pixel
    >>> g = gradation(m, beta=0.5)
    >>> round(float(1 / np.sqrt(g[16, 20, 0, 0])), 3)                   # 1 + 0.5 * 4
    3.0
    """
    m = np.asarray(tensors, dtype=np.float64)
    if not beta > 0:
        raise ValueError(f"beta: expected > 0, got {beta!r}")
    w, v = _eig(m)
    h = 1.0 / np.sqrt(np.maximum(w[..., 0], 1e-300))
    structure = -beta * np.array([[np.sqrt(2), 1, np.sqrt(2)], [1, 0, 1], [np.sqrt(2), 1, np.sqrt(2)]])
    for _ in range(max(m.shape[:2])):
        g = np.minimum(h, ndimage.grey_erosion(h, structure=structure, mode="nearest"))
        if np.array_equal(g, h):
            break
        h = g
    w = np.maximum(w, 1.0 / h[..., None] ** 2)
    return _compose(w, v)


def image_metric(image: object, n: int, *, weight: float = 0.5, sigma: float = 1.0, anisotropy: float = 8.0,
                 beta: float = 0.5) -> np.ndarray:  # fmt: skip
    """The default sizing field of an image for ``n`` vertices: the L2-optimal Hessian
    metric blended with the edge metric (``weight`` on the edges), scaled to ``n``,
    bounded (sizes 1 px to half the image, edge-length ratio ``anisotropy``) and graded.

    Examples
    --------
    >>> import numpy as np
    >>> r, c = np.mgrid[:32, :32]
    >>> m = image_metric(np.hypot(r - 16, c - 16) < 9, 60)
    >>> m.shape, 40 < metric_complexity(m) < 120
    ((32, 32, 2, 2), True)
    """
    f = _as_image(image)
    m = blend_metrics(hessian_metric(f, sigma, p=2.0), edge_metric(f, sigma, 2 * sigma, anisotropy=anisotropy), weight)
    m = scale_to_budget(m, n, anisotropy=anisotropy)
    return scale_to_budget(gradation(m, beta), n, anisotropy=anisotropy)

"""Riemannian metrics from diffusion tensors (DTI): geodesics that follow white-matter fibres.

Tensor convention (dipy's): a volume of shape ``(nx, ny, nz, 6)`` holds the lower
triangle ``Dxx, Dxy, Dyy, Dxz, Dyz, Dzz`` (``dipy.reconst.dti.TensorFit.lower_triangular``),
or ``(nx, ny, nz, 3, 3)`` / ``(nx, ny, nz, 9)`` the full matrices
(``TensorFit.quadratic_form``). Here ``x, y, z`` are simply the array axes 0, 1, 2: tensor
component ``D_ab`` couples array axes ``a`` and ``b``. That is also geodesia's numpy axis
order, in which the axes are *named* ``(z, y, x)``: no reordering happens, only the names
differ. Tensors must be expressed in the frame of the array axes (true of a dipy fit with
b-vectors in voxel coordinates, the FSL convention). If the volume was transposed or read
with reversed axes (SimpleITK's ``GetArrayFromImage`` gives ``(k, j, i)``), permute the
tensors the same way: ``D[..., p][..., p, :]`` for an axis permutation ``p``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._validate import as_positive, as_spacing
from ..grid.riemannian import RiemannianMetric

__all__ = ["dti_metric", "tensor_matrices"]

_LOWER = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))  # dipy's lower-triangular order


def tensor_matrices(tensors: object) -> np.ndarray:
    """Full symmetric ``(..., 3, 3)`` matrices from 6 (dipy lower-triangular), 9 or 3 x 3
    components per voxel (float64; the 9 / 3 x 3 forms are symmetrised).

    Examples
    --------
    >>> tensor_matrices([1.0, 0.1, 2.0, 0.2, 0.3, 3.0]).tolist()
    [[1.0, 0.1, 0.2], [0.1, 2.0, 0.3], [0.2, 0.3, 3.0]]
    """
    try:
        arr = np.asarray(tensors)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"tensors: cannot be converted to an array ({exc})") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"tensors: expected a real numeric array, got dtype {arr.dtype}")
    arr = arr.astype(np.float64)
    if arr.ndim >= 2 and arr.shape[-2:] == (3, 3):
        full = arr
    elif arr.ndim >= 1 and arr.shape[-1] == 9:
        full = arr.reshape(*arr.shape[:-1], 3, 3)
    elif arr.ndim >= 1 and arr.shape[-1] == 6:
        full = np.empty((*arr.shape[:-1], 3, 3))
        for k, (i, j) in enumerate(_LOWER):
            full[..., i, j] = full[..., j, i] = arr[..., k]
        return full
    else:
        raise ValueError(f"tensors: expected 6 (Dxx, Dxy, Dyy, Dxz, Dyz, Dzz), 9 or 3 x 3 components per voxel, got shape {arr.shape}")
    return 0.5 * (full + np.swapaxes(full, -1, -2))


def dti_metric(
    tensors: object,
    *,
    spacing: object = None,
    origin: object = None,
    mode: Literal["inverse", "direct"] = "inverse",
    eps: float = 1e-2,
    max_anisotropy: float = 30.0,
    mask: object = None,
    background_cost: float | None = None,
) -> RiemannianMetric:
    """A Riemannian metric from a diffusion-tensor volume.

    Steps, per voxel:

    1. repair: eigenvalues of the (symmetrised) fitted tensor below 0 are clipped to 0
       (noisy fits are often not positive definite);
    2. normalise: divide by ``s``, the median mean diffusivity ``trace(D) / 3`` over the
       foreground, so the metric is unit-free (``s`` has the units of ``D``, e.g. mm^2/s);
    3. regularise and map: with ``lambda`` the normalised eigenvalues,
       ``"inverse"``: ``H = (D / s + eps I)^-1``: steps along a fibre (large diffusivity)
       are cheap, so geodesics follow fibres (a unit step costs ``1 / sqrt(lambda + eps)``;
       about 1 in isotropic tissue, so distances are roughly physical lengths there);
       ``"direct"``: ``H = D / s + eps I``: geodesics cross fibres;
    4. bound the anisotropy: eigenvalues of ``H`` are raised to at least
       ``lmax(H) / max_anisotropy**2``, so ``sqrt(lmax / lmin) <= max_anisotropy``;
    5. background (``mask`` False, all-zero tensors, or zero trace after repair) gets the
       isotropic ``H = background_cost**2 I``.

    Parameters
    ----------
    tensors : array_like, shape (nx, ny, nz, 6), (nx, ny, nz, 9) or (nx, ny, nz, 3, 3)
        Diffusion tensors, components in the frame of the array axes (see the module
        notes on dipy's order and on axis permutations). NaN or infinite entries are errors.
    spacing : float or sequence of 3 floats, optional
        Voxel size per array axis (e.g. nibabel's ``img.header.get_zooms()[:3]``).
    origin : optional
        Carried by the metric.
    mode : {"inverse", "direct"}
    eps : float
        Regularisation (> 0), relative to the median mean diffusivity.
    max_anisotropy : float
        Bound on ``sqrt(lmax(H) / lmin(H))`` (>= 1); Selling stencils grow to offsets of
        about this many voxels.
    mask : array_like of bool, optional
        True inside the brain (foreground).
    background_cost : float, optional
        Cost of a unit step in the background; default 10 times the largest foreground
        step cost ``sqrt(lmax(H))``.

    Returns
    -------
    RiemannianMetric

    Examples
    --------
    A field of fibres along array axis 2 (dipy's ``Dzz``):

    >>> import numpy as np, geodesia
    >>> D = np.zeros((9, 9, 9, 6)); D[..., 0] = D[..., 2] = 0.3e-3; D[..., 5] = 1.7e-3
    >>> m = dti_metric(D, spacing=2.0)
    >>> d = geodesia.march(m, [[4, 4, 4]]).distance
    >>> print(f"{d[4, 4, 8]:.2f} along, {d[4, 8, 4]:.2f} across")    # 8 mm each way
    5.36 along, 12.63 across
    """
    full = tensor_matrices(tensors)
    if full.ndim != 5:
        raise ValueError(f"tensors: expected a 3-D volume of tensors, got shape {np.shape(tensors)}")
    shape = full.shape[:3]
    if min(shape) == 0:
        raise ValueError(f"tensors: the volume is empty (shape {shape})")
    finite = np.all(np.isfinite(full), axis=(-1, -2))
    if not finite.all():
        bad = ~finite
        first = tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(bad)[0]), shape))
        raise ValueError(f"tensors: {int(bad.sum())} tensor(s) have NaN or infinite entries, the first at index {first}")
    spc = as_spacing(spacing, 3)
    if mode not in ("inverse", "direct"):
        raise ValueError(f"mode: expected 'inverse' or 'direct', got {mode!r}")
    e = as_positive("eps", eps)
    kmax = as_positive("max_anisotropy", max_anisotropy)
    if kmax < 1:
        raise ValueError(f"max_anisotropy: must be >= 1, got {max_anisotropy!r}")
    fg = np.any(full != 0, axis=(-1, -2))
    if mask is not None:
        m = np.asarray(mask)
        if m.dtype != bool:
            raise TypeError(f"mask: expected a boolean array (True in the foreground), got dtype {m.dtype}")
        if m.shape != shape:
            raise ValueError(f"mask: shape {m.shape} does not match the tensor volume {shape}")
        fg &= m

    lam, vec = np.linalg.eigh(full[fg])
    lam = np.maximum(lam, 0.0)  # repair non-SPD fits
    md = lam.sum(axis=1) / 3.0
    keep = md > 0
    idx = np.flatnonzero(fg.ravel())
    fg.reshape(-1)[idx[~keep]] = False  # zero trace after repair: background
    lam, vec, md = lam[keep], vec[keep], md[keep]
    out = np.empty((*shape, 3, 3))
    if lam.size:
        lam = lam / float(np.median(md)) + e
        mu = 1.0 / lam if mode == "inverse" else lam
        mu = np.maximum(mu, mu.max(axis=1, keepdims=True) / (kmax * kmax))
        out[fg] = np.einsum("nik,nk,njk->nij", vec, mu, vec)
        top = float(np.sqrt(mu.max()))
    else:
        top = 1.0
    if background_cost is None:
        b = 10.0 * top
    else:
        b = as_positive("background_cost", background_cost)
    out[~fg] = (b * b) * np.eye(3)
    out = 0.5 * (out + np.swapaxes(out, -1, -2))
    return RiemannianMetric(out, spacing=spc, origin=origin, max_anisotropy=kmax * (1 + 1e-9))

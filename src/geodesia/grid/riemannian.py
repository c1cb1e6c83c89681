"""Riemannian (tensor) metrics on grids, and Selling's decomposition of their duals.

Convention: a field of symmetric positive definite tensors ``H`` of shape
``(*shape, d, d)`` in physical coordinates; the length of a step ``v`` is
``sqrt(v^T H v)`` and the distance solves ``|grad u|_{H^-1} = 1``. Adaptive stencils come
from Selling's decomposition of the dual ``D = H^-1`` written in index coordinates.
"""

from __future__ import annotations

import threading
from typing import Literal

import numpy as np

from .. import _core
from .._validate import as_numeric
from .domain import Grid
from .metric import GridMetric
from .spd import check_spd

__all__ = ["RiemannianMetric", "selling_decomposition"]

_EDGES = ("extend", "wall")


def selling_decomposition(tensors: object) -> tuple[np.ndarray, np.ndarray]:
    """Selling's decomposition ``D = sum_i rho_i v_i v_i^T`` of SPD matrices (d = 2, 3).

    Parameters
    ----------
    tensors : array_like, shape (..., d, d)
        Symmetric positive definite matrices.

    Returns
    -------
    rho : ndarray, shape (..., d (d + 1) / 2)
        Non-negative weights.
    offsets : ndarray of int32, shape (..., d (d + 1) / 2, d)
        Integer offsets ``v_i``.

    Examples
    --------
    >>> import numpy as np
    >>> D = np.array([[2.0, 0.5], [0.5, 1.0]])
    >>> rho, v = selling_decomposition(D)
    >>> bool(np.allclose(np.einsum("k,ki,kj->ij", rho, v, v), D))
    True
    """
    arr = as_numeric("tensors", tensors).astype(np.float64)
    if arr.ndim < 2 or arr.shape[-1] != arr.shape[-2] or arr.shape[-1] not in (2, 3):
        raise ValueError(f"tensors: expected shape (..., d, d) with d = 2 or 3, got {arr.shape}")
    d = arr.shape[-1]
    lead = arr.shape[:-2]
    flat = np.ascontiguousarray(arr.reshape(-1, d, d))
    check_spd("tensors", flat, lead)
    m = d * (d + 1) // 2
    rho = np.empty((len(flat), m))
    off = np.empty((len(flat), m, d), dtype=np.int32)
    _core.selling_decomposition(flat, rho, off)
    return rho.reshape(*lead, m), off.reshape(*lead, m, d)


class RiemannianMetric(GridMetric):
    """A field of SPD tensors ``H(x)``: the length of a step ``v`` is ``sqrt(v^T H v)``.

    Parameters
    ----------
    tensors : array_like, shape grid_shape + (d, d)
        One symmetric positive definite tensor per grid point, in physical coordinates
        (numpy axis order), ``d = len(grid_shape)`` in {2, 3}. Copied; the metric's
        ``tensors`` are read-only (the solver's stencils are built from them once).
    spacing, origin : optional
        Grid geometry, as for :class:`~geodesia.IsotropicMetric`.
    max_anisotropy : float
        Largest ``sqrt(lambda_max / lambda_min)`` accepted (default 1e3). Selling stencils
        reach offsets of about this length in grid units.
    edges : {"extend", "wall"}
        What the solver sees beyond the grid's edges.

        - ``"extend"`` (default): ghost cells. The solver runs on the grid padded on each
          side by as many cells as the edge stencils reach out (the tensors of the edge,
          repeated), then crops. Selling offsets are wide and oblique, so at an edge the
          upwind neighbour of a term often lies outside the grid. Without ghost cells
          those terms drop out, which leaves a first-order error layer along the edges,
          even at order 2 (and, for strong anisotropy, corner points that nothing
          reaches). The padding costs a few percent of points in 2D and about 20 % at
          101^3 with offsets of 5.
        - ``"wall"``: the grid's edges are walls; cheapest, with that boundary layer.

        Walls of a ``mask`` that touch an edge go on through the ghost cells.

    Examples
    --------
    >>> import numpy as np
    >>> H = np.broadcast_to(np.diag([4.0, 1.0]), (8, 9, 2, 2))
    >>> m = RiemannianMetric(H, spacing=(1.0, 0.5))
    >>> rho, offsets = m.stencils()
    >>> rho.shape, offsets.shape
    ((8, 9, 3), (8, 9, 3, 2))

    The stencils the solver uses are built on the first march and kept: later marches on
    the same metric (several seeds, farthest-point sampling) skip that work.
    """

    __slots__ = ("_ghost", "_lock", "_stencils", "edges", "tensors")

    def __init__(
        self, tensors: object, spacing: object = None, origin: object = None, *, max_anisotropy: float = 1e3,
        edges: Literal["extend", "wall"] = "extend",
    ) -> None:
        if edges not in _EDGES:
            raise ValueError(f"edges: expected one of {_EDGES}, got {edges!r}")
        arr = as_numeric("tensors", tensors).astype(np.float64)
        if arr.ndim < 4 or arr.shape[-1] != arr.shape[-2] or arr.shape[-1] != arr.ndim - 2 or arr.shape[-1] not in (2, 3):
            raise ValueError(f"tensors: expected shape (*shape, d, d) with d = len(shape) in {{2, 3}}, got {arr.shape}")
        if arr.size == 0:
            raise ValueError(f"tensors: the grid is empty (shape {arr.shape[:-2]})")
        arr = np.ascontiguousarray(arr)
        d = arr.shape[-1]
        check_spd("tensors", arr.reshape(-1, d, d), arr.shape[:-2], max_anisotropy)
        arr.setflags(write=False)  # a copy; read-only, as the stencils are built from it once
        self.tensors: np.ndarray = arr
        self.grid: Grid = Grid(arr.shape[:-2], spacing, origin)
        self.edges: str = edges
        self._stencils: object = None
        self._lock = threading.Lock()  # one build of the stencils, however many threads march
        self._ghost: tuple[tuple[int, int], ...] | None = None

    def ghost_cells(self) -> tuple[tuple[int, int], ...]:
        """The ghost cells around the grid that the solver marches on.

        ``pad[k] = (before, after)`` counts them on each side of axis ``k`` (all zero with
        ``edges="wall"``): how far the Selling offsets of the edge points reach out. The
        solver's grid has shape ``n_k + before + after``; a ghost cell holds the tensor of
        the nearest edge point (nothing is copied). Computed once.

        Examples
        --------
        >>> import numpy as np
        >>> H = np.broadcast_to([[10.0, 3.0], [3.0, 1.0]], (6, 7, 2, 2))
        >>> RiemannianMetric(H).ghost_cells()
        ((1, 1), (3, 3))
        """
        if self._ghost is None:
            self._ghost = self._ghost_cells() if self.edges == "extend" else ((0, 0),) * self.ndim
        return self._ghost

    def _ghost_cells(self) -> tuple[tuple[int, int], ...]:
        """Per axis and side, how far the Selling offsets of the edge points reach out."""
        pad = np.zeros((self.ndim, 2), dtype=np.int64)
        spacing = np.ascontiguousarray(self.spacing, dtype=np.float64)
        if not _core.edge_reach(np.ascontiguousarray(self.tensors), spacing, pad):  # tensors checked at construction
            raise ValueError("tensors: Selling's algorithm did not settle at an edge point")
        return tuple((int(a), int(b)) for a, b in pad)

    def precompute(self) -> RiemannianMetric:
        """Build the solver's Selling stencils and reverse lists now (else on the first
        march); every march on this metric reuses them. Returns the metric.

        Examples
        --------
        >>> import numpy as np
        >>> m = RiemannianMetric(np.broadcast_to(np.eye(2), (4, 5, 2, 2))).precompute()
        >>> m.stencil_bytes > 0
        True
        """
        self.stencil_set  # noqa: B018 - builds them
        return self

    @property
    def stencil_set(self) -> object:
        """The solver's stencils (``_core.RiemannStencils``), built on first use, once."""
        with self._lock:
            if self._stencils is None:
                self._stencils = _core.build_stencils(
                    self.tensors, np.asarray(self.spacing, dtype=np.float64), np.array(self.ghost_cells(), dtype=np.int64)
                )
        return self._stencils

    @property
    def stencil_bytes(self) -> int:
        """Memory held by the precomputed stencils, ghost cells included (0 before the
        first march)."""
        return 0 if self._stencils is None else int(self._stencils.nbytes)

    def dual(self, index_space: bool = False) -> np.ndarray:
        """The dual tensors ``D = H^-1``; in index coordinates ``S^-1 D S^-1`` if asked."""
        dual = np.linalg.inv(self.tensors)
        if index_space:
            inv_h = 1.0 / np.asarray(self.spacing)
            dual = dual * inv_h[:, None] * inv_h[None, :]
        return dual

    def stencils(self) -> tuple[np.ndarray, np.ndarray]:
        """Selling stencils of the index-space dual: ``(rho, offsets)`` per grid point."""
        return selling_decomposition(self.dual(index_space=True))


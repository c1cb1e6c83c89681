"""Surfaces: Laplacians, parameterization, deformation, barycentric coordinates and warping
on triangle meshes (Peyre's course "Parameterization and flattening").

Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    pass

__getattr__, __dir__, __all__ = attach(__name__, {})

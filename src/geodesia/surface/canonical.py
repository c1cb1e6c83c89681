"""Bending invariants (Elad and Kimmel 2003): a surface's canonical form is the embedding
of its vertices in R^3 whose Euclidean distances best match its geodesic distances. Bending
a surface (a cat that sits or stretches) keeps its geodesic distances, hence its canonical
form up to a rigid motion; comparing canonical forms after a rigid alignment compares
shapes up to bending.

Alignment: both forms sampled evenly over their own surfaces (:func:`surface_samples`),
centred and scaled to unit RMS radius, their principal axes matched
(every sign choice, reflections included: an MDS embedding has no handedness), then
iterative closest points (ICP) from the best start; the distance is the symmetric mean
closest-point distance of the aligned forms.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Literal

import numpy as np
from scipy.spatial import cKDTree

from .._validate import as_numeric
from ..embedding.result import Embedding
from ..mesh.trimesh import TriMesh
from .isometric import geodesic_embedding

__all__ = ["CanonicalForm", "align_forms", "canonical_form", "form_distance", "form_distances", "surface_samples"]

_ICP_POINTS = 2000
_ICP_STEPS = 30


@dataclass(frozen=True, eq=False, repr=False)
class CanonicalForm:
    """A mesh's canonical form.

    Attributes
    ----------
    mesh : TriMesh
    points : ndarray, shape (n_vertices, 3)
        The vertices' positions in the form, centred.
    embedding : Embedding
        The fit (``stress`` against the geodesic distances).
    landmarks : ndarray or None
        The vertices the distances were measured from (None: every vertex).
    """

    mesh: TriMesh
    points: np.ndarray
    embedding: Embedding
    landmarks: np.ndarray | None

    @property
    def stress(self) -> float:
        """Normalised stress of the form's distances against the geodesic ones."""
        return self.embedding.stress

    def as_mesh(self) -> TriMesh:
        """The form as a mesh (the input's faces on the form's points)."""
        return TriMesh(self.points, self.mesh.faces)

    def __repr__(self) -> str:
        k = "all" if self.landmarks is None else str(len(self.landmarks))
        return f"CanonicalForm({self.mesh.n_vertices} vertices, landmarks={k}, stress={self.stress:.4g})"


def canonical_form(
    mesh: TriMesh,
    method: Literal["smacof", "mds"] = "smacof",
    *,
    n_landmarks: int | None = None,
    max_iterations: int = 300,
    tolerance: float = 1e-6,
    workers: int | None = None,
    progress: Callable[[str, int, int], object] | None = None,
) -> CanonicalForm:
    """The bending-invariant canonical form of a connected mesh (MDS of its geodesic
    distances into R^3); the options are :func:`~geodesia.surface.flatten`'s.

    Examples
    --------
    >>> import geodesia
    >>> sphere = geodesia.TriMesh.icosphere(2)
    >>> f = canonical_form(sphere)
    >>> f.points.shape, bool(f.stress < 0.2)
    ((162, 3), True)
    """
    e, lm = geodesic_embedding(mesh, 3, method, n_landmarks=n_landmarks, max_iterations=max_iterations,
                               tolerance=tolerance, workers=workers, progress=progress)  # fmt: skip
    return CanonicalForm(mesh=mesh, points=np.ascontiguousarray(e.coords), embedding=e, landmarks=lm)


def surface_samples(form: CanonicalForm, n: int = _ICP_POINTS) -> np.ndarray:
    """``n`` points spread over the form's own surface (faces drawn by their area in the
    form, uniform in each face; the same points on every call), so that forms of meshes
    of different resolutions compare alike.

    Examples
    --------
    >>> import geodesia
    >>> f = canonical_form(geodesia.TriMesh.icosphere(2), "mds")
    >>> surface_samples(f, 500).shape
    (500, 3)
    """
    V, F = form.points, form.mesh.faces
    a, b = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    area = np.linalg.norm(np.cross(a, b), axis=1)
    rng = np.random.default_rng(0)
    face = rng.choice(len(F), size=n, p=area / area.sum())
    r = rng.random((n, 2))
    r[r.sum(axis=1) > 1] = 1 - r[r.sum(axis=1) > 1]
    return V[F[face, 0]] + r[:, :1] * a[face] + r[:, 1:] * b[face]


def _points(name: str, form: object) -> np.ndarray:
    if isinstance(form, CanonicalForm):
        return surface_samples(form)
    x = as_numeric(name, form).astype(np.float64)
    if x.ndim != 2 or x.shape[1] != 3 or len(x) < 4 or not np.isfinite(x).all():
        raise ValueError(f"{name}: expected a CanonicalForm or finite points of shape (n >= 4, 3), got {x.shape}")
    if len(x) > _ICP_POINTS:  # evenly spread subset, the same on every call
        x = x[np.linspace(0, len(x) - 1, _ICP_POINTS).astype(np.int64)]
    return x


def _normalise(x: np.ndarray) -> np.ndarray:
    """Centred, unit RMS radius, axes along the principal directions."""
    c = x - x.mean(axis=0)
    c /= max(float(np.sqrt(np.mean(np.sum(c * c, axis=1)))), 1e-300)
    _, _, Vt = np.linalg.svd(c, full_matrices=False)
    return c @ Vt.T


def _chamfer(a: np.ndarray, ta: cKDTree, b: np.ndarray, tb: cKDTree) -> float:
    return 0.5 * float(tb.query(a)[0].mean() + ta.query(b)[0].mean())


def _icp(moving: np.ndarray, fixed: np.ndarray, tree: cKDTree) -> np.ndarray:
    """``moving`` rigidly moved (rotation, no reflection) onto ``fixed`` by ICP."""
    x = moving
    for _ in range(_ICP_STEPS):
        _, idx = tree.query(x)
        y = fixed[idx]
        mx, my = x.mean(axis=0), y.mean(axis=0)
        U, _, Vt = np.linalg.svd((x - mx).T @ (y - my))
        S = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
        nxt = (x - mx) @ (U @ S @ Vt) + my
        if np.abs(nxt - x).max() < 1e-10:
            return nxt
        x = nxt
    return x


def align_forms(moving: object, fixed: object) -> tuple[np.ndarray, float]:
    """``moving`` aligned onto ``fixed`` (both normalised: centred, unit RMS radius).

    Returns
    -------
    (points, distance)
        The aligned, normalised points of ``moving`` (2000 samples of a form's surface, or
        at most 2000 of given points, evenly spread) and
        the symmetric mean closest-point distance to the normalised ``fixed``.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(0).normal(size=(300, 3)) * [3, 2, 1]
    >>> c, s = np.cos(0.7), np.sin(0.7)
    >>> moved = x @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) + 5
    >>> bool(align_forms(moved, x)[1] < 1e-8)
    True
    """
    a, b = _normalise(_points("moving", moving)), _normalise(_points("fixed", fixed))
    tb = cKDTree(b)
    best, best_d = a, np.inf
    for signs in product((1.0, -1.0), repeat=3):  # the principal axes' signs, reflections included
        x = _icp(a * np.asarray(signs), b, tb)
        d = _chamfer(x, cKDTree(x), b, tb)
        if d < best_d:
            best, best_d = x, d
    return best, best_d


def form_distance(a: object, b: object) -> float:
    """The distance between two canonical forms (or point sets): :func:`align_forms`'s,
    made symmetric (the smaller of a onto b and b onto a).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(1).normal(size=(200, 3)) * [3, 2, 1]
    >>> bool(form_distance(x, 2 * x[:, ::-1]) < 1e-8)   # scale and axis order do not count
    True
    """
    return min(align_forms(a, b)[1], align_forms(b, a)[1])


def form_distances(forms: Sequence[object]) -> np.ndarray:
    """The symmetric matrix of :func:`form_distance` between every pair of ``forms``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(2)
    >>> forms = [rng.normal(size=(100, 3)) * s for s in ([3, 2, 1], [3, 2, 1.1], [1, 1, 1])]
    >>> D = form_distances(forms)
    >>> bool(D[0, 1] < D[0, 2] and D[0, 1] < D[1, 2])
    True
    """
    n = len(forms)
    D = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            D[i, j] = D[j, i] = form_distance(forms[i], forms[j])
    return D

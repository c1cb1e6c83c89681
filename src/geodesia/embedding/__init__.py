"""Embeddings: geodesic distances turned into coordinates (Peyre's course
"Parameterization and flattening", second half).

Layered bottom up: ``result`` (:class:`Embedding`) and ``stress`` < ``classical`` (classical
and landmark MDS) < ``majorization`` (SMACOF); ``distances`` (geodesic distance matrices on
meshes and grids, kNN graph distances) < ``manifold`` (Isomap, Laplacian eigenmaps).
Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .classical import landmark_mds, mds
    from .distances import distance_matrix, distances_from, graph_distances, knn_graph
    from .majorization import smacof
    from .manifold import isomap, laplacian_eigenmaps, spectral_embedding
    from .result import Embedding
    from .stress import normalized_stress

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "Embedding": "result",
        "distance_matrix": "distances",
        "distances_from": "distances",
        "graph_distances": "distances",
        "isomap": "manifold",
        "knn_graph": "distances",
        "landmark_mds": "classical",
        "laplacian_eigenmaps": "manifold",
        "mds": "classical",
        "normalized_stress": "stress",
        "smacof": "majorization",
        "spectral_embedding": "manifold",
    },
)

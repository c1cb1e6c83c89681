"""Geodesic distance matrices, kNN graph distances, Isomap and eigenmaps."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.ndimage as ndi

import geodesia
from geodesia.embedding import (
    distance_matrix,
    distances_from,
    graph_distances,
    isomap,
    knn_graph,
    laplacian_eigenmaps,
    spectral_embedding,
)


def test_distances_from_a_mesh_are_the_marches_whatever_the_workers_and_dtype():
    sphere = geodesia.TriMesh.icosphere(3)
    src = [0, 17, 200]
    seen = []
    D = distances_from(sphere, src, workers=2, progress=lambda done, total: seen.append((done, total)))
    for row, s in zip(D, src, strict=True):
        assert np.array_equal(row, geodesia.march(sphere, [s]).distance)
    assert np.array_equal(distances_from(sphere, src, workers=1), D)
    assert distances_from(sphere, src, dtype=np.float32).dtype == np.float32
    assert seen[-1] == (3, 3)
    with pytest.raises(ValueError, match="^workers"):
        distances_from(sphere, src, workers=0)
    with pytest.raises(RuntimeError, match="stop"):  # an exception from progress stops the run and propagates

        def stop(done, total):
            raise RuntimeError("stop")

        distances_from(sphere, np.arange(40), workers=2, progress=stop)
    with pytest.raises(TypeError, match="^dtype"):
        distances_from(sphere, src, dtype=np.int32)
    with pytest.raises(ValueError, match="^sources"):
        distances_from(sphere, [sphere.n_vertices])


def test_a_grid_distance_matrix_is_euclidean_for_a_constant_cost():
    pts = np.array([[2, 3], [40, 3], [2, 50], [30, 30]])
    D = distance_matrix(np.ones((64, 64)), pts, spacing=(0.5, 1.0))
    exact = np.linalg.norm((pts[:, None] - pts[None]) * [0.5, 1.0], axis=-1)
    np.testing.assert_allclose(D, exact, atol=0.02 * exact.max())
    assert np.array_equal(D, D.T) and np.all(np.diag(D) == 0)
    with pytest.raises(ValueError, match="^sources: expected integer grid points"):
        distance_matrix(np.ones((8, 8)), [[1.5, 2.0]])
    with pytest.raises(ValueError, match="^sources: grid points outside"):
        distance_matrix(np.ones((8, 8)), [[1, 8]])


def test_knn_graph_distances_and_their_errors():
    x = np.array([[0.0], [1.0], [3.0], [10.0], [11.0]])
    G = knn_graph(x, 1)
    assert (G != G.T).nnz == 0
    with pytest.raises(ValueError, match="^n_neighbors: the 1-nearest-neighbour graph has 2 connected pieces"):
        graph_distances(x, 1)
    assert graph_distances(x, 2)[0, 4] == 11.0
    with pytest.raises(ValueError, match="^n_neighbors: expected an int in"):
        knn_graph(x, 5)
    with pytest.raises(TypeError, match="^n_neighbors: expected an int"):
        knn_graph(x, 2.0)
    # duplicate points (common in image libraries) are at distance 0, whichever comes first
    dup = np.array([[0.0, 0], [0, 0], [1, 0], [2, 0], [3, 0]])
    assert graph_distances(dup, 2)[0].tolist() == [0.0, 0.0, 1.0, 2.0, 3.0]
    assert graph_distances(np.array([[0.0], [0.0], [1.0], [2.0]]), 1)[0].tolist() == [0.0, 0.0, 1.0, 2.0]
    with pytest.raises(ValueError, match="^X: non-finite"):
        knn_graph(np.array([[0.0], [np.nan]]), 1)


def _translated_library(steps: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """One image (a blurred, asymmetric blob) translated over a steps x steps grid of offsets."""
    base = np.zeros((48, 48))
    base[14:22, 12:26] = 1.0
    base[18:30, 16:20] = 1.0
    base = ndi.gaussian_filter(base, 2.0)
    offsets = np.array([(i, j) for i in range(steps) for j in range(steps)], dtype=float) * 1.0
    images = np.stack([ndi.shift(base, o, order=1) for o in offsets])
    return images.reshape(len(images), -1), offsets


def test_isomap_of_a_translated_image_recovers_the_grid_of_offsets_up_to_an_affine_map():
    X, offsets = _translated_library()
    e = isomap(X, 8, dim=2)
    A = np.c_[e.coords, np.ones(len(e.coords))]
    fit, *_ = np.linalg.lstsq(A, offsets, rcond=None)
    residual = np.sqrt(np.mean(np.sum((A @ fit - offsets) ** 2, axis=1)))
    assert residual < 0.14  # grid step 1 pixel; measured 0.099 (eigenmaps: 0.74, not isometric)


def test_eigenmaps_order_a_curve_and_a_mesh_laplacian_embeds():
    t = np.linspace(0, 1, 150)
    X = np.stack([np.cos(4 * t), np.sin(4 * t), t], 1)
    e = laplacian_eigenmaps(X, 6, dim=1)
    assert abs(np.corrcoef(e.coords[:, 0], t)[0, 1]) > 0.95 and e.method == "eigenmaps"
    from geodesia.surface import laplacian, mass_matrix

    sphere = geodesia.TriMesh.icosphere(3)
    s = spectral_embedding(laplacian(sphere), mass_matrix(sphere), dim=3)
    np.testing.assert_allclose(s.eigenvalues, 2.0, rtol=0.02)  # l(l + 1) for l = 1
    # the first three eigenfunctions of the sphere are the coordinates: the embedding is the sphere again
    r = np.linalg.norm(s.coords, axis=1)
    assert r.std() / r.mean() < 0.02
    with pytest.raises(ValueError, match="^L: negative eigenvalues"):
        spectral_embedding(-laplacian(sphere), mass_matrix(sphere), dim=3)
    with pytest.raises(TypeError, match="^L: expected a scipy.sparse matrix"):
        spectral_embedding(np.eye(3))

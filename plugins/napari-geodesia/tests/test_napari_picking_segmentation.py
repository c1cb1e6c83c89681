"""3D ray picking and geodesic segmentation, without napari."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as geo
from geodesia.data import synthetic_vessel_tree
from napari_geodesia import brightest_on_ray, geodesic_segmentation
from napari_geodesia._picking import ray_box


def test_brightest_voxel_along_an_oblique_ray():
    vol = np.zeros((20, 30, 30))
    vol[12, 10, 14] = 5.0
    vol[3, 10, 5] = 1.0  # on the ray too, dimmer
    # ray through (12, 10, 14) with direction (1, 0, 1)
    p = brightest_on_ray(vol, [0, 10, 2], [1, 0, 1])
    assert p.tolist() == [12.0, 10.0, 14.0]
    assert brightest_on_ray(-vol, [0, 10, 2], [1, 0, 1], bright=False).tolist() == [12.0, 10.0, 14.0]
    assert brightest_on_ray(vol, [0, 100, 2], [1, 0, 0]) is None  # misses the box
    with pytest.raises(ValueError, match="non-zero"):
        brightest_on_ray(vol, [0, 0, 0], [0, 0, 0])
    assert ray_box(np.array([1.0, 1.0, 1.0]), np.array([0.0, 0.0, 1.0]), (3, 3, 3)) == (-1.5, 1.5)


def test_brightest_voxel_finds_the_vessel_of_a_volume():
    tree = synthetic_vessel_tree((32, 48, 48), n_branches=0, noise=0.02, seed=3)
    c = tree.centerlines[0][len(tree.centerlines[0]) // 2]
    # look down the first axis through the centreline point, starting outside the vessel
    p = brightest_on_ray(tree.image, [0.0, c[1], c[2]], [1.0, 0.0, 0.0])
    assert tree.mask[tuple(p.astype(int))]


def test_voronoi_labels_and_threshold_from_points():
    metric = geo.IsotropicMetric(np.ones((30, 40)), spacing=(1.0, 0.5))
    seg = geodesic_segmentation(metric, np.array([[15.0, 5.0], [15.0, 35.0]]))
    assert seg.labels[15, 10] == 1 and seg.labels[15, 30] == 2
    assert np.isfinite(seg.distance).all() and seg.distance[15, 5] == pytest.approx(0.0, abs=1e-9)
    cut = geodesic_segmentation(metric, np.array([[15.0, 5.0]]), max_distance=4.0)
    assert cut.labels[15, 5] == 1 and cut.labels[15, 39] == 0 and np.isinf(cut.distance[15, 39])


def test_seed_regions_from_a_label_image_keep_their_values():
    cost = np.ones((20, 20))
    cost[:, 10] = 50.0  # a costly ridge between the regions
    seeds = np.zeros((20, 20), np.int32)
    seeds[2:5, 2:5] = 7
    seeds[15:18, 15:18] = 3
    seg = geodesic_segmentation(geo.IsotropicMetric(cost), seeds)
    assert seg.labels[0, 0] == 7 and seg.labels[19, 19] == 3 and set(np.unique(seg.labels)) == {3, 7}
    with pytest.raises(ValueError, match="no non-zero"):
        geodesic_segmentation(geo.IsotropicMetric(cost), np.zeros((20, 20), np.int32))
    with pytest.raises(ValueError, match="expected points"):
        geodesic_segmentation(geo.IsotropicMetric(cost), np.zeros((3, 3)))

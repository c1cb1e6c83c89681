"""Results print as one-line summaries; traces warn where the vessel radius hits the largest
scale; a missing optional package is named with what to install (issue 17)."""

import sys
import warnings

import numpy as np
import pytest

import geodesia
import geodesia.data
from geodesia import metrics
from geodesia.data import synthetic_vessel_tree


@pytest.fixture(scope="module")
def results():
    cost = np.ones((200, 300))
    front = geodesia.march(cost, [[0, 0], [150, 250]], labels=True)
    path = geodesia.minimal_path(cost, [[5, 5], [100, 150], [190, 290]])
    mesh = geodesia.TriMesh.from_volume(np.pad(np.ones((12, 12, 12), bool), 2), spacing=(0.5, 0.5, 0.5))
    mesh_front = geodesia.march(mesh, [0, 5], labels=True)
    mesh_path = mesh_front.geodesic(int(np.argmax(mesh_front.distance)))
    return {
        "Front": front, "Path": path, "geodesic": front.geodesic([199, 120]), "MeshFront": mesh_front, "MeshPath": mesh_path,
        "TriMesh": mesh, "grid sampling": geodesia.farthest_point_sampling(cost, 40),
        "mesh sampling": geodesia.farthest_point_sampling(mesh, 20), "MeshMetric": mesh_front.metric,
        "IsotropicMetric": front.metric, "Vesselness": metrics.vesselness_filter(np.random.default_rng(0).random((40, 40)), [1, 2]),
        "VesselTree": geodesia.data.load_vessel_tree(),
        "Embedding": geodesia.embedding.mds(np.abs(np.arange(5.0)[:, None] - np.arange(5.0)), 1),
        "Flattening": geodesia.surface.flatten(geodesia.data.swiss_roll(10, 4)[0]),
        "CanonicalForm": geodesia.surface.canonical_form(geodesia.TriMesh.icosphere(1)),
    }  # fmt: skip


@pytest.mark.parametrize("name", ["Front", "Path", "geodesic", "MeshFront", "MeshPath", "TriMesh", "grid sampling", "mesh sampling",
                                  "MeshMetric", "IsotropicMetric", "Vesselness", "VesselTree", "Embedding", "Flattening",
                                  "CanonicalForm"])  # fmt: skip
def test_results_print_in_one_short_line(results, name):
    text = repr(results[name])
    assert len(text) < 200 and "\n" not in text and str(results[name]) == text, text
    assert "array" not in text and "..." not in text


def test_the_reprs_summarise():
    front = geodesia.march(np.ones((40, 50)), [[0, 0], [3, 3]], labels=True, max_distance=10)
    assert repr(front) == f"Front(shape=(40, 50), seeds=2, method='fast_marching', stop='max_distance', accepted={front.accepted})"
    path = geodesia.minimal_path(np.ones((20, 30)), [[5, 2], [10, 15], [5, 25]], spacing=0.5)
    assert repr(path).startswith("Path(points=") and ", ndim=2, waypoints=3, length=" in repr(path)


def _tube(radius):
    """A bright straight tube along x, of the given radius (voxels, spacing 1)."""
    zz, yy, _ = np.mgrid[:32, :32, :48]
    return (np.hypot(zz - 16, yy - 16) <= radius).astype(float)


def test_a_trace_warns_where_the_radius_hits_the_largest_scale():
    ends = [[16, 16, 4], [16, 16, 43]]
    wide = metrics.vesselness(_tube(7.0), (1.0, 2.0))  # radii up to sqrt(2) * 2 = 2.83
    assert wide.radius_limit == pytest.approx(2 * np.sqrt(2))
    with pytest.warns(UserWarning, match=r"radii: (9\d|100)% of the path \(\d+ of \d+ points\) is at the largest scale.*2\.828"):
        path = geodesia.minimal_path(wide, ends)
    assert path.radii.max() == pytest.approx(wide.radius_limit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fits = geodesia.minimal_path(metrics.vesselness(_tube(3.0), (1.0, 2.0, 4.0)), ends)  # a vessel the scales cover
        assert fits.radii[5:-5].max() < 0.9 * 4 * np.sqrt(2)
        geodesia.minimal_path(metrics.vesselness(_tube(7.0), 2.0), ends)  # one scale: no radius measured, no limit


def test_cropped_legs_warn_too_and_the_limit_is_checked():
    tree = synthetic_vessel_tree((24, 40, 40), (1.0, 1.0, 1.0), n_branches=0, radius=(3.0, 3.0), seed=1)
    m = metrics.vesselness(tree.image, (0.5, 1.0))
    c = tree.centerlines[0]
    with pytest.warns(UserWarning, match="largest scale"):
        geodesia.minimal_path(m, [c[2], c[-2]], roi=4)  # legs march on crops of the metric
    assert m.with_radius(m.radius).radius_limit is None
    with pytest.raises(ValueError, match="limit"):
        m.with_radius(m.radius, limit=-1.0)


def test_from_volume_without_scikit_image_names_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "skimage", None)  # import skimage now raises ImportError
    monkeypatch.setitem(sys.modules, "skimage.measure", None)
    with pytest.raises(ImportError, match=r"TriMesh.from_volume needs scikit-image: pip install scikit-image"):
        geodesia.TriMesh.from_volume(np.ones((4, 4, 4), bool))

"""Descriptor distances, retrieval scores, re-ranking, textured metrics, meshes, the CLI,
and (when ../shared is there) a slice of the MPEG-7 development subset."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from geodesia import TriMesh, shapes

from .cases import blob, figure, tripod

MPEG7 = Path(__file__).resolve().parents[2].parent / "shared" / "datasets" / "mpeg7_dev" / "images"


def test_histogram_distances_exact_values():
    a, b = np.array([0.5, 0.5, 0.0]), np.array([0.0, 0.5, 0.5])
    assert shapes.l1(a, b) == 1.0
    assert shapes.chi_square(a, b) == 0.5
    assert shapes.chi_square(a, a) == 0.0
    assert shapes.wasserstein_histograms(a, b) == 1.0  # half the mass moves two bins
    assert shapes.wasserstein_histograms([1, 0, 0], [0, 0, 1], bin_width=0.5) == 1.0
    q = np.linspace(0.05, 0.95, 10)
    assert shapes.wasserstein_1d(q, q + 0.3) == pytest.approx(0.3)
    np.testing.assert_allclose(shapes.chi_square(a, np.stack([a, b])), [0.0, 0.5])
    with pytest.raises(ValueError, match="non-negative"):
        shapes.chi_square([-1.0, 1.0], [0.5, 0.5])
    with pytest.raises(ValueError, match="b: last axis"):
        shapes.l1([1.0, 2.0], [1.0])


def test_bullseye_topk_and_precision_recall_on_a_known_matrix():
    x = np.array([0.0, 0.1, 0.2, 5.0, 5.1, 9.0])
    labels = ["a", "a", "b", "b", "b", "a"]
    D = np.abs(x[:, None] - x[None])
    # top 2 of each: 0:{0,1} 2 hits, 1:{1,0} 2, 2:{2,1} 1, 3:{3,4} 2, 4:{4,3} 2, 5:{5,4} 1 -> 10 / 18 pairs
    assert shapes.bullseye_score(D, labels, top=2) == pytest.approx(10 / 18)
    assert shapes.bullseye_score(D, labels) == pytest.approx(shapes.bullseye_score(D, labels, top=6))
    assert shapes.top_k_counts(D, labels, k=2).tolist() == [4, 0]  # rank 1: queries 0, 1, 3, 4; rank 2: none
    p, r = shapes.precision_recall(D, labels)
    assert p.shape == r.shape == (5,)
    assert r[-1] == 1.0 and p[-1] == pytest.approx(2 / 5)
    with pytest.raises(ValueError, match="labels: expected 6"):
        shapes.bullseye_score(D, labels[:3])
    with pytest.raises(ValueError, match="top: classes differ"):
        shapes.bullseye_score(D, ["a", "a", "b", "b", "b", "b"])


def test_rerank_separates_two_clusters_better():
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.normal(0, 1, 30), rng.normal(3, 1, 30)])
    labels = np.repeat([0, 1], 30)
    D = np.abs(x[:, None] - x[None])
    R = shapes.rerank(D, k=8)
    np.testing.assert_allclose(R, R.T)
    assert shapes.bullseye_score(R, labels, top=30) >= shapes.bullseye_score(D, labels, top=30)
    with pytest.raises(ValueError, match="k: expected an int"):
        shapes.rerank(D, k=60)


def test_distance_matrix_reports_progress_and_ranks_the_copies_first():
    masks = [figure(), figure(bend=30, angle=20), tripod(), tripod(angle=50, scale=0.7), blob(), blob(mirror=True, angle=80)]
    calls = []
    D = shapes.distance_matrix(masks, n_sources=48, area=2000, workers=2, progress=lambda d, t: calls.append((d, t)))
    assert calls[-1] == (12, 12) and all(t == 12 for _, t in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert shapes.bullseye_score(D, [0, 0, 1, 1, 2, 2], top=2) == 1.0


def test_texture_metric_lengthens_paths_that_cross_painted_lines():
    m = np.zeros((60, 60), bool)
    m[5:55, 5:55] = True
    img = np.zeros((60, 60))
    img[:, 29:31] = 1.0  # a painted stripe down the middle
    W = shapes.texture_cost(img, m, edge_weight=8.0)
    plain = shapes.shape_geodesics(m, 32, area=None)
    painted = shapes.shape_geodesics(m, 32, area=None, cost=W)
    left = plain.sources[:, 1] < 25
    right = plain.sources[:, 1] > 35
    ratio = (painted.inner[np.ix_(left, right)] * painted.scale) / (plain.inner[np.ix_(left, right)] * plain.scale)
    same = (painted.inner[np.ix_(left, left)] * painted.scale) / np.maximum(plain.inner[np.ix_(left, left)] * plain.scale, 1e-9)
    assert ratio.min() > 1.15  # every crossing pays the stripe's edges
    assert np.median(same[plain.inner[np.ix_(left, left)] > 0]) < 1.1
    with pytest.raises(ValueError, match="image: shape"):
        shapes.texture_cost(img[:10], m)


def test_mesh_statistics_are_invariant_to_a_rigid_motion_and_tell_shapes_apart():
    sphere = TriMesh.icosphere(3)
    c, s = np.cos(0.7), np.sin(0.7)
    turned = TriMesh(sphere.vertices @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T * 2.5, sphere.faces)
    cigar = TriMesh(sphere.vertices * [3.0, 1.0, 1.0], sphere.faces)
    a, b, e = (shapes.describe_mesh(m, 32, workers=2) for m in (sphere, turned, cigar))
    assert shapes.mesh_descriptor_distance(a, b) < 0.2 * shapes.mesh_descriptor_distance(a, e)
    assert shapes.mesh_descriptor_distance(a, b, kind="chi_square") < shapes.mesh_descriptor_distance(a, e, kind="chi_square")
    assert repr(a).startswith("MeshDescriptor(sources=32")


def test_reprs_are_one_line():
    g = shapes.shape_geodesics(figure(), 16, area=1000)
    for obj in (g, shapes.describe(g), shapes.normalize_mask(figure()), shapes.DescriptorWeights()):
        assert "\n" not in repr(obj)


def test_cli_writes_scores(tmp_path):
    folder = tmp_path / "shapes"
    folder.mkdir()
    for name, m in {
        "fig-1": figure(),
        "fig-2": figure(bend=30, angle=40),
        "tri-1": tripod(),
        "tri-2": tripod(mirror=True),
    }.items():
        Image.fromarray(m.astype(np.uint8) * 255).save(folder / f"{name}.png")
    out = tmp_path / "scores.csv"
    cmd = [sys.executable, "-m", "geodesia.cli", "-q", "shapes", str(folder), "--out", str(out), "--sources", "32",
           "--matrix", str(tmp_path / "D.npy")]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    assert "4 shapes, 2 classes, bull's-eye 100.00 % (top 4)" in r.stdout
    rows = out.read_text().splitlines()
    assert rows[0].startswith("file,class,nearest_1")
    assert rows[1].split(",")[:3] == ["fig-1.png", "fig", "fig-2.png"]
    assert np.load(tmp_path / "D.npy").shape == (4, 4)
    bad = subprocess.run([sys.executable, "-m", "geodesia.cli", "shapes", str(tmp_path / "none"), "--out", str(out)],
                         capture_output=True, text=True, timeout=120, check=False)  # fmt: skip
    assert bad.returncode == 2 and "not a folder" in bad.stderr


@pytest.mark.skipif(not MPEG7.is_dir(), reason="../shared/datasets/mpeg7_dev is absent (a fresh clone)")
def test_mpeg7_slice_retrieval():
    """4 classes x 6 silhouettes of the development subset: the bull's-eye over the 12
    nearest. The full 700-shape score is in benchmarks/RESULTS_shapes.md."""
    classes = ("Bone", "apple", "camel", "fork")
    files = [MPEG7 / f"{c}-{k}.gif" for c in classes for k in range(1, 7)]
    masks = [np.asarray(Image.open(f).convert("L")) > 127 for f in files]
    D = shapes.distance_matrix(masks, n_sources=48, area=2500, workers=2)
    score = shapes.bullseye_score(D, np.repeat(np.arange(4), 6), top=12)
    assert score > 0.9, score  # measured: 1.0

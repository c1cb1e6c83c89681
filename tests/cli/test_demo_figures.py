"""The demo's figures (issue 17): labelled (title, colour bar or legend, seeds, scale bar),
the Voronoi regions drawn, and both seeds on vessels of the 2-D sample."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from geodesia import metrics
from geodesia.cli import _figures as fig
from geodesia.cli import demo
from geodesia.data import load_sample
from geodesia.eikonal import march

TOP, LEFT = 26, 8  # where fig.figure pastes the map: under the title, after the padding


@pytest.fixture(scope="module")
def sample():
    """The 2-D sample, its demo cost and the two seeds' fast marching (as ``geodesia demo``)."""
    image = load_sample("vessels2d")
    seeds = np.array(demo.SEEDS_2D)
    front = march(metrics.vesselness(image, sigmas=demo.SIGMAS_2D, bright=True), seeds, labels=True)
    return image, seeds, front


def _map_part(picture: Image.Image, shape: tuple[int, int], zoom: int) -> np.ndarray:
    """The map inside a figure, one RGB value per sample (the centre of its zoomed cell)."""
    rgb = np.asarray(picture.convert("RGB"))
    rows = TOP + zoom * np.arange(shape[0]) + zoom // 2
    cols = LEFT + zoom * np.arange(shape[1]) + zoom // 2
    return rgb[np.ix_(rows, cols)].astype(int)


def test_both_seeds_lie_on_bright_vessels(sample):
    image, seeds, _ = sample
    response = metrics.vesselness_filter(image, demo.SIGMAS_2D, bright=True).response
    for y, x in seeds.astype(int):
        assert image[y, x] > np.percentile(image, 95)  # the old second seed (250, 128) read 0.23, the median 0.29
        assert response[y, x] > 0.3 * response.max()


def test_labels_figure_shows_the_two_regions_and_the_seeds(sample):
    image, seeds, front = sample
    pic = demo.labels_figure(front.labels, image, seeds)
    z = demo.ZOOM_2D
    assert pic.width >= 256 * z + 2 * LEFT and pic.height > TOP + 256 * z + 2 * 20  # the map, then a two-line legend
    rgb = _map_part(pic, image.shape, z)
    bluish = rgb[..., 2] > rgb[..., 0]  # region 1 is blue, region 2 orange (blended over grey)
    shown = np.where(bluish, 0, 1)
    assert {0.2 < (front.labels == k).mean() < 0.8 for k in (0, 1)} == {True}  # two real regions
    assert (shown == front.labels).mean() > 0.97  # borders and seed markers are the rest
    for y, x in seeds:  # white discs on the seeds
        cx, cy = int(LEFT + (x + 0.5) * z), int(TOP + (y + 0.5) * z)
        assert pic.getpixel((cx, cy)) == (255, 255, 255)
    assert front.labels[tuple(seeds[0].astype(int))] != front.labels[tuple(seeds[1].astype(int))]
    legend = np.asarray(pic)[TOP + 256 * z + 8 :, LEFT : LEFT + 14]  # the swatches, one per region
    for colour in demo.REGION_COLOURS:
        assert (legend == colour).all(axis=-1).sum() > 100


def test_distance_figure_has_a_colour_bar_from_zero_to_the_largest_distance(sample):
    image, seeds, front = sample
    pic = demo.distance_figure(front.distance, front.labels, image, seeds)
    z = demo.ZOOM_2D
    rgb = np.asarray(pic)
    bar_top = TOP + 256 * z + 8
    ramp = rgb[bar_top + 7, LEFT + 1 : LEFT + 256 * z - 1].astype(int)  # the bar's middle row, inside its outline
    lo, hi = demo._distance_colours(np.array([0.0, 1.0]))
    assert np.abs(ramp[0] - lo).max() <= 8 and np.abs(ramp[-1] - hi).max() <= 8
    assert np.linalg.norm(np.diff(ramp, axis=0), axis=1).max() < 20  # a smooth ramp, no labels painted over it
    cyan = (_map_part(pic, image.shape, z) == (0, 255, 255)).all(axis=-1)
    np.testing.assert_array_equal(cyan, fig.boundary(front.labels))  # the Voronoi border, nothing else cyan


def test_trace_figure_draws_traces_points_and_a_scale_bar():
    vol = np.zeros((4, 30, 40))
    vol[:, 10, 5:35] = 1.0
    trace = np.stack([np.full(31, 2.0), np.full(31, 10.0), np.arange(5.0, 36.0)], axis=1)
    clicks = [[trace[0], trace[-1]]]
    pic = demo.trace_figure(vol, (1.5, 1.0, 1.0), [trace], clicks)
    z = demo.ZOOM_3D
    rgb = np.asarray(pic)
    assert pic.width >= 40 * z + 2 * LEFT and pic.height > TOP + 30 * z + 40
    assert tuple(rgb[TOP + int(10.5 * z), LEFT + int(20.5 * z)]) == (255, 80, 40)  # the trace, red
    for y, x in ((10, 5), (10, 35)):
        assert tuple(rgb[TOP + int((y + 0.5) * z), LEFT + int((x + 0.5) * z)]) == (255, 255, 255)  # the clicks
    # 20 mm at 1 mm per voxel and 4 px per voxel: an 80 px bar from x = 10 near the bottom
    row = rgb[TOP + 30 * z - 12, LEFT : LEFT + 40 * z]
    white = np.flatnonzero((row == 255).all(axis=-1))
    assert white.min() <= 11 and abs(white.max() - (10 + 20 * z)) <= 2


def test_figure_helpers():
    labels = np.zeros((4, 5), dtype=int)
    labels[:, 3:] = 1
    edge = fig.boundary(labels)
    assert edge[:, 2].all() and edge.sum() == 4
    bar = fig.colour_bar(200, 0.0, 8000.0, "distance (px)", fig.grey)
    assert bar.size[0] == 200
    ramp = np.asarray(bar)[7, 1:-1, 0].astype(int)
    assert ramp[0] <= 2 and ramp[-1] >= 253 and (np.diff(ramp) >= 0).all()
    np.testing.assert_allclose(fig._ticks(0.0, 8000.0), [0, 2000, 4000, 6000, 8000])
    np.testing.assert_allclose(fig._ticks(0.0, 1.0), [0, 0.2, 0.4, 0.6, 0.8, 1.0])
    assert fig.legend(100, [((1, 2, 3), "a"), ((4, 5, 6), "b")]).size == (100, 44)
    out = fig.figure(Image.new("RGB", (50, 40), "red"), "t", Image.new("RGB", (50, 10), "blue"))
    assert out.size == (50 + 2 * LEFT, TOP + 40 + 8 + 10 + 8)
    assert out.getpixel((LEFT, TOP)) == (255, 0, 0) and out.getpixel((LEFT, TOP + 48)) == (0, 0, 255)

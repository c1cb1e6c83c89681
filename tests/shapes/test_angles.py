"""The inner-distance shape context's angles (shapes.angle_histograms): in a convex shape the
shortest path is the straight segment, so the inner angle is the chord's angle against the
contour's tangent; histograms are normalised, mirrors map onto the mirrored histograms."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import shapes
from geodesia.shapes.descriptors import _inner_angles  # noqa: PLC2701 - the module's own helper under test


def _disk_and_geo(n: int = 48):
    r, c = np.mgrid[:90, :90]
    disk = np.hypot(r - 44.5, c - 44.5) < 38
    return disk, shapes.shape_geodesics(disk, n, area=None)


def test_inner_angles_of_a_convex_shape_are_the_chords():
    _, geo = _disk_and_geo()
    theta = _inner_angles(geo)
    p = geo.sources.astype(float)
    t = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    chord = p[None, :, :] - p[:, None, :]  # i -> j
    want = np.mod(np.arctan2(t[:, None, 0] * chord[..., 1] - t[:, None, 1] * chord[..., 0],
                             t[:, None, 0] * chord[..., 0] + t[:, None, 1] * chord[..., 1]), 2 * np.pi)  # fmt: skip
    far = np.hypot(chord[..., 0], chord[..., 1]) > 8  # not the pixel-level neighbours
    err = np.abs(np.angle(np.exp(1j * (theta - want))))[far]
    # measured: median 0.45 degrees, 95 % under 8.0 (the least-squares gradient on pixels)
    assert np.degrees(np.median(err)) < 0.65 and np.degrees(np.quantile(err, 0.95)) < 11.0


def test_histograms_are_normalised_and_a_mirror_gives_the_mirrored_histograms():
    disk, geo = _disk_and_geo()
    h, hm = shapes.angle_histograms(geo, 6, 12)
    assert h.shape == (48, 72) and np.allclose(h.sum(axis=1), 1) and np.allclose(hm.sum(axis=1), 1)
    blob = np.zeros((80, 100), bool)
    blob[10:70, 15:45] = True
    blob[30:50, 45:90] = True  # an L-ish, non-convex shape
    g1 = shapes.shape_geodesics(blob, 60, area=None)
    g2 = shapes.shape_geodesics(blob[:, ::-1].copy(), 60, area=None)
    back = g2.sources.astype(float)
    back[:, 1] = blob.shape[1] - 1 - back[:, 1]  # the mirror's samples, mirrored back
    match = np.array([np.argmin(np.linalg.norm(g1.sources - q, axis=1)) for q in back])
    assert np.all(np.diff(match)[np.abs(np.diff(match)) < 30] <= 0)  # the mirror runs the other way
    a, b = shapes.angle_histograms(g1, 6, 12), shapes.angle_histograms(g2, 6, 12)
    mirrored = a[1][::-1]  # row i of a[1] is sample k-1-i: back in the original's order
    l1 = np.abs(mirrored[match] - b[0]).sum(axis=1).mean()
    plain = np.abs(a[0][match] - b[0]).sum(axis=1).mean()
    # measured: 0.24 (the angles' pixel noise; rows sum to 1, so L1 <= 2) against 1.13 unmirrored
    assert l1 < 0.35 and plain > 0.8, (l1, plain)


@pytest.mark.parametrize("kw,name", [({"angle_bins": 7}, "angle_bins"), ({"distance_bins": 0}, "distance_bins"),
                                     ({"distance_range": (2.0, 1.0)}, "distance_range")])  # fmt: skip
def test_bad_bins_name_themselves(kw, name):
    _, geo = _disk_and_geo(16)
    with pytest.raises(ValueError, match=name):
        shapes.angle_histograms(geo, **kw)


def test_describe_refuses_weights_over_one():
    with pytest.raises(ValueError, match="pixel_weight, angle_weight"):
        shapes.describe(_disk_and_geo(16)[1], pixel_weight=0.8, angle_weight=0.3)

"""The vesselness defaults (issue 17, chosen in benchmarks/bench_trace_defaults.py on the HRF
fundus photographs and the CT: RESULTS_trace_defaults.md): one set for the library, the table
of metric kinds, the command line and the napari plugin; the scales of vessel radii 1 to 8
(physical units) in 2-D and 3-D alike."""

from __future__ import annotations

import inspect
import warnings

import numpy as np
import pytest

import geodesia
from geodesia import metrics
from geodesia.cli._parser import build_parser
from geodesia.cli.commands import metric_options
from geodesia.cli.inputs import kind_options


def test_one_set_of_defaults_for_the_library_the_table_and_the_cli():
    assert metrics.DEFAULT_RADII == (1.0, 2.0, 4.0, 8.0)  # scales (1, 2, 4) in 2-D and 3-D before the benchmark
    assert metrics.default_sigmas(2) == (1.0, 2.0, 4.0, 8.0)
    np.testing.assert_allclose(metrics.default_sigmas(3), np.array([1, 2, 4, 8]) / np.sqrt(2))  # radius = sqrt(2) sigma
    with pytest.raises(ValueError, match="ndim"):
        metrics.default_sigmas(4)
    entry = metrics.METRIC_KINDS["vesselness"].options
    for func in (metrics.vesselness, metrics.vesselness_filter):
        assert inspect.signature(func).parameters["sigmas"].default is None
    params = inspect.signature(metrics.vesselness).parameters
    assert entry == {"sigmas": None, "bright": True, "p": params["p"].default, "eps": params["eps"].default}
    assert (entry["p"], entry["eps"]) == (1.0, 1e-2)  # the benchmark kept them: contrast (1 / eps)**p = 100
    args = build_parser().parse_args(["trace", "in.tif", "--points", "1,2", "3,4", "-o", "out.swc"])
    resolved = kind_options(args.kind, metric_options(args))  # what `geodesia trace` builds
    assert args.kind == "vesselness" and resolved == entry


@pytest.mark.parametrize("ndim", [2, 3])
def test_no_sigmas_means_the_default_radii_scales(ndim):
    img = _bar(3.0, (24, 40)) if ndim == 2 else np.broadcast_to(_bar(3.0, (24, 40))[None], (20, 24, 40)).copy()
    a, b = metrics.vesselness(img), metrics.vesselness(img, metrics.default_sigmas(ndim))
    assert np.array_equal(a.cost, b.cost) and np.array_equal(a.radius, b.radius)
    assert a.radius_limit == pytest.approx(8.0)  # the largest default radius, whatever the dimension
    v = metrics.vesselness_filter(img)
    assert np.array_equal(v.radius, metrics.vesselness_filter(img, metrics.default_sigmas(ndim)).radius)
    m = metrics.from_name("vesselness", img)
    assert np.array_equal(m.cost, a.cost)


def test_the_plugin_uses_the_same_defaults():
    plugin = pytest.importorskip("napari_geodesia._metrics")
    kind, options = plugin.MetricSpec().options()
    assert kind == "vesselness" and options == {"sigmas": None, "bright": True, "p": None, "eps": None}  # from_name's
    assert plugin.MetricSpec(sigmas="  ").sigmas is None and plugin.MetricSpec("gradient").options()[1]["sigma"] is None
    img = _bar(half_width=3.0)
    a = plugin.MetricSpec().compute(img, (1.0, 1.0))
    b = metrics.vesselness(img)
    assert np.array_equal(a.cost, b.cost) and np.array_equal(a.radius, b.radius)


def _bar(half_width: float, shape: tuple[int, int] = (64, 120)) -> np.ndarray:
    """A bright horizontal bar (solid, smoothed edges) on a dark background."""
    yy = np.arange(shape[0])[:, None] - shape[0] / 2
    return np.broadcast_to(1.0 / (1.0 + np.exp((np.abs(yy) - half_width) / 0.5)), shape).copy()


def _trace(metric: geodesia.IsotropicMetric) -> tuple[geodesia.Path, list[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        path = geodesia.minimal_path(metric, [[32, 10], [32, 110]])
    return path, [str(w.message) for w in caught if "largest scale" in str(w.message)]


def test_default_scales_tell_a_5_px_vessel_that_the_old_ones_clamped():
    # HRF's median vessel radius is 3-4 px, its 90th percentile 8-10 px. Octave-spaced scales
    # measure radii up to about 0.7 x the largest one (the parabola needs a scale above the
    # best): (1, 2, 4, 8) reads 5.4 here (measured), (1, 2, 4) reads 4 whatever the width.
    img = _bar(half_width=5.0)
    path, clamped = _trace(metrics.vesselness(img))
    assert not clamped
    assert abs(np.median(path.radii) - 5.0) < 0.75
    old, clamped = _trace(metrics.vesselness(img, (1.0, 2.0, 4.0)))
    assert clamped and "100%" in clamped[0]
    np.testing.assert_allclose(old.radii, 4.0)

"""The widgets' metric fields start at the library's defaults (the table of metric kinds the
command line uses too: geodesia.metrics.METRIC_KINDS), and choosing a metric gives its p."""

from __future__ import annotations

import pytest

from conftest import plugin_widget
from geodesia import metrics

pytestmark = pytest.mark.viewer


def test_fields_start_at_the_tables_defaults(make_napari_viewer):
    from napari_geodesia._common import DEFAULT_SCALES

    viewer = make_napari_viewer()
    trace = plugin_widget(viewer, "Trace vessels").fields
    assert trace.metric.value == "vesselness" and trace.sigmas.value == ""  # empty: the defaults
    assert trace.sigmas.native.placeholderText() == DEFAULT_SCALES == "default: radii 1, 2, 4, 8"
    assert trace.p.value == metrics.METRIC_KINDS["vesselness"].options["p"]
    kind, options = trace.spec().options()
    assert kind == "vesselness" and options == {"sigmas": None, "bright": True, "p": 1.0, "eps": None}
    segment = plugin_widget(viewer, "Geodesic segmentation").fields
    assert segment.metric.value == "intensity" and segment.p.value == metrics.METRIC_KINDS["intensity"].options["p"]


def test_choosing_a_metric_sets_its_default_p(make_napari_viewer):
    fields = plugin_widget(make_napari_viewer(), "Trace vessels").fields
    fields.p.value = 3.0
    for label, kind in (("background removal", "background"), ("vesselness", "vesselness")):
        fields.metric.value = label
        assert fields.p.value == metrics.METRIC_KINDS[kind].options["p"]
    fields.p.value = 2.5  # set after choosing: kept
    assert fields.spec().p == 2.5

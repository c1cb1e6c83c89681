"""geodesia.metrics.from_name: one table of metric kinds, the same metric as each builder,
clear errors, and the command line and the napari plugin resolving a name alike."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import metrics
from geodesia.cli import commands
from geodesia.cli._errors import UsageError
from geodesia.cli._parser import METRICS, build_parser
from geodesia.cli.defaults import DEFAULT_METRIC
from geodesia.cli.inputs import METRIC_FLAGS, build_metric
from geodesia.io import Image
from geodesia.metrics import METRIC_KINDS, from_name

SPACING = (0.5, 0.8)
ORIGIN = (-3.0, 12.0)
METRIC_KEYS_SET = set(commands.METRIC_KEYS)


@pytest.fixture(scope="module")
def img():
    yy, xx = np.mgrid[:36, :40]
    bar = np.exp(-((xx - 20 - 0.3 * (yy - 18)) ** 2) / 6.0)  # an oblique bright vessel
    return bar + 0.05 * np.random.default_rng(3).random(bar.shape)


def _direct(kind, img, **geometry):
    """Each kind's builder called directly, with the table's defaults written out."""
    if kind == "intensity":
        return metrics.intensity_cost(img, "max", p=1.0, eps=1e-3, **geometry)
    if kind == "gradient":
        return metrics.gradient_cost(img, 1.0, p=1.0, eps=1e-2, **geometry)
    if kind == "edges":
        return metrics.gradient_cost(img, 1.0, p=-1.0, eps=1e-2, **geometry)
    if kind == "background":
        return metrics.background_removal_cost(img, 1.0, bright=True, p=1.0, eps=1e-2, **geometry)
    if kind == "vesselness":
        # 2-D: the scales of vessel radii 1-8 since the HRF benchmark (benchmarks/RESULTS_trace_defaults.md); (1, 2, 4) before
        return metrics.vesselness(img, (1.0, 2.0, 4.0, 8.0), bright=True, p=1.0, eps=1e-2, **geometry)
    if kind == "structure-tensor":
        return metrics.structure_tensor_metric(img, 1.0, 3.0, alpha=10.0, **geometry)
    assert kind == "image"
    return metrics.IsotropicMetric(img, **geometry)


def _same(a, b) -> bool:
    if type(a) is not type(b) or a.spacing != b.spacing or a.grid.origin != b.grid.origin:
        return False
    if isinstance(a, metrics.RiemannianMetric):
        return np.array_equal(a.tensors, b.tensors)
    return np.array_equal(a.cost, b.cost) and (a.radius is None) == (b.radius is None) and (
        a.radius is None or np.array_equal(a.radius, b.radius)
    )


def test_the_table():
    assert list(METRIC_KINDS) == ["intensity", "gradient", "edges", "background", "vesselness", "structure-tensor", "image"]
    assert [k for k, e in METRIC_KINDS.items() if e.riemannian] == ["structure-tensor"]
    assert all(e.name == k and e.summary for k, e in METRIC_KINDS.items())
    assert "edge-avoiding" in METRIC_KINDS["gradient"].summary and "edge-following" in METRIC_KINDS["edges"].summary


@pytest.mark.parametrize("kind", list(METRIC_KINDS))
def test_every_kind_is_its_builder_with_geometry_carried(kind, img):
    m = from_name(kind, img, spacing=SPACING, origin=ORIGIN)
    assert _same(m, _direct(kind, img, spacing=SPACING, origin=ORIGIN))
    assert m.spacing == SPACING and m.grid.origin == ORIGIN
    plain = from_name(kind, img)
    assert plain.spacing == (1.0, 1.0) and _same(plain, _direct(kind, img))


def test_options_reach_the_builders(img):
    geo = {"spacing": SPACING, "origin": ORIGIN}
    cases = [
        (("intensity", {"bright": False, "p": 2.0, "eps": 0.1}), metrics.intensity_cost(img, "min", p=2.0, eps=0.1, **geo)),
        (("intensity", {"target": 0.5, "bright": False}), metrics.intensity_cost(img, 0.5, **geo)),
        (("gradient", {"sigma": 2.0, "p": 1.5, "eps": 0.05}), metrics.gradient_cost(img, 2.0, p=1.5, eps=0.05, **geo)),
        (("edges", {"sigma": 2.0, "p": 1.5}), metrics.gradient_cost(img, 2.0, p=-1.5, **geo)),
        (("background", {"sigma": 3.0, "bright": False}), metrics.background_removal_cost(img, 3.0, bright=False, **geo)),
        (("vesselness", {"sigmas": [1.5, 3.0], "p": 2.0}), metrics.vesselness(img, [1.5, 3.0], p=2.0, **geo)),
        (("structure-tensor", {"sigma": 1.5, "rho": 2.0, "alpha": 5.0}),
         metrics.structure_tensor_metric(img, 1.5, 2.0, alpha=5.0, **geo)),
    ]  # fmt: skip
    for (kind, options), expected in cases:
        assert _same(from_name(kind, img, **geo, **options), expected), (kind, options)
    # None means the default (the front-ends pass unset fields as None)
    assert _same(from_name("gradient", img, eps=None, sigma=None), _direct("gradient", img))


def test_gradient_avoids_edges_and_edges_follows_them():
    img = np.zeros((20, 20))
    img[:, 10:] = 1.0
    stop, follow = from_name("gradient", img), from_name("edges", img)
    assert stop.cost[5, 10] > stop.cost[5, 2] and follow.cost[5, 10] < follow.cost[5, 2]


def test_progress_ends_at_one(img):
    for kind in METRIC_KINDS:
        seen = []
        from_name(kind, img, progress=seen.append)
        assert seen and seen[-1] == 1.0 and all(0.0 <= f <= 1.0 for f in seen), kind
    with pytest.raises(TypeError, match="progress"):
        from_name("gradient", img, progress=3)


def test_errors_name_the_culprit(img):
    with pytest.raises(ValueError, match=r"unknown kind 'nope'; known kinds: intensity, gradient, edges, .*image"):
        from_name("nope", img)
    with pytest.raises(TypeError, match="kind: expected a metric name"):
        from_name(3, img)
    with pytest.raises(TypeError, match=r"metric 'gradient': unknown option 'rho'; it takes sigma, p, eps"):
        from_name("gradient", img, rho=3.0)
    with pytest.raises(TypeError, match=r"unknown options 'sigma', 'foo'; it takes no options"):
        from_name("image", img, sigma=1.0, foo=2)
    with pytest.raises(TypeError, match="unknown option 'sigma'"):
        from_name("vesselness", img, sigma=1.0)  # vesselness takes sigmas, not sigma
    with pytest.raises(ValueError, match=r"p: 'gradient' takes a positive exponent, got -1.0; kind 'edges' follows edges"):
        from_name("gradient", img, p=-1.0)
    with pytest.raises(ValueError, match=r"p: 'edges' takes a positive exponent"):
        from_name("edges", img, p=0)
    with pytest.raises(TypeError, match="bright: expected a bool"):
        from_name("intensity", img, bright="yes")
    with pytest.raises(ValueError, match="sigma"):
        from_name("background", img, sigma=-1.0)


def test_cli_choices_and_flags_follow_the_table():
    assert METRICS == tuple(METRIC_KINDS)
    assert commands.METRIC_KEYS == ("kind", *METRIC_FLAGS)
    options = {o for e in METRIC_KINDS.values() for o in e.options}
    assert set(METRIC_FLAGS.values()) == options  # every option has its flag, and no flag is orphaned
    parser = build_parser()
    for cmd in ("metric", "distance", "trace", "segment", "batch"):
        extra = ["--task", "metric"] if cmd == "batch" else []
        args = parser.parse_args([cmd, "in.tif", "-o", "out", *extra])
        assert {k for k in vars(args) if k in METRIC_KEYS_SET} == METRIC_KEYS_SET, cmd
        assert args.kind == (None if cmd == "batch" else DEFAULT_METRIC[cmd]), cmd  # batch: its task's
    defaults = parser.parse_args(["metric", "in.tif", "-o", "out"])
    # no --sigmas: the library's default scales (those of vessel radii 1-8 per dimension); a list before issue 17
    assert defaults.sigmas is None and METRIC_KINDS["vesselness"].options["sigmas"] is None
    assert (defaults.sigma, defaults.rho, defaults.alpha, defaults.power) == (1.0, 3.0, 10.0, 1.0)


def _cli_defaults(**flags) -> dict:
    args = build_parser().parse_args(["metric", "in.tif", "-o", "out"])
    return commands.metric_options(args) | flags


@pytest.mark.parametrize("kind", list(METRIC_KINDS))
def test_cli_build_metric_is_from_name(kind, img):
    image = Image(img, SPACING, ORIGIN)
    assert _same(build_metric(image, _cli_defaults(kind=kind)), from_name(kind, img, spacing=SPACING, origin=ORIGIN))


def test_cli_flags_map_onto_options(img):
    image = Image(img, SPACING, ORIGIN)
    geo = {"spacing": SPACING, "origin": ORIGIN}
    m = build_metric(image, _cli_defaults(kind="intensity", dark=True, power=2.0, eps=0.1))
    assert _same(m, from_name("intensity", img, bright=False, p=2.0, eps=0.1, **geo))
    m = build_metric(image, _cli_defaults(kind="intensity", target="0.25"))
    assert _same(m, from_name("intensity", img, target=0.25, **geo))
    m = build_metric(image, _cli_defaults(kind="vesselness", sigmas="1.5, 3", dark=True))
    assert _same(m, from_name("vesselness", img, sigmas=[1.5, 3.0], bright=False, **geo))
    with pytest.raises(UsageError, match="--target: expected a number"):
        build_metric(image, _cli_defaults(kind="intensity", target="bright"))
    with pytest.raises(UsageError, match="--metric: unknown kind 'nope'; known kinds: intensity"):
        build_metric(image, _cli_defaults(kind="nope"))


# The napari plugin's model is pure Python (no napari, no Qt); skip where it is not installed.
plugin = pytest.importorskip("napari_geodesia._metrics")


def test_plugin_offers_the_tables_isotropic_kinds():
    assert set(plugin.KIND_BY_LABEL.values()) == {k for k, e in METRIC_KINDS.items() if not e.riemannian} - {"image"}
    assert plugin.METRIC_NAMES == tuple(plugin.KIND_BY_LABEL)
    assert plugin.KIND_BY_LABEL["background removal"] == "background"
    assert plugin.KIND_BY_LABEL["gradient"] == "gradient" and plugin.KIND_BY_LABEL["edges"] == "edges"


@pytest.mark.parametrize(
    ("label", "fields", "cli"),
    [
        ("intensity", {"bright": False, "p": 2.0}, {"kind": "intensity", "dark": True, "power": 2.0}),
        ("gradient", {"sigmas": (2.0,), "p": 1.5}, {"kind": "gradient", "sigma": 2.0, "power": 1.5}),
        ("edges", {"sigmas": (2.0,), "p": 1.5}, {"kind": "edges", "sigma": 2.0, "power": 1.5}),
        ("background removal", {"sigmas": (3.0,), "bright": False}, {"kind": "background", "sigma": 3.0, "dark": True}),
        ("vesselness", {"sigmas": (1.0, 2.0)}, {"kind": "vesselness", "sigmas": "1,2"}),
    ],
)
def test_cli_and_plugin_resolve_a_name_to_the_same_metric(label, fields, cli, img):
    from_plugin = plugin.MetricSpec(label, **fields).compute(img, SPACING, ORIGIN)
    from_cli = build_metric(Image(img, SPACING, ORIGIN), _cli_defaults(**cli))
    assert _same(from_plugin, from_cli)


def test_gradient_means_edge_avoiding_in_the_plugin_too(img):
    spec = plugin.MetricSpec("gradient", sigmas=(1.0,))
    assert _same(spec.compute(img, SPACING), metrics.gradient_cost(img, 1.0, p=1.0, spacing=SPACING))
    assert _same(plugin.MetricSpec("edges", sigmas=(1.0,)).compute(img, SPACING), metrics.gradient_cost(img, 1.0, p=-1.0, spacing=SPACING))

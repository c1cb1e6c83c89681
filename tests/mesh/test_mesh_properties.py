"""Property tests (hypothesis): random, mostly invalid meshes and arguments only work or
raise ValueError / TypeError naming the argument; valid input keeps the scheme's invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import geodesia
from geodesia import MeshMetric, State, TriMesh

SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, 1e300, -1e-300, 5e-324, 1.0, 2.5]
floats = st.one_of(st.sampled_from(SPECIAL), st.floats(-3, 3), st.floats(allow_nan=True, allow_infinity=True, width=64))
ARGS = ("vertices", "faces", "seeds", "targets", "cost", "tensors", "mask", "seed_values", "max_distance")


def names_an_argument(exc: Exception) -> bool:
    return str(exc).split(":", 1)[0].strip() in ARGS or "cost, tensors" in str(exc)


@st.composite
def meshes(draw):
    n = draw(st.integers(0, 9))
    vdtype = draw(st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.complex128]))
    vshape = draw(st.sampled_from([(n, 3), (n, 2), (n,), (n, 3, 1)]))
    if vdtype is np.bool_:
        vertices = draw(hnp.arrays(vdtype, vshape))
    elif vdtype is np.complex128:
        vertices = np.zeros(vshape, dtype=vdtype)
    elif vdtype is np.int64:
        vertices = draw(hnp.arrays(np.int64, vshape, elements=st.integers(-5, 5)))
    else:
        with np.errstate(over="ignore"):
            vertices = draw(hnp.arrays(np.float64, vshape, elements=floats)).astype(vdtype)
    m = draw(st.integers(0, 8))
    fdtype = draw(st.sampled_from([np.int64, np.int32, np.uint8, np.float64, np.bool_]))
    fshape = draw(st.sampled_from([(m, 3), (m, 4), (m,)]))
    faces = draw(hnp.arrays(np.int64, fshape, elements=st.integers(-2, 11))).astype(fdtype)
    return vertices, faces


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(meshes(), st.booleans())
def test_random_meshes_only_raise_named_errors(mesh, repair):
    vertices, faces = mesh
    try:
        m = TriMesh(vertices, faces, repair=repair)
    except (ValueError, TypeError) as exc:
        assert names_an_argument(exc), str(exc)
        return
    assert m.n_faces >= 1 and np.isfinite(m.face_areas).all() and (m.face_areas > 0).all()
    front = geodesia.march(m, int(m.faces[0, 0]))
    assert front.distance[m.faces[0, 0]] == 0
    assert np.all((front.state == State.ACCEPTED) == np.isfinite(front.distance))


SPHERE = TriMesh.icosphere(2)
index_like = st.one_of(
    st.integers(-200, 300),
    st.lists(st.integers(-5, 200), max_size=4),
    st.sampled_from([1.5, "a", None, [0.5, 1], True, np.array([1, 2], dtype=np.uint8), np.ones(162, bool),
                     np.zeros(162, bool), np.ones(5, bool), [[0, 1]], [], np.nan]),
)


@settings(max_examples=300, deadline=None)
@given(
    seeds=index_like,
    targets=st.one_of(st.none(), index_like),
    seed_values=st.one_of(st.none(), floats, st.lists(floats, max_size=3)),
    max_distance=st.one_of(floats, st.sampled_from(["x", None, [1.0]])),
    cost=st.one_of(st.none(), floats, hnp.arrays(np.float64, st.sampled_from([(320,), (319,), (320, 1)]), elements=floats)),
    mask=st.one_of(st.none(), hnp.arrays(np.bool_, st.sampled_from([(162,), (161,)])), st.just(np.zeros(162))),
    labels=st.booleans(),
    method=st.sampled_from(["fast_marching", "iterative"]),
)
def test_random_arguments_only_raise_named_errors(seeds, targets, seed_values, max_distance, cost, mask, labels, method):
    try:
        metric = SPHERE if cost is None else MeshMetric(SPHERE, cost=cost)
        front = geodesia.march(metric, seeds, targets=targets, seed_values=seed_values, max_distance=max_distance,
                               mask=mask, labels=labels, method=method, max_sweeps=30)
    except (ValueError, TypeError) as exc:
        assert names_an_argument(exc) or str(exc).startswith(("seeds[", "order", "method")), str(exc)
        return
    reached = front.state == State.ACCEPTED
    assert np.isfinite(front.distance[reached]).all()
    assert np.isinf(front.distance[~reached]).all()
    assert not np.isnan(front.distance).any()
    if labels:
        assert ((front.labels >= 0) == reached).all()


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), amount=st.floats(0.0, 0.45))
def test_perturbed_spheres_keep_the_invariants(seed, amount):
    """Valid random meshes: every vertex reached, 0 at the seed, the triangle inequality
    along edges, and fast marching equal to the fixed point of its own update."""
    rng = np.random.default_rng(seed)
    base = TriMesh.icosphere(2)
    v = base.vertices + amount * 0.3 * rng.normal(size=base.vertices.shape)
    try:
        mesh = TriMesh(v, base.faces)
    except ValueError:
        return  # a face collapsed
    s = int(rng.integers(mesh.n_vertices))
    front = geodesia.march(mesh, s, factoring=False)
    d = front.distance
    assert d[s] == 0 and np.isfinite(d).all()
    e = mesh.edges
    assert (np.abs(d[e[:, 0]] - d[e[:, 1]]) <= mesh.edge_lengths * (1 + 1e-9) + 1e-12).all()
    it = geodesia.march(mesh, s, factoring=False, method="iterative", max_sweeps=500)
    assert it.stop == "complete"
    assert np.abs(it.distance - d).max() < 1e-8 * (1 + d.max())


def test_fixed_example_regressions():
    with pytest.raises(ValueError, match="seeds"):
        geodesia.march(SPHERE, np.array([], dtype=np.int64))
    with pytest.raises(TypeError, match="seeds"):
        geodesia.march(SPHERE, None)

"""The closed-form validation of tensor fields (geodesia/grid/spd.py) gives the verdicts, counts,
first indices and messages of the eigen-decomposition of every tensor, the check it replaced."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import RiemannianMetric
from geodesia.grid import spd


def where(i: int, lead: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(int(k) for k in np.unravel_index(i, lead))


def eigvalsh_check(name, flat, lead, max_anisotropy=np.inf):
    """The previous check: numpy.linalg.eigvalsh on every tensor."""
    bad = ~np.all(np.isfinite(flat), axis=(1, 2))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: {int(bad.sum())} tensor(s) have non-finite entries, the first at {where(i, lead)}")
    scale = np.abs(flat).max(axis=(1, 2))
    asym = np.abs(flat - flat.transpose(0, 2, 1)).max(axis=(1, 2)) > 1e-10 * np.maximum(scale, 1e-300)
    if asym.any():
        i = int(np.flatnonzero(asym)[0])
        raise ValueError(f"{name}: {int(asym.sum())} tensor(s) are not symmetric, the first at {where(i, lead)}")
    ev = np.linalg.eigvalsh(0.5 * (flat + flat.transpose(0, 2, 1)))
    notpd = ~(ev[:, 0] > 0)
    if notpd.any():
        i = int(np.flatnonzero(notpd)[0])
        raise ValueError(
            f"{name}: {int(notpd.sum())} tensor(s) are not positive definite, the first at "
            f"{where(i, lead)} (eigenvalues {ev[i].tolist()})"
        )
    kappa = np.sqrt(ev[:, -1] / ev[:, 0])
    over = kappa > max_anisotropy
    if over.any():
        i = int(np.flatnonzero(over)[0])
        raise ValueError(
            f"{name}: {int(over.sum())} tensor(s) exceed the anisotropy bound {max_anisotropy:g} "
            f"(sqrt(lambda_max / lambda_min)), the first at {where(i, lead)} with {kappa[i]:.4g}"
        )


def verdict(check, flat, max_anisotropy):
    try:
        check("tensors", flat, (len(flat),), max_anisotropy)
    except ValueError as exc:
        return str(exc)
    return "ok"


def batch(rng, d, m, kind):
    """m tensors of one kind: SPD, indefinite, anisotropic up to 1e4 or to rounding (1e9 in
    kappa), nearly symmetric, non-finite, singular, isotropic."""
    a = rng.normal(size=(m, d, d))
    q = np.linalg.qr(a)[0]
    if kind == "spd":
        return a @ a.transpose(0, 2, 1)
    if kind == "indefinite":
        return a + a.transpose(0, 2, 1)
    if kind in ("anisotropic", "rounding"):
        lam = 10 ** rng.uniform(-8 if kind == "anisotropic" else -18, 1, size=(m, d))
        h = q @ (lam[..., None] * np.eye(d)) @ q.transpose(0, 2, 1)
        return 0.5 * (h + h.transpose(0, 2, 1))
    h = a @ a.transpose(0, 2, 1)
    if kind == "asymmetric":
        h[rng.integers(m), 0, 1] += 10.0 ** rng.integers(-12, 0)
    elif kind == "nan":
        h[rng.integers(m), rng.integers(d), rng.integers(d)] = rng.choice([np.nan, np.inf, -np.inf])
    elif kind == "singular":
        h[:, 0, :] = h[:, :, 0] = 0.0
    else:
        h = np.broadcast_to(np.eye(d) * rng.uniform(0.1, 10), (m, d, d))
    return h


KINDS = ["spd", "indefinite", "anisotropic", "rounding", "asymmetric", "nan", "singular", "isotropic"]


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("kind", KINDS)
def test_verdicts_and_messages_are_those_of_eigvalsh(d, kind):
    rng = np.random.default_rng([d, KINDS.index(kind)])
    for _ in range(60):
        flat = np.ascontiguousarray(batch(rng, d, int(rng.integers(1, 7)), kind), dtype=np.float64)
        for bound in (np.inf, 1e6, 1e3, 100.0, 10.0, 3.0):
            assert verdict(spd.check_spd, flat, bound) == verdict(eigvalsh_check, flat, bound), (kind, bound, flat)


@pytest.mark.parametrize("d", [2, 3])
def test_anisotropy_right_at_the_bound(d):
    q = np.linalg.qr(np.random.default_rng(d).normal(size=(d, d)))[0]
    for rel in (1 - 1e-9, 1 + 1e-9, 0.5, 0.51, 2 / 3, 1 / 3):  # within d of the bound: eigvalsh decides
        lam = np.ones(d)
        lam[0] = (100.0 * rel) ** 2
        flat = (q @ np.diag(lam) @ q.T)[None]
        flat = 0.5 * (flat + flat.transpose(0, 2, 1))
        assert verdict(spd.check_spd, flat, 100.0) == verdict(eigvalsh_check, flat, 100.0), rel


def test_counts_and_first_index_across_blocks():
    """Bad tensors in several blocks of the closed-form pass: all counted, the first named."""
    lead = (5, 17, 3 * spd.CHUNK // 85 + 2)  # more than three blocks
    n = int(np.prod(lead))
    flat = np.tile(np.diag([4.0, 1.0, 2.0]), (n, 1, 1))
    for k in (2 * spd.CHUNK + 3, spd.CHUNK + 1, n - 1):
        flat[k] = np.diag([1.0, -1.0, 1.0])
    flat[5] = np.diag([1e8, 1.0, 1.0])  # anisotropy 1e4: reported only once the rest is positive definite
    for bound in (np.inf, 1e3):
        with pytest.raises(ValueError) as new:
            spd.check_spd("tensors", flat, lead, bound)
        with pytest.raises(ValueError) as old:
            eigvalsh_check("tensors", flat, lead, bound)
        assert str(new.value) == str(old.value)
        assert f"3 tensor(s) are not positive definite, the first at {where(spd.CHUNK + 1, lead)}" in str(new.value)
    flat[[2 * spd.CHUNK + 3, spd.CHUNK + 1, n - 1]] = np.eye(3)
    spd.check_spd("tensors", flat, lead)  # anisotropy unbounded
    with pytest.raises(
        ValueError, match=r"1 tensor\(s\) exceed the anisotropy bound 1000 .* the first at \(0, 0, 5\) with 1e\+04"
    ):
        RiemannianMetric(flat.reshape(*lead, 3, 3))

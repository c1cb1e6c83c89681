"""DTI metrics: conventions, repair of fitted tensors, fibre following, and a real dipy fit."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.metrics import RiemannianMetric, dti_metric, tensor_matrices

from .synth import DATASETS


def circular_fibres(n=21, l_par=1.7e-3, l_perp=0.3e-3):
    """Fibres circling array axis 0 (in the (y, x) planes, i.e. array axes 1 and 2)."""
    _, yy, xx = np.mgrid[:n, :n, :n] - (n - 1) / 2
    r = np.hypot(yy, xx) + 1e-12
    t = np.stack([np.zeros_like(r), -xx / r, yy / r], -1)  # tangent of the circles
    D = l_perp * np.eye(3) + (l_par - l_perp) * t[..., :, None] * t[..., None, :]
    return D, t


def lower(D):
    return np.stack([D[..., i, j] for i, j in ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))], -1)


def test_component_orders_agree():
    D, _ = circular_fibres(7)
    a = dti_metric(lower(D)).tensors
    np.testing.assert_allclose(dti_metric(D).tensors, a, rtol=1e-12)
    np.testing.assert_allclose(dti_metric(D.reshape(7, 7, 7, 9)).tensors, a, rtol=1e-12)
    np.testing.assert_allclose(tensor_matrices(lower(D)), D, rtol=1e-15, atol=1e-19)


def test_fibres_are_cheap_and_geodesics_follow_them():
    D, t = circular_fibres()
    m = dti_metric(lower(D), spacing=2.0)
    assert isinstance(m, RiemannianMetric) and m.spacing == (2.0, 2.0, 2.0)
    _, vec = np.linalg.eigh(m.tensors)
    ring = np.abs(np.hypot(*np.mgrid[:21, :21] - 10.0) - 7) < 1
    assert np.abs(np.einsum("...i,...i->...", vec[:, ring][..., :, 0], t[:, ring])).min() > 0.999
    # from (10, 10, 17), radius 7: one radian along the circular fibre (arc 7 voxels) vs
    # 7 voxels across them (along axis 0, out of the fibres' planes)
    d = geodesia.march(m, [[10, 10, 17]]).distance
    along, across = d[10, 4, 14], d[17, 10, 17]
    assert along < 0.6 * across, (along, across)
    direct = geodesia.march(dti_metric(lower(D), spacing=2.0, mode="direct"), [[10, 10, 17]]).distance
    assert direct[10, 4, 14] > direct[17, 10, 17]


def test_repair_normalisation_anisotropy_and_background():
    D, _ = circular_fibres(9)
    D[4, 4, 4] = np.diag([2e-3, 1e-3, -5e-4])  # a non-SPD fit
    D[0] = 0.0  # background slab
    m = dti_metric(D, eps=1e-2, max_anisotropy=5.0)
    ev = np.linalg.eigvalsh(m.tensors)
    assert ev.min() > 0 and np.sqrt(ev[..., -1] / ev[..., 0]).max() <= 5.0 * (1 + 1e-9)
    np.testing.assert_allclose(dti_metric(D * 1e3, max_anisotropy=5.0).tensors, m.tensors, rtol=1e-10)  # unit-free
    fg_top = np.sqrt(ev[1:, ..., -1].max())
    np.testing.assert_allclose(m.tensors[0], np.broadcast_to((10 * fg_top) ** 2 * np.eye(3), (9, 9, 3, 3)))
    mask = np.ones((9, 9, 9), bool)
    mask[:, :, 0] = False
    m2 = dti_metric(D, mask=mask, background_cost=50.0)
    np.testing.assert_allclose(m2.tensors[3, 3, 0], 2500.0 * np.eye(3))
    # isotropic tissue at the median diffusivity: H = I / (1 + eps), distances ~ lengths
    iso = dti_metric(np.broadcast_to(np.eye(3) * 0.8e-3, (5, 5, 5, 3, 3)), eps=1e-2)
    np.testing.assert_allclose(iso.tensors[2, 2, 2], np.eye(3) / 1.01)


def test_bad_tensors():
    with pytest.raises(ValueError, match="tensors: expected 6"):
        dti_metric(np.zeros((3, 3, 3, 4)))
    with pytest.raises(ValueError, match="3-D volume"):
        dti_metric(np.zeros((3, 3, 6)))
    D = np.zeros((3, 4, 5, 6))
    D[1, 2, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"tensors: 1 tensor\(s\) have NaN or infinite entries, the first at index \(1, 2, 3\)"):
        dti_metric(D)
    with pytest.raises(ValueError, match="mode"):
        dti_metric(np.zeros((3, 3, 3, 6)), mode="fibre")
    with pytest.raises(TypeError, match="mask"):
        dti_metric(np.zeros((3, 3, 3, 6)), mask=np.ones((3, 3, 3)))
    with pytest.raises(ValueError, match="mask: shape"):
        dti_metric(np.zeros((3, 3, 3, 6)), mask=np.ones((3, 3, 2), bool))


def test_dipy_fit_of_small_dwi_gives_a_marchable_metric():
    folder = DATASETS / "dipy_small_dwi"
    if not folder.exists():
        pytest.skip("shared datasets absent")
    dti = pytest.importorskip("dipy.reconst.dti")
    gradients = pytest.importorskip("dipy.core.gradients")
    nib = pytest.importorskip("nibabel")
    img = nib.load(folder / "small_64D.nii")
    data = np.asarray(img.dataobj, dtype=np.float64)
    bvals = np.loadtxt(folder / "small_64D.bval")
    bvecs = np.loadtxt(folder / "small_64D.bvec")
    gtab = gradients.gradient_table(bvals, bvecs=bvecs.T if bvecs.shape[0] == 3 else bvecs)
    fit = dti.TensorModel(gtab).fit(data)
    # dipy's lower-triangular order is the one documented (Dxx, Dxy, Dyy, Dxz, Dyz, Dzz)
    np.testing.assert_allclose(tensor_matrices(fit.lower_triangular()), fit.quadratic_form, rtol=1e-12, atol=1e-18)
    mask = data[..., 0] > 0
    m = dti_metric(fit.lower_triangular(), spacing=img.header.get_zooms()[:3], mask=mask)
    assert m.shape == data.shape[:3] and m.spacing == pytest.approx(img.header.get_zooms()[:3])
    seed = np.array(data.shape[:3]) // 2
    d = geodesia.march(m, [seed]).distance
    assert np.isfinite(d).all() and d.max() > 0
    # the cheapest direction of H is the fitted principal diffusion direction where FA is high
    _, vec = np.linalg.eigh(m.tensors)
    fa = fit.fa
    strong = mask & (fa > 0.5)
    if strong.any():
        assert np.median(np.abs(np.einsum("...i,...i->...", vec[strong][:, :, 0], fit.evecs[strong][:, :, 0]))) > 0.99

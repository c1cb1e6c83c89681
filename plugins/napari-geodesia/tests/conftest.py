"""Shared fixtures of the plugin tests.

The model tests need only geodesia, numpy and scipy; the viewer tests need napari, a Qt
binding, pytest-qt and a display (pytest-xvfb starts Xvfb when it is installed; otherwise
run under ``xvfb-run -a``). Without them those tests skip locally; under ``CI`` (set by
``.ci/run``, which installs all of them) they fail instead, so a CI machine that lost its display
cannot pass by running fewer tests. A Qt application started without a display aborts the whole
process, so this is checked before any QApplication exists (at the test's setup, before its
fixtures).
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pytest

_SRC = Path(__file__).resolve().parents[1] / "src"
if importlib.util.find_spec("napari_geodesia") is None and _SRC.is_dir():
    sys.path.insert(0, str(_SRC))  # the model tests run from a source tree too


def viewer_skip_reason() -> str | None:
    """Why the viewer tests cannot run here, or None when they can."""
    for mod in ("napari", "qtpy", "pytestqt"):
        if importlib.util.find_spec(mod) is None:
            return f"{mod} is not installed (pip install './plugins/napari-geodesia[testing]')"
    if importlib.util.find_spec("PyQt6") is None and importlib.util.find_spec("PyQt5") is None and importlib.util.find_spec("PySide6") is None:
        return "no Qt binding is installed"
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "no display: install Xvfb (pytest-xvfb starts it) or run under xvfb-run -a"
    return None


def skip_or_fail(reason: str) -> None:
    """Skip the running test for ``reason``; under ``CI`` fail it instead."""
    if os.environ.get("CI"):
        pytest.fail(f"CI must run the viewer tests, but {reason}", pytrace=False)
    pytest.skip(reason)


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    if "viewer" in item.keywords:
        reason = viewer_skip_reason()
        if reason:
            skip_or_fail(reason)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "viewer: needs napari, Qt and a display")


def plugin_widget(viewer, name: str):
    """Open one of the plugin's dock widgets as napari's Plugins menu does: through the npe2
    manifest, the widget getting a proxy of the viewer (every layer it reaches is a proxy)."""
    from npe2 import PluginManager

    if PluginManager.instance().get_manifest("napari-geodesia") is None:  # pragma: no cover
        skip_or_fail("napari-geodesia is not installed (its manifest is not registered)")
    _dock, widget = viewer.window.add_plugin_dock_widget("napari-geodesia", name)
    return widget


def tube_image(shape: tuple[int, int] = (160, 240), *, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A bright sinuous tube on a noisy background, and its true centreline (index coords)."""
    rng = np.random.default_rng(seed)
    ny, nx = shape
    x = np.linspace(0, nx - 1, 4 * nx)
    y = ny / 2 + 0.2 * ny * np.sin(2 * np.pi * x / nx)
    centre = np.column_stack([y, x])
    yy, xx = np.mgrid[0:ny, 0:nx]
    from scipy.spatial import cKDTree

    d, _ = cKDTree(centre).query(np.column_stack([yy.ravel(), xx.ravel()]))
    img = 0.2 + 0.7 * np.exp(-(d.reshape(shape) ** 2) / (2 * 2.0**2)) + rng.normal(0, 0.05, shape)
    return img.astype(np.float32), centre


def distance_to(curve: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance of each point to a densely sampled curve (same coordinates)."""
    from scipy.spatial import cKDTree

    return cKDTree(curve).query(pts)[0]

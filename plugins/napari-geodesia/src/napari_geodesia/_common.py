"""Pieces the widgets share: metric parameter fields, layer geometry and identity, workers."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from magicgui.widgets import CheckBox, ComboBox, Container, FloatSpinBox, Label, LineEdit, ProgressBar, PushButton
from napari.qt.threading import create_worker

from geodesia import metrics

from ._jobs import Cancelled, JobCancelled, run_with_progress
from ._metrics import KIND_BY_LABEL, METRIC_NAMES, MetricSpec

if TYPE_CHECKING:
    import napari


def layer_geometry(layer: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(spacing, origin) of a layer's spatial axes: its ``scale`` and ``translate``.

    Layers with a rotation, shear or affine are refused: geodesia's grids are axis-aligned.
    """
    nd = layer.ndim
    scale = tuple(float(s) for s in layer.scale[-nd:])
    translate = tuple(float(t) for t in layer.translate[-nd:])
    if not np.allclose(layer.rotate, np.eye(nd)) or not np.allclose(layer.shear, 0) or not np.allclose(
        layer.affine.affine_matrix, np.eye(nd + 1)
    ):
        raise ValueError(f"layer {layer.name!r}: rotated, sheared or affine layers are not supported (use scale and translate)")
    return scale, translate


def layer_key(layer: Any) -> int:
    """A stable key of a layer: the id of the layer itself, not of a proxy of it.

    Widgets opened through napari's plugin machinery get a proxy of the viewer, and every
    layer they reach through it is a new proxy object, so ``id(layer)`` and ``is`` differ
    between two accesses of the same layer.

    Parameters
    ----------
    layer : napari.layers.Layer
        A layer, or a proxy of one.

    Returns
    -------
    int
        The same number for a layer and all its proxies while the layer lives.
    """
    return id(getattr(layer, "__wrapped__", layer))


def same_layer(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` are the same layer (either may be a proxy; None is no layer)."""
    return a is not None and b is not None and layer_key(a) == layer_key(b)


def full_resolution(layer: Any) -> Any:
    """A layer's data at full resolution.

    Parameters
    ----------
    layer : napari.layers.Layer
        An Image or Labels layer, multiscale or not.

    Returns
    -------
    array_like
        Level 0 of a multiscale layer (napari's clicks and the layer's ``scale`` are in its
        index coordinates; ``numpy.asarray`` of the layer's data would give the coarsest
        level), the data itself otherwise.
    """
    return layer.data[0] if getattr(layer, "multiscale", False) else layer.data


def unit_name(layer: Any, default: str = "") -> str:
    """The spatial unit of a layer's last axis as text, e.g. ``"millimeter"``.

    Parameters
    ----------
    layer : napari.layers.Layer
        Its ``units`` (napari >= 0.5) are read.
    default : str
        What to return for napari's default unit, pixels (a ``scale`` without a unit).

    Returns
    -------
    str
    """
    units = getattr(layer, "units", None)
    name = str(units[-1]) if units else ""
    return default if name in ("", "pixel") else name


#: What an empty scales field means (its placeholder text): each metric's default scales.
DEFAULT_SCALES = "default: radii " + ", ".join(f"{r:g}" for r in metrics.DEFAULT_RADII)
_SCALES_TIP = (
    "lengths in the layer's scale units (its physical units): vesselness, the scales of the vessel radii to look for "
    "(radius = scale in 2D, sqrt(2) x scale in 3D); background removal, the background's size (the largest); gradient "
    "and edges, the smoothing (the first). Empty: the defaults of the command line, vesselness the scales of radii "
    + ", ".join(f"{r:g}" for r in metrics.DEFAULT_RADII) + ", the others 1"
)


def default_p(label: str) -> float:
    """The default exponent ``p`` of the metric a widget label names (the table's,
    :data:`geodesia.metrics.METRIC_KINDS`, as on the command line), 1 for kinds without one.

    Examples
    --------
    >>> default_p("vesselness") == metrics.METRIC_KINDS["vesselness"].options["p"]
    True
    """
    return float(metrics.METRIC_KINDS[KIND_BY_LABEL[label]].options.get("p", 1.0))


class MetricFields(Container):
    """The metric choice and its parameters, as a :class:`MetricSpec`."""

    def __init__(self, default: str = "vesselness") -> None:
        self.metric = ComboBox(label="metric", choices=list(METRIC_NAMES), value=default)
        self.sigmas = LineEdit(label="scales (world units)", value="", tooltip=_SCALES_TIP)
        self.sigmas.native.setPlaceholderText(DEFAULT_SCALES)
        self.bright = CheckBox(text="bright structures", value=True)
        self.p = FloatSpinBox(label="contrast p", value=default_p(default), min=0.1, max=10.0, step=0.5,
                              tooltip="larger: paths stick closer (each metric's default when chosen)")  # fmt: skip
        super().__init__(widgets=[self.metric, self.sigmas, self.bright, self.p], labels=True)
        self.margins = (0, 0, 0, 0)
        self.metric.changed.connect(lambda label: setattr(self.p, "value", default_p(label)))

    def name_units(self, unit: str) -> None:
        """Name the image's length unit in the scales' label ("world units" without one)."""
        self.sigmas.label = f"scales ({unit or 'world units'})"

    def spec(self) -> MetricSpec:
        """The parameters as a spec (ValueError with a message for bad values)."""
        return MetricSpec(self.metric.value, self.sigmas.value, bool(self.bright.value), float(self.p.value))


class JobBar(Container):
    """A progress bar, a Cancel button and a status line, driving one worker at a time."""

    def __init__(self) -> None:
        self.bar = ProgressBar(value=0, min=0, max=1000, label="progress", visible=False)
        self.cancel_button = PushButton(text="Cancel", visible=False)
        self.status = Label(value="")
        super().__init__(widgets=[self.bar, self.cancel_button, self.status], labels=False)
        self.margins = (0, 0, 0, 0)
        self.worker: Any = None
        self._cancel = threading.Event()
        self.cancel_button.changed.connect(self.cancel)

    @property
    def busy(self) -> bool:
        """Whether a worker is running."""
        return self.worker is not None

    @property
    def cancelled(self) -> bool:
        """Whether Cancel was pressed for the running (or the last) job."""
        return self._cancel.is_set()

    def cancel(self) -> None:
        """Ask the running worker to stop."""
        if self.worker is not None:
            self._cancel.set()
            self.worker.quit()
            self.say("cancelling...")

    def say(self, text: str) -> None:
        """Show a status line."""
        self.status.value = text

    def run(
        self,
        fn: Callable[[Callable[[float], None]], Any],
        *,
        done: Callable[[Any], None],
        what: str,
        failed: Callable[[Exception], None] | None = None,
        always: Callable[[], None] | None = None,
        quiet: bool = False,
    ) -> None:
        """Run ``fn(progress)`` in a worker thread; ``done(result)`` in the GUI thread.

        Parameters
        ----------
        fn : callable
            Takes a progress callable (fraction in [0, 1]) that raises when cancelled.
        done, failed : callable
            Called with the result, or with the exception.
        what : str
            Status-line name of the job.
        always : callable, optional
            Called last, however the job ended (done, failed or cancelled).
        quiet : bool
            Show the progress bar only once the job has run for half a second (short
            jobs, such as a leg traced after each click, neither flash it nor pay for the
            repaint of the layout change).

        Raises
        ------
        RuntimeError
            A job is already running (check :attr:`busy` first).
        """
        if self.worker is not None:
            raise RuntimeError("a job is already running")
        self._cancel = threading.Event()

        def guarded(progress: Callable[[float], None]) -> tuple[Any, BaseException | None]:
            # expected endings (a cancellation, a bad click's ValueError) come back as
            # values: an exception leaving a napari worker pops up as an error
            try:
                return fn(progress), None
            except (Cancelled, JobCancelled) as exc:
                return None, exc
            except (ValueError, TypeError, RuntimeError) as exc:
                return None, exc

        worker = create_worker(run_with_progress, guarded, self._cancel, _start_thread=False)
        self.worker = worker
        self.bar.value = 0
        self.bar.visible = self.cancel_button.visible = not quiet
        if not quiet:
            self.say(f"{what}...")

        started = time.perf_counter()

        def progressed(fraction: float) -> None:
            if self.worker is not worker:
                return
            if not self.bar.visible and time.perf_counter() - started > (0.5 if quiet else 0.0):
                self.bar.visible = self.cancel_button.visible = True  # a layout change: a repaint
            self.bar.value = int(1000 * min(max(fraction, 0.0), 1.0))

        def finish() -> None:
            self.worker = None
            self.bar.visible = self.cancel_button.visible = False

        def returned(outcome: tuple[Any, BaseException | None]) -> None:
            finish()
            result, exc = outcome
            if isinstance(exc, Cancelled | JobCancelled):
                self.say(f"{what}: cancelled")
            elif exc is not None:
                self.say(f"{what}: {exc}")
                if failed is not None:
                    failed(exc)  # type: ignore[arg-type]
            else:
                if not quiet:
                    self.say(f"{what}: done")
                done(result)

        def errored(exc: Exception) -> None:
            finish()
            self.say(f"{what}: {exc}")
            if failed is not None:
                failed(exc)

        def aborted() -> None:
            finish()
            self.say(f"{what}: cancelled")

        cancel = self._cancel

        def ended() -> None:
            # a worker can end with none of the above: superqt emits neither `returned`
            # nor `aborted` when quit() comes after the computation itself stopped
            if self.worker is worker:
                finish()
                self.say(f"{what}: cancelled" if cancel.is_set() else f"{what}: stopped")

        worker.yielded.connect(progressed)
        worker.finished.connect(ended)
        worker.returned.connect(returned)
        worker.errored.connect(errored)
        worker.aborted.connect(aborted)
        if always is not None:
            worker.finished.connect(always)
        worker.start()


def image_choices(viewer: napari.Viewer) -> Callable[[Any], list[tuple[str, Any]]]:
    """ComboBox choices: the viewer's Image layers (2D or 3D)."""
    from napari.layers import Image

    def choices(_: Any = None) -> list[tuple[str, Any]]:
        return [(layer.name, layer) for layer in viewer.layers if isinstance(layer, Image) and layer.ndim in (2, 3)]

    return choices


def keep_choices_fresh(viewer: napari.Viewer, widget: Container) -> None:
    """Refresh the widget's layer lists when layers come, go or are renamed."""

    def refresh(*_: Any) -> None:
        widget.reset_choices()

    viewer.layers.events.inserted.connect(refresh)
    viewer.layers.events.removed.connect(refresh)
    viewer.layers.events.reordered.connect(refresh)


"""Figures of a retrieval: precision/recall curves (matplotlib, imported when called)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["plot_precision_recall"]


def plot_precision_recall(
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]], path: str | Path | None = None, *, title: str = ""
) -> object:
    """Precision against recall, one labelled line per method.

    Parameters
    ----------
    curves : mapping of str to (precision, recall)
        As :func:`precision_recall` returns them.
    path : str or Path, optional
        Also save the figure there (PNG, 150 dpi).
    title : str
        Of the axes.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> fig = plot_precision_recall({"perfect": (np.ones(3), np.array([0.3, 0.6, 1.0]))})
    >>> fig.axes[0].get_xlabel()
    'recall'
    """
    from matplotlib.figure import Figure  # optional: only for figures

    if not curves:
        raise ValueError("curves: nothing to plot")
    fig = Figure(figsize=(5.5, 4.2))  # no pyplot: no global figure state, any backend
    ax = fig.subplots()
    for name, (precision, recall) in curves.items():
        p, r = np.asarray(precision, float), np.asarray(recall, float)
        if p.shape != r.shape or p.ndim != 1:
            raise ValueError(f"curves[{name!r}]: precision and recall must be 1-D of one length, got {p.shape} and {r.shape}")
        ax.plot(r, p, label=name)
    ax.set_xlabel("recall")
    ax.set_ylabel("precision")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=150)
    return fig

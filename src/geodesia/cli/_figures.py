"""Labelled pictures for ``geodesia demo``, drawn with Pillow (no plotting library): a map
under its title, with a colour bar naming its quantity and unit (or a legend), seeds and
points marked and numbered, and a scale bar.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

__all__ = ["boundary", "colour_bar", "figure", "font", "grey", "legend", "mark_points", "scale_bar"]

Colour = tuple[int, int, int]
_BAR = 14  # colour bar height, px
_PAD = 8


def font(size: int = 13) -> ImageFont.FreeTypeFont:
    """Pillow's built-in font (a FreeType font since Pillow 10.1) at ``size`` px."""
    return ImageFont.load_default(size=size)


def grey(t: np.ndarray) -> np.ndarray:
    """Grey ramp: values in [0, 1] -> RGB in [0, 255], shape ``t.shape + (3,)``."""
    return np.repeat((255 * np.clip(t, 0, 1))[..., None], 3, axis=-1)


def _ticks(lo: float, hi: float, n: int = 5) -> np.ndarray:
    """Round tick values in ``[lo, hi]``, about ``n`` of them."""
    span = hi - lo if hi > lo else 1.0
    step = 10 ** np.floor(np.log10(span / n))
    for m in (1, 2, 5, 10):
        if span / (m * step) <= n:
            step *= m
            break
    return np.arange(np.ceil(lo / step) * step, hi + 1e-9 * span, step)


def colour_bar(width: int, lo: float, hi: float, label: str, colours: Callable[[np.ndarray], np.ndarray]) -> Image.Image:
    """A horizontal colour bar ``width`` px wide from ``lo`` to ``hi``, ticks and their
    values below it and ``label`` (the quantity and its unit) under them; ``colours`` maps
    values in [0, 1] to RGB."""
    f = font()
    out = Image.new("RGB", (width, _BAR + 40), "white")
    ramp = np.asarray(colours(np.linspace(0.0, 1.0, width)), dtype=np.float64)
    out.paste(Image.fromarray(np.repeat(ramp[None], _BAR, axis=0).astype(np.uint8)), (0, 0))
    draw = ImageDraw.Draw(out)
    draw.rectangle([0, 0, width - 1, _BAR - 1], outline="black")
    span = hi - lo if hi > lo else 1.0
    for v in _ticks(lo, hi):
        x = round((v - lo) / span * (width - 1))
        draw.line([(x, _BAR), (x, _BAR + 4)], fill="black")
        half = draw.textlength(f"{v:g}", font=f) / 2
        draw.text((min(max(x, half), width - 1 - half), _BAR + 5), f"{v:g}", fill="black", font=f, anchor="ma")
    draw.text((width // 2, _BAR + 22), label, fill="black", font=f, anchor="ma")
    return out


def legend(width: int, entries: Sequence[tuple[Colour, str]]) -> Image.Image:
    """A legend ``width`` px wide: a swatch and its text per entry, one per line."""
    f = font()
    out = Image.new("RGB", (width, 20 * len(entries) + 4), "white")
    draw = ImageDraw.Draw(out)
    for k, (colour, text) in enumerate(entries):
        y = 4 + 20 * k
        draw.rectangle([0, y, 14, y + 13], fill=colour, outline="black")
        draw.text((22, y), text, fill="black", font=f)
    return out


def figure(picture: Image.Image, title: str, below: Image.Image) -> Image.Image:
    """``picture`` under ``title``, with ``below`` (a colour bar or a legend) under it."""
    f = font(15)
    w = max(picture.width, below.width, int(ImageDraw.Draw(picture).textlength(title, font=f))) + 2 * _PAD
    h = 26 + picture.height + _PAD + below.height + _PAD
    out = Image.new("RGB", (w, h), "white")
    ImageDraw.Draw(out).text((_PAD, 5), title, fill="black", font=f)
    out.paste(picture, (_PAD, 26))
    out.paste(below, (_PAD, 26 + picture.height + _PAD))
    return out


def mark_points(picture: Image.Image, points: Sequence[Sequence[float]], zoom: float, names: Sequence[str]) -> None:
    """Mark ``points`` (row, column of the un-zoomed map) with white discs and their names
    (none where a name is empty)."""
    draw = ImageDraw.Draw(picture)
    f = font()
    for (y, x), name in zip(points, names, strict=True):
        cx, cy = (x + 0.5) * zoom, (y + 0.5) * zoom
        draw.ellipse([cx - 6, cy - 6, cx + 6, cy + 6], fill="white", outline="black", width=2)
        if not name:
            continue
        tx = cx + 9 if cx + 9 + draw.textlength(name, font=f) < picture.width else cx - 9 - draw.textlength(name, font=f)
        ty = min(max(cy - 8, 0), picture.height - 16)
        draw.text((tx, ty), name, fill="white", font=f, stroke_width=2, stroke_fill="black")


def scale_bar(picture: Image.Image, px_per_unit: float, length: float, unit: str) -> None:
    """A white bar ``length`` units long at the picture's bottom left, with its length."""
    draw = ImageDraw.Draw(picture)
    n = round(length * px_per_unit)
    y = picture.height - 14
    draw.rectangle([10, y, 10 + n, y + 4], fill="white", outline="black")
    draw.text(
        (10 + n // 2, y - 3), f"{length:g} {unit}", fill="white", font=font(), anchor="md", stroke_width=2, stroke_fill="black"
    )


def boundary(labels: np.ndarray) -> np.ndarray:
    """Where a pixel's label differs from its right or lower neighbour's (the region borders)."""
    edge = np.zeros(labels.shape, dtype=bool)
    edge[:-1] |= labels[:-1] != labels[1:]
    edge[:, :-1] |= labels[:, :-1] != labels[:, 1:]
    return edge

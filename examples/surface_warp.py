"""Cage-based image warping (Peyre's course "Parameterization and flattening"): a star
shaped, non-convex cage around the hibiscus, its tips moved by hand; the image warped by
mean value coordinates and by harmonic coordinates. Writes ``docs/surface_cage_warp.png``.

    python examples/surface_warp.py [path/to/image]

Without an argument it reads ``hibiscus.bmp`` from
``../shared/datasets/peyre_numerical_tours_images`` (else geodesia's ``vessels2d`` sample).
Cages are in numpy ``(row, col)`` pixel coordinates. Drawn with Pillow.
"""

import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from geodesia.surface.warp import warp_image

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT.parent / "shared/datasets/peyre_numerical_tours_images/hibiscus.bmp"


def load(argv: list[str]) -> np.ndarray:
    src = Path(argv[1]) if len(argv) > 1 else DEFAULT
    if src.is_file():
        return np.asarray(Image.open(src).convert("RGB"))
    from geodesia.data import load_sample

    grey = np.asarray(load_sample("vessels2d"), dtype=float)
    grey = np.clip(255 * (grey - grey.min()) / np.ptp(grey), 0, 255).astype(np.uint8)
    return np.repeat(grey[..., None], 3, axis=2)


def star_cage(centre: np.ndarray, outer: float, inner: float, tips: int = 5) -> np.ndarray:
    """A star of ``2 tips`` vertices, (row, col), the first tip pointing up."""
    t = np.pi / 2 + np.arange(2 * tips) * np.pi / tips
    r = np.where(np.arange(2 * tips) % 2 == 0, outer, inner)
    return np.stack([centre[0] - r * np.sin(t), centre[1] + r * np.cos(t)], axis=1)


def moved_cage(cage: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """The hand-made move: the top tip bent right, the lower-left tip pulled out, the
    right tip pushed in, two inner corners pushed towards the centre, the whole turned
    by 6 degrees."""
    new = cage.copy()  # vertices counter-clockwise on screen from the top tip: 0 top, 2 left, 4 lower left, 6 lower right, 8 right
    new[0] += [10, 70]  # top tip: bent right
    new[4] += [20, -20]  # lower-left tip: out
    new[8] += [15, -70]  # right tip: in
    new[5] += [-30, 25]  # bottom inner corner: in
    new[1] += [25, 30]  # upper-left inner corner: in
    a = np.deg2rad(6)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return (new - centre) @ rot.T + centre


def draw_cage(panel: Image.Image, cage: np.ndarray, colour: tuple[int, int, int], width: int = 3) -> None:
    d = ImageDraw.Draw(panel)
    xy = [(float(c), float(r)) for r, c in cage]  # (row, col) -> Pillow's (x, y)
    d.line(xy + xy[:1], fill=colour, width=width)
    for x, y in xy:
        s = 2 * width
        d.ellipse([x - s, y - s, x + s, y + s], fill=colour, outline=(0, 0, 0), width=max(1, width - 1))


def main() -> None:
    image = load(sys.argv)
    h, w = image.shape[:2]
    centre = np.array([h / 2, w / 2])
    cage = star_cage(centre, outer=0.46 * min(h, w), inner=0.27 * min(h, w))
    new = moved_cage(cage, centre)
    panels, timings = [], {}
    for method in ("mean_value", "harmonic"):
        t0 = time.perf_counter()
        warped = warp_image(image, cage, new, method=method, order=1, fill=255)
        timings[method] = time.perf_counter() - t0
        panels.append((Image.fromarray(warped), f"{method.replace('_', ' ')} coordinates ({timings[method]:.2f} s)"))
    original = Image.fromarray(np.ascontiguousarray(image))
    draw_cage(original, cage, (255, 215, 0))
    for panel, _ in panels:
        draw_cage(panel, cage, (120, 120, 120), width=1)  # where the cage was
        draw_cage(panel, new, (0, 190, 255))
    titles = [(original, "original and its cage")] + panels
    font = ImageFont.load_default(size=22)
    pad, top = 12, 40
    sheet = Image.new("RGB", (len(titles) * (w + pad) + pad, h + top + pad), "white")
    for k, (panel, title) in enumerate(titles):
        x = pad + k * (w + pad)
        sheet.paste(panel, (x, top))
        ImageDraw.Draw(sheet).text((x, 8), title, fill=(0, 0, 0), font=font)
    out = ROOT / "docs" / "surface_cage_warp.png"
    out.parent.mkdir(exist_ok=True)
    sheet.save(out, optimize=True)
    assert new.min() >= 0 and (new.max(axis=0) <= [h - 1, w - 1]).all(), "the moved cage leaves the image"
    print(f"{h}x{w} image, {len(cage)}-vertex cage: " + ", ".join(f"{m} {t:.2f} s" for m, t in timings.items()))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

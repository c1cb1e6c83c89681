"""Synthetic articulated silhouettes drawn from skeletons (thick polylines with round
joints), so that a rotation, a scaling, a mirror or a bend of a joint is exact in the
drawing rather than an image resampling."""

import numpy as np
from PIL import Image, ImageDraw


def draw(polylines, width, *, angle=0.0, scale=1.0, mirror=False, size=260):
    """Rasterise thick polylines (lists of (x, y) around the origin) after a similarity."""
    c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
    img = Image.new("L", (size, size), 0)
    pen = ImageDraw.Draw(img)
    w = width * scale
    for line in polylines:
        p = np.asarray(line, float) * scale
        if mirror:
            p[:, 0] = -p[:, 0]
        p = p @ np.array([[c, s], [-s, c]]) + size / 2
        pts = [tuple(q) for q in p]
        pen.line(pts, fill=255, width=round(w))
        for x, y in pts:
            pen.ellipse((x - w / 2, y - w / 2, x + w / 2, y + w / 2), fill=255)
    return np.asarray(img) > 127


def limb(start, angles, lengths):
    """A chain of segments from ``start``: each angle is relative to the previous segment."""
    pts, a = [np.asarray(start, float)], 0.0
    for da, length in zip(angles, lengths, strict=True):
        a += np.radians(da)
        pts.append(pts[-1] + length * np.array([np.cos(a), np.sin(a)]))
    return pts


def figure(bend=0.0, **kw):
    """A torso with two jointed arms and a jointed leg; ``bend`` turns the elbows and knee."""
    torso = [(0, -40), (0, 40)]
    left = limb((0, -30), (200, -30 + bend), (40, 35))
    right = limb((0, -30), (-20, 30 - bend), (40, 35))
    leg = limb((0, 40), (80, -20 + bend), (40, 35))
    return draw([torso, left, right, leg], 14, **kw)


def tripod(**kw):
    """A different shape: a hub with three straight spokes of unequal lengths."""
    spokes = [[(0, 0), (70, 0)], [(0, 0), (-35, 60)], [(0, 0), (-20, -45)]]
    return draw(spokes, 18, **kw)


def blob(**kw):
    """A different shape: a fat bar."""
    return draw([[(-45, 0), (45, 0)]], 50, **kw)

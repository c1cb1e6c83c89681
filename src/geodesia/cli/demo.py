"""``geodesia demo``: the main jobs on the bundled samples, with the files they write.

Its figures are labelled: each has a title, a colour bar naming the quantity and its unit
(or a legend), the clicked points or seeds marked (the seeds named), and the 3-D trace a scale
bar in millimetres.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from .. import metrics
from ..data import load_sample, load_vessel_tree
from ..eikonal import march
from ..grid.trace import minimal_path
from ..io.polyline import write_csv
from ..io.swc import write_swc
from ..viz import distance_picture
from . import _figures as fig

#: The seeds (row, column) of the 2-D sample's distance map and Voronoi regions: one on the
#: vessel entering at the left edge, one on the lower part of the right vertical vessel.
SEEDS_2D: tuple[tuple[float, float], ...] = ((45.0, 3.0), (194.0, 124.0))
#: The vesselness scales (pixels) of the 2-D sample, whose vessels are 2-3 px in radius.
SIGMAS_2D = (1.0, 2.0, 3.0)
#: Pixels per sample of the pictures: the 3-D sample's projection (96 x 96) and the 2-D map (256 x 256).
ZOOM_3D, ZOOM_2D = 4, 2
REGION_COLOURS = ((31, 119, 180), (255, 127, 14))  # seed 1, seed 2


def run(args: argparse.Namespace) -> int:
    """``geodesia demo -o DIR``: trace the 3-D sample, map distances and Voronoi regions on
    the 2-D sample, write the results and their figures into ``DIR``; exit code 0."""
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    written = _trace_3d(out) + _distance_2d(out)
    for name in written:
        print(f"  wrote {out / name}")
    return 0


def _trace_3d(out: Path) -> list[str]:
    """Trace the 3-D sample's vessels (64 x 96 x 96, voxels 1.5 x 1 x 1 mm) from clicks on
    their centre lines; write SWC, CSV and a labelled picture over the projection."""
    tree = load_vessel_tree()
    t0 = time.perf_counter()
    cost = metrics.vesselness(tree.image, sigmas=(1.5, 2.5, 3.5, 5.0), bright=True, spacing=tree.spacing)
    t_metric = time.perf_counter() - t0
    trunk = tree.centerlines[0]
    clicks = [[trunk[5], trunk[len(trunk) // 2], trunk[-5]]]
    for b in range(1, len(tree.centerlines)):
        parent, at = tree.parents[b]
        clicks.append([tree.centerlines[parent][at], tree.centerlines[b][-3]])
    t0 = time.perf_counter()
    paths = [minimal_path(cost, c, roi="auto") for c in clicks]
    t_trace = time.perf_counter() - t0
    write_swc(out / "trace.swc", paths)
    write_csv(out / "trace.csv", paths)
    trace_figure(tree.image, tree.spacing, [p.points for p in paths], clicks).save(out / "trace.png")
    print(
        f"geodesia demo: traced {len(paths)} vessels ({sum(p.length for p in paths):.0f} mm) in the 3D sample "
        f"{tree.image.shape}: vesselness {t_metric:.2f} s, {sum(len(c) - 1 for c in clicks)} legs {t_trace * 1e3:.0f} ms"
    )
    return ["trace.swc", "trace.csv", "trace.png"]


def trace_figure(volume: np.ndarray, spacing: tuple[float, ...], traces: list[np.ndarray], clicks: list) -> Image.Image:
    """The traces (index coordinates, z, y, x) over the maximum intensity projection along
    z, the clicked points, a scale bar (mm) and a grey colour bar of the intensity."""
    mip = np.clip(volume.max(axis=0), 0, 1)
    pic = Image.fromarray(fig.grey(mip).astype(np.uint8)).resize((mip.shape[1] * ZOOM_3D, mip.shape[0] * ZOOM_3D))
    draw = ImageDraw.Draw(pic)
    for pts in traces:
        draw.line([(ZOOM_3D * (x + 0.5), ZOOM_3D * (y + 0.5)) for _, y, x in pts], fill=(255, 80, 40), width=3)
    points = np.unique(np.array([c[1:] for leg in clicks for c in leg]), axis=0)  # a branch starts on its parent
    fig.mark_points(pic, points, ZOOM_3D, [""] * len(points))
    fig.scale_bar(pic, ZOOM_3D / float(spacing[2]), 20.0, "mm")
    bar = fig.colour_bar(pic.width, 0.0, 1.0, "maximum intensity along z (arbitrary units)", fig.grey)
    title = f"3D sample: {len(traces)} traced vessels (red) through the clicked points (white)"
    return fig.figure(pic, title, bar)


def _distance_2d(out: Path) -> list[str]:
    """Geodesic distance and Voronoi regions of two seeds on the 2-D sample image; write
    both arrays and a labelled picture of each."""
    image = load_sample("vessels2d")
    cost = metrics.vesselness(image, sigmas=SIGMAS_2D, bright=True)
    seeds = np.array(SEEDS_2D)
    t0 = time.perf_counter()
    front = march(cost, seeds, labels=True)
    elapsed = time.perf_counter() - t0
    np.save(out / "distance.npy", front.distance)
    np.save(out / "labels.npy", front.labels)
    distance_figure(front.distance, front.labels, image, seeds).save(out / "distance.png")
    labels_figure(front.labels, image, seeds).save(out / "labels.png")
    print(f"geodesia demo: 2D sample {image.shape}, {len(seeds)} seeds, fast marching in {elapsed * 1e3:.1f} ms")
    return ["distance.npy", "labels.npy", "distance.png", "labels.png"]


def _zoomed(rgb: np.ndarray) -> Image.Image:
    """An RGB map as a picture, each sample ``ZOOM_2D`` pixels wide (nearest neighbour)."""
    return Image.fromarray(rgb).resize((rgb.shape[1] * ZOOM_2D, rgb.shape[0] * ZOOM_2D), Image.Resampling.NEAREST)


def _seed_names(seeds: np.ndarray) -> list[str]:
    """``seed 1``, ``seed 2``, ...: the names of the seeds in the pictures."""
    return [f"seed {k + 1}" for k in range(len(seeds))]


def _distance_colours(t: np.ndarray) -> np.ndarray:
    """The colours of :func:`~geodesia.viz.distance_picture` for values in [0, 1]."""
    return distance_picture(np.atleast_2d(t), n_levels=0)[0]


def distance_figure(distance: np.ndarray, labels: np.ndarray, image: np.ndarray, seeds: np.ndarray) -> Image.Image:
    """The distance map over the image with iso-distance lines (white), the Voronoi border
    (cyan), the seeds, and a colour bar of the distance in its unit (cost-weighted pixels)."""
    rgb = distance_picture(distance, image)
    rgb[fig.boundary(labels)] = (0, 255, 255)
    pic = _zoomed(rgb)
    fig.mark_points(pic, seeds, ZOOM_2D, _seed_names(seeds))
    top = float(distance[np.isfinite(distance)].max())
    bar = fig.colour_bar(pic.width, 0.0, top, "geodesic distance to the nearest seed (cost x pixels)", _distance_colours)
    return fig.figure(pic, "2D sample: geodesic distance, iso-distance lines (white), Voronoi border (cyan)", bar)


def labels_figure(labels: np.ndarray, image: np.ndarray, seeds: np.ndarray) -> Image.Image:
    """The Voronoi regions (each seed's colour, blended over the image), their border, the
    seeds, and a legend.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> seeds = np.array([[10.0, 10.0], [30.0, 50.0]])
    >>> front = geodesia.march(np.ones((40, 60)), seeds, labels=True)
    >>> pic = labels_figure(front.labels, np.zeros((40, 60)), seeds)
    >>> pic.mode, pic.width >= 60 * ZOOM_2D, pic.height > 40 * ZOOM_2D
    ('RGB', True, True)
    """
    colours = np.array(REGION_COLOURS, dtype=np.float64)
    g = 255 * np.clip(np.asarray(image, dtype=np.float64), 0, 1)[..., None]
    rgb = 0.55 * colours[np.asarray(labels) % len(colours)] + 0.45 * g
    rgb[fig.boundary(labels)] = 255
    pic = _zoomed(np.clip(rgb, 0, 255).astype(np.uint8))
    fig.mark_points(pic, seeds, ZOOM_2D, _seed_names(seeds))
    names = _seed_names(seeds)
    entries = [
        (REGION_COLOURS[k % len(REGION_COLOURS)], f"region of {names[k]} (row {y:g}, column {x:g})")
        for k, (y, x) in enumerate(seeds)
    ]
    return fig.figure(pic, "2D sample: Voronoi regions of the seeds (geodesic)", fig.legend(pic.width, entries))

"""Geodesic distance and Voronoi regions on the bundled sample image.

Run: ``python examples/voronoi_on_sample.py [OUT.png]``. Bright tubes are cheap to travel
along, so the fronts from five seeds race along them and the Voronoi regions follow the
tubes. Writes a picture of the distance map with iso-lines and the region borders.
"""

from __future__ import annotations

import sys

import numpy as np
from PIL import Image
from scipy.ndimage import gaussian_filter

import geodesia
from geodesia.data import load_sample
from geodesia.viz import distance_picture


def main(out: str = "voronoi_on_sample.png") -> None:
    image = load_sample("vessels2d")
    cost = 1.0 / (0.02 + gaussian_filter(image, 1.0) ** 2)
    seeds = np.array([[40.0, 10.0], [128.0, 200.0], [230.0, 120.0], [70.0, 100.0], [180.0, 30.0]])
    front = geodesia.march(cost, seeds, labels=True)
    rgb = distance_picture(front.distance, image)
    lab = front.labels
    border = np.zeros(lab.shape, dtype=bool)
    border[:-1] |= lab[:-1] != lab[1:]
    border[:, :-1] |= lab[:, :-1] != lab[:, 1:]
    rgb[border] = (0, 255, 255)
    Image.fromarray(rgb).resize((512, 512), Image.NEAREST).save(out)
    print(f"wrote {out}: {len(seeds)} seeds, distances up to {front.distance.max():.1f}")


if __name__ == "__main__":
    main(*sys.argv[1:2])

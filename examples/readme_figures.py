"""The gallery figures the README and ``docs/solvers.md`` show: runs four gallery scripts
and saves their figures.

    python examples/readme_figures.py

writes ``docs/gallery_voronoi.png``, ``docs/gallery_metrics.png``,
``docs/gallery_riemannian.png`` and ``docs/gallery_farthest_points.png`` (the same figures
the documentation's gallery shows).
"""

from __future__ import annotations

import os
import runpy
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib.pyplot as plt

ROOT = Path(__file__).resolve().parents[1]
FIGURES = {
    "plot_voronoi_sample.py": "gallery_voronoi.png",
    "plot_metrics.py": "gallery_metrics.png",
    "plot_riemannian.py": "gallery_riemannian.png",
    "plot_farthest_points.py": "gallery_farthest_points.png",
}


def main() -> None:
    for script, name in FIGURES.items():
        plt.close("all")
        runpy.run_path(str(ROOT / "examples" / "gallery" / script), run_name="__main__")
        plt.gcf().savefig(ROOT / "docs" / name, dpi=80)
        print(f"wrote docs/{name}")
    plt.close("all")


if __name__ == "__main__":
    main()

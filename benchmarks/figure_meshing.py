"""The figure of docs/meshing.md: image, decoded mesh, mesh codec and JPEG2000 at one rate.

    python benchmarks/figure_meshing.py [--bpp 0.1] [-o docs/meshing.png]

Rows: a synthetic cartoon (``cartoon_image(256, seed=0)``) and cameraman (256 x 256,
LANCZOS); columns: the image, the triangulation the decoder rebuilds (drawn over the
image), the mesh codec's decoded image and JPEG2000's at the same target rate, each with
its measured rate and PSNR.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bench_meshing import load
from matplotlib.figure import Figure

from geodesia.meshing import compress, decompress, jpeg2000_roundtrip, psnr
from geodesia.meshing.codec import decode_mesh

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bpp", type=float, default=0.1)
    ap.add_argument("-o", "--output", type=Path, default=HERE.parent / "docs" / "meshing.png")
    args = ap.parse_args()
    names = ["cartoon0", "cameraman"]
    fig = Figure(figsize=(12, 6.2))
    axes = fig.subplots(len(names), 4)
    for row, name in zip(axes, names, strict=True):
        img = load(name)
        data = compress(img, args.bpp)
        pts, faces, _, _ = decode_mesh(data)
        mesh = decompress(data)
        jdata, jback = jpeg2000_roundtrip(img, args.bpp)
        rate = 8 * len(data) / img.size
        row[0].imshow(img, cmap="gray", vmin=0, vmax=255)
        row[0].set_title(f"{name} (256 x 256)")
        row[1].imshow(img, cmap="gray", vmin=0, vmax=255, alpha=0.5)
        row[1].triplot(pts[:, 1], pts[:, 0], faces, color="tab:red", lw=0.4)
        row[1].set_title(f"decoded mesh: {len(pts)} vertices")
        row[2].imshow(mesh, cmap="gray", vmin=0, vmax=255)
        row[2].set_title(f"mesh codec {rate:.3f} bpp, {psnr(mesh, img):.2f} dB")
        row[3].imshow(jback, cmap="gray", vmin=0, vmax=255)
        row[3].set_title(f"JPEG2000 {8 * len(jdata) / img.size:.3f} bpp, {psnr(jback, img):.2f} dB")
        for ax in row:
            ax.set_axis_off()
            ax.set_xlim(-0.5, img.shape[1] - 0.5)
            ax.set_ylim(img.shape[0] - 0.5, -0.5)
    fig.tight_layout()
    fig.savefig(args.output, dpi=90)
    print("wrote", args.output)


if __name__ == "__main__":
    main()

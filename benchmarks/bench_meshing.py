"""geodesia.meshing's image codec against JPEG2000 (OpenJPEG via Pillow), in one run.

    python benchmarks/bench_meshing.py [--rates 0.05 0.1 0.25] [--figure docs/meshing_rd.png]

Writes RESULTS_meshing.md beside this script. Images, 256 x 256 grey: cameraman
(peyre_numerical_tours_images), lena, barb and hair (peyre_test_images), downscaled with
Pillow's LANCZOS where larger (the JPEG2000 anchors of issue 18 were measured so), and three
synthetic cartoons (``geodesia.meshing.cartoon_image``, seeds 0-2). Both codecs code the
same uint8 image; both rates are ``8 * len(bytes) / pixels`` (JPEG2000: the raw J2K
codestream, irreversible 9/7, ``quality_layers=[8 / bpp]``). PSNR and SSIM (Gaussian
window 1.5, the same function for both). Then encode and decode times (median of
--repeat) on 512 x 512 (cameraman and a cartoon) at 0.1 bpp, with the vertex count.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from datetime import date
from pathlib import Path

import numpy as np
from PIL import Image

from geodesia.meshing import cartoon_image, compare_jpeg2000, compress, decompress, psnr
from geodesia.meshing.codec import decode_mesh

HERE = Path(__file__).resolve().parent
DATA = HERE.parent.parent / "shared" / "datasets"
if not DATA.is_dir():
    DATA = Path("/work/shared/datasets")
SOURCES = {
    "cameraman": DATA / "peyre_numerical_tours_images" / "cameraman.png",
    "lena": DATA / "peyre_test_images" / "lena.png",
    "barb": DATA / "peyre_test_images" / "barb.png",
    "hair": DATA / "peyre_test_images" / "hair.png",
}


def load(name: str, size: int = 256) -> np.ndarray:
    """A test image as uint8 ``size x size``."""
    if name.startswith("cartoon"):
        return np.clip(np.round(cartoon_image(size, seed=int(name[7:]))), 0, 255).astype(np.uint8)
    im = Image.open(SOURCES[name]).convert("L")
    if im.size != (size, size):
        im = im.resize((size, size), Image.LANCZOS)
    return np.asarray(im)


def timings(name: str, repeat: int) -> dict:
    img = load(name, 512)
    enc, dec = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        data = compress(img, 0.1)
        t1 = time.perf_counter()
        out = decompress(data)
        t2 = time.perf_counter()
        enc.append(t1 - t0)
        dec.append(t2 - t1)
    return {"name": name, "bpp": 8 * len(data) / img.size, "psnr": psnr(out, img), "vertices": len(decode_mesh(data)[0]),
            "encode": statistics.median(enc), "decode": statistics.median(dec)}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rates", type=float, nargs="+", default=[0.05, 0.1, 0.25])
    ap.add_argument("--images", nargs="+", default=["cameraman", "lena", "barb", "hair", "cartoon0", "cartoon1", "cartoon2"])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figure", type=Path, default=None, help="also save the rate-distortion plots there")
    args = ap.parse_args()
    results = []
    for name in args.images:
        t = time.perf_counter()
        results.append(compare_jpeg2000(load(name), args.rates, name=name))
        print(f"{name}: {results[-1]!r} ({time.perf_counter() - t:.0f} s)", flush=True)
    times = [timings(n, args.repeat) for n in ("cameraman", "cartoon0")]
    if args.figure is not None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(3.2 * len(results), 3.0))
        for ax, rd in zip(fig.subplots(1, len(results)), results, strict=True):
            rd.plot(ax)
            ax.legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=110)
    write(results, times, args)


def write(results: list, times: list, args: argparse.Namespace) -> None:
    lines = [
        "# Mesh codec against JPEG2000",
        "",
        (
            f"`python benchmarks/bench_meshing.py` ({date.today()}, {platform.processor() or platform.machine()}, "
            f"{os.cpu_count()} CPUs, shared machine). 256 x 256 uint8 images; rates are `8 * bytes / pixels`, headers "
            "included (JPEG2000: raw J2K codestream, OpenJPEG 9/7 via Pillow). PSNR in dB, SSIM with a Gaussian window "
            "of 1.5 (one function for both). dPSNR = mesh - JPEG2000."
        ),
        "",
    ]
    for rd in results:
        lines += [f"## {rd.name}", "", rd.table(), ""]
    lines += ["## Summary: dPSNR (dB) by target rate", "", "| image | " + " | ".join(f"{r:g}" for r in args.rates) + " |",
              "|---|" + "---|" * len(args.rates)]  # fmt: skip
    for rd in results:
        lines.append(f"| {rd.name} | " + " | ".join(f"{r['mesh_psnr'] - r['j2k_psnr']:+.2f}" for r in rd.rows) + " |")
    lines += ["", f"## Times on 512 x 512 at 0.1 bpp (median of {args.repeat})", "",
              "| image | bpp | PSNR | vertices | encode (s) | decode (s) |", "|---|---|---|---|---|---|"]  # fmt: skip
    for t in times:
        lines.append(
            f"| {t['name']} | {t['bpp']:.4f} | {t['psnr']:.2f} | {t['vertices']} | {t['encode']:.2f} | {t['decode']:.3f} |"
        )
    (HERE / "RESULTS_meshing.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("wrote", HERE / "RESULTS_meshing.md")


if __name__ == "__main__":
    main()

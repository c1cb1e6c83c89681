"""The mesh codec side by side with JPEG2000 (OpenJPEG through Pillow): rate, PSNR and
SSIM, both rates counted as ``8 * len(bytes) / n_pixels`` (JPEG2000: a raw J2K codestream,
irreversible 9/7 wavelet, one quality layer at the rate asked)."""

from __future__ import annotations

import io
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .codec import compress, decode_mesh, decompress
from .imagemesh import psnr

__all__ = ["RateDistortion", "compare_jpeg2000", "jpeg2000_roundtrip", "ssim"]


def ssim(a: object, b: object, *, peak: float = 255.0, sigma: float = 1.5) -> float:
    """Mean structural similarity (Wang et al. 2004; Gaussian window ``sigma``,
    ``K1 = 0.01``, ``K2 = 0.03``, the mean over the pixels the window fits in).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(0).uniform(0, 255, (32, 32))
    >>> ssim(x, x), ssim(x, 255 - x) < 0
    (1.0, True)
    """
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 2:
        raise ValueError(f"b: expected a 2-D image of shape {x.shape}, got {y.shape}")
    c1, c2 = (0.01 * peak) ** 2, (0.03 * peak) ** 2

    def g(z: np.ndarray) -> np.ndarray:
        return ndimage.gaussian_filter(z, sigma, truncate=3.5)

    mx, my = g(x), g(y)
    vx, vy, cxy = g(x * x) - mx * mx, g(y * y) - my * my, g(x * y) - mx * my
    s = ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))
    r = int(3.5 * sigma + 0.5)
    inner = s[r:-r, r:-r] if min(s.shape) > 2 * r else s
    return float(inner.mean())


def jpeg2000_roundtrip(image: object, bpp: float) -> tuple[bytes, np.ndarray]:
    """Encode an 8-bit image as a raw J2K codestream at ``bpp`` (Pillow/OpenJPEG,
    irreversible 9/7, ``quality_layers = [8 / bpp]``) and decode it back.

    Examples
    --------
    >>> import numpy as np
    >>> data, back = jpeg2000_roundtrip(np.tile(np.arange(64, dtype=np.uint8), (64, 1)), 1.0)
    >>> data[:2] == b"\\xff\\x4f", back.shape        # SOC marker: a raw codestream
    (True, (64, 64))
    """
    from PIL import Image

    if not bpp > 0:
        raise ValueError(f"bpp: expected > 0, got {bpp!r}")
    a = np.asarray(image)
    if a.ndim != 2:
        raise ValueError(f"image: expected a 2-D image, got shape {a.shape}")
    u8 = np.clip(np.round(a), 0, 255).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(u8).save(buf, "JPEG2000", quality_mode="rates", quality_layers=[8.0 / bpp], irreversible=True,
                             no_jp2=True)  # fmt: skip
    data = buf.getvalue()
    return data, np.asarray(Image.open(io.BytesIO(data)))


@dataclass(frozen=True, repr=False)
class RateDistortion:
    """Rate-distortion of the mesh codec and JPEG2000 on one image.

    Attributes
    ----------
    rows : list of dict
        One per target rate: ``target``, ``mesh_bpp``, ``mesh_psnr``, ``mesh_ssim``,
        ``mesh_vertices``, ``mesh_encode_s``, ``mesh_decode_s``, ``j2k_bpp``,
        ``j2k_psnr``, ``j2k_ssim``.
    name : str
    """

    rows: list[dict]
    name: str = "image"

    def table(self) -> str:
        """A Markdown table of the rows."""
        head = (
            "| target bpp | mesh bpp | mesh PSNR | mesh SSIM | vertices | JPEG2000 bpp | JPEG2000 PSNR | JPEG2000 SSIM | dPSNR |"
        )
        out = [head, "|" + "---|" * 9]
        for r in self.rows:
            out.append(
                f"| {r['target']:g} | {r['mesh_bpp']:.4f} | {r['mesh_psnr']:.2f} | {r['mesh_ssim']:.3f} | "
                f"{r['mesh_vertices']} | {r['j2k_bpp']:.4f} | {r['j2k_psnr']:.2f} | {r['j2k_ssim']:.3f} | "
                f"{r['mesh_psnr'] - r['j2k_psnr']:+.2f} |"
            )
        return "\n".join(out)

    def plot(self, ax: object = None) -> object:
        """Draw PSNR against rate for both codecs (matplotlib); returns the axes."""
        if ax is None:
            from matplotlib.figure import Figure

            ax = Figure(figsize=(4.5, 3.4)).subplots()
        ax.plot([r["mesh_bpp"] for r in self.rows], [r["mesh_psnr"] for r in self.rows], "o-", label="geodesic mesh")
        ax.plot([r["j2k_bpp"] for r in self.rows], [r["j2k_psnr"] for r in self.rows], "s--", label="JPEG2000 (OpenJPEG)")
        ax.set_xlabel("rate (bits per pixel)")
        ax.set_ylabel("PSNR (dB)")
        ax.set_title(self.name)
        ax.grid(alpha=0.3)
        ax.legend()
        return ax

    def __repr__(self) -> str:
        d = ", ".join(f"{r['target']:g}: {r['mesh_psnr'] - r['j2k_psnr']:+.2f} dB" for r in self.rows)
        return f"RateDistortion({self.name!r}, mesh - JPEG2000 PSNR at {d})"


def compare_jpeg2000(image: object, rates: Sequence[float] = (0.05, 0.1, 0.25), *, name: str = "image",
                     plot: object = None) -> RateDistortion:  # fmt: skip
    """Compress an 8-bit image with the mesh codec and with JPEG2000 at each rate.

    Parameters
    ----------
    image : array_like (h, w)
        Grey levels in [0, 255] (rounded to uint8 for both codecs).
    rates : sequence of float
        Target rates (bits per pixel).
    name : str
        Title of the plot and the result.
    plot : str, path or matplotlib Axes, optional
        Draw the rate-distortion curves there (a path: saved as a figure).

    Returns
    -------
    RateDistortion

    Examples
    --------
    >>> from geodesia.meshing import cartoon_image
    >>> rd = compare_jpeg2000(cartoon_image(64, seed=2), [0.5], name="cartoon")
    >>> len(rd.rows), rd.rows[0]["mesh_psnr"] > 20
    (1, True)
    """
    u8 = np.clip(np.round(np.asarray(image, dtype=np.float64)), 0, 255).astype(np.uint8)
    ref = u8.astype(np.float64)
    rows = []
    for bpp in rates:
        t0 = time.perf_counter()
        data = compress(u8, float(bpp))
        t1 = time.perf_counter()
        back = decompress(data).astype(np.float64)
        t2 = time.perf_counter()
        jdata, jback = jpeg2000_roundtrip(u8, float(bpp))
        rows.append({
            "target": float(bpp), "mesh_bpp": 8 * len(data) / u8.size, "mesh_psnr": psnr(back, ref),
            "mesh_ssim": ssim(back, ref), "mesh_vertices": _vertices(data), "mesh_encode_s": t1 - t0,
            "mesh_decode_s": t2 - t1, "j2k_bpp": 8 * len(jdata) / u8.size, "j2k_psnr": psnr(jback, ref),
            "j2k_ssim": ssim(jback, ref),
        })  # fmt: skip
    rd = RateDistortion(rows, name)
    if plot is not None:
        _draw(rd, plot)
    return rd


def _vertices(data: bytes) -> int:
    return len(decode_mesh(data)[0])


def _draw(rd: RateDistortion, plot: object) -> None:
    if hasattr(plot, "plot"):
        rd.plot(plot)
        return
    fig = rd.plot().figure
    fig.tight_layout()
    fig.savefig(plot, dpi=120)

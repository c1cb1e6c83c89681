"""Regenerate sample_data/vessels3d.npz from geodesia.data.synthetic_vessel_tree."""

from pathlib import Path

import numpy as np

from geodesia.data import synthetic_vessel_tree

tree = synthetic_vessel_tree((64, 96, 96), (1.5, 1.0, 1.0), seed=0)
out = Path(__file__).resolve().parents[1] / "sample_data" / "vessels3d.npz"
np.savez_compressed(
    out,
    image=np.clip(np.rint(tree.image * 255), 0, 255).astype(np.uint8),
    mask=np.packbits(tree.mask.ravel()),
    spacing=np.asarray(tree.spacing),
    centerlines=np.concatenate(tree.centerlines),
    radii=np.concatenate(tree.radii),
    lengths=np.array([len(c) for c in tree.centerlines]),
    parents=np.array([(-1, -1) if p is None else p for p in tree.parents]),
)
print(out, out.stat().st_size, "bytes")

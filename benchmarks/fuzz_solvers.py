"""Fuzzing of issue 15's solver items: paths, walls and the iterative scheme on random fields.

Per run (``python benchmarks/fuzz_solvers.py SEED``): 300 random rough isotropic or tensor
fields (Gram, needle or constant tensors) with random walls (a mask), five paths from random
reached points each (a path must end at its seed with a finite length and no step over 2
cells), a march from inside a random closed wall on a 24 x 24 tensor field (nothing may be
reached behind it), and the iterative scheme against fast marching (unfactored) on a smooth
random cost. Prints the counts.
"""

import pathlib
import sys

import numpy as np
from scipy import ndimage

import geodesia

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
from test_path_reliability import closed_wall, rough_tensors

rng = np.random.default_rng(int(sys.argv[1]) if len(sys.argv) > 1 else 0)
paths = short = bad_len = long_step = errors = 0
walls = leaks = 0
iters = it_diff = 0
for t in range(300):
    shape = (int(rng.integers(8, 22)), int(rng.integers(8, 22)))
    riem = rng.random() < 0.6
    kind = ["gram", "needles", "constant"][t % 3]
    if riem:
        m = geodesia.RiemannianMetric(rough_tensors(rng, shape, kind), max_anisotropy=1e5)
    else:
        m = geodesia.IsotropicMetric(np.exp(rng.uniform(0, 3) * rng.standard_normal(shape)))
    mask = rng.random(shape) >= rng.uniform(0, 0.35)
    s = np.array([rng.uniform(0, shape[0] - 1), rng.uniform(0, shape[1] - 1)])
    mask[tuple(np.round(s).astype(int))] = True
    mask[int(s[0]):int(s[0]) + 2, int(s[1]):int(s[1]) + 2] = True
    try:
        f = geodesia.march(m, [s], order=int(rng.integers(1, 3)), mask=mask)
    except ValueError:
        errors += 1
        continue
    for q in rng.uniform(0, np.array(shape) - 1, size=(5, 2)):
        if not np.isfinite(f.distance_at([q])[0]):
            continue
        paths += 1
        try:
            p = f.geodesic(q)
        except ValueError:
            short += 1
            continue
        if not np.allclose(p.points[-1], s):
            short += 1
        if not np.isfinite(p.geodesic_length):
            bad_len += 1
        if len(p) > 1 and np.linalg.norm(np.diff(p.points, axis=0), axis=1).max() > 2 + 1e-9:
            long_step += 1
    # closed walls
    if riem:
        blob, wall = closed_wall(rng, (24, 24), int(rng.integers(1, 3)))
        inside = np.argwhere(blob)
        if len(inside):
            m2 = geodesia.RiemannianMetric(rough_tensors(rng, (24, 24), kind), max_anisotropy=1e5)
            a = inside[rng.integers(len(inside))]
            g = geodesia.march(m2, [a], mask=~wall, order=int(rng.integers(1, 3)))
            comp, _ = ndimage.label(~wall)
            walls += 1
            leaks += bool(np.any(np.isfinite(g.distance[comp != comp[tuple(a)]])))
    # iterative vs FM (unfactored, isotropic)
    c = np.exp(rng.uniform(0, 2) * ndimage.gaussian_filter(rng.standard_normal(shape), 1.5))
    o = int(rng.integers(1, 3))
    it = geodesia.march(c, [s], order=o, method="iterative", max_sweeps=3000)
    fm = geodesia.march(c, [s], order=o, factoring=False)
    iters += 1
    if it.stop != "complete" or np.abs(it.distance - fm.distance).max() > 1e-9 * fm.distance.max():
        it_diff += 1
print(f"paths {paths}: short/raise {short}, non-finite length {bad_len}, step > 2 cells {long_step}; march errors {errors}")
print(f"closed walls {walls}: leaks {leaks}")
print(f"iterative vs fast marching {iters}: differ > 1e-9 or not converged {it_diff}")

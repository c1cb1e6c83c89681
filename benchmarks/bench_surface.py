#!/usr/bin/env python
"""geodesia.surface vs peers, one section per part of the subsystem.

    python benchmarks/bench_surface.py --section laplacian            # writes its section of RESULTS_surface.md
    python benchmarks/bench_surface.py --section laplacian --quick    # the data sets only (no 82k-face sphere)
    python benchmarks/bench_surface.py                                # every section

Each section is a function ``section_<name>(args, log) -> str`` (markdown) registered in
``SECTIONS``; the results file keeps one block per section, between ``<!-- section: name -->``
and ``<!-- end: name -->`` markers, so running one section rewrites only its block.

laplacian: the cotangent Laplacian and the mixed (Voronoi) mass matrix against
``igl.cotmatrix`` (which is ``-L``) and ``igl.massmatrix(..., MASSMATRIX_TYPE_VORONOI)``,
and the intrinsic Delaunay Laplacian against ``robust_laplacian.mesh_laplacian`` (with
``mollify_factor=0``, the same operator: exact flips, tufted cover; robust-laplacian's
mass is barycentric, so ours is taken barycentric there too). Times are the median of
--repeat runs, peers in this process one after the other, from the vertex and face
arrays (geodesia: a TriMesh made before the clock starts, so that its cached geometry
is computed inside); ratios are peer time / geodesia time in the same run (> 1:
geodesia is faster).

parameterize: tutte, harmonic, lscm and the flip-free conformal map against libigl's
``igl.harmonic`` (boundary on the unit circle) and ``igl.lscm`` on the five disk data sets:
time, the area-weighted mean sigma1/sigma2 and the flipped faces of each map, once per
factorisation backend available (CHOLMOD when scikit-sparse is importable, and SuperLU).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import platform
import re
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATASETS = HERE.parent / ".." / "shared" / "datasets"
RESULTS = HERE / "RESULTS_surface.md"
MESHES = ("camelhead", "lion", "bunny", "mannequin", "nefertiti")


def timed(fn: Callable[..., object], repeat: int, setup: Callable[[], object] | None = None) -> tuple[float, object]:
    """Median time of ``fn()`` (or ``fn(setup())``, ``setup`` not timed) over ``repeat`` runs, and its last result."""
    times, out = [], None
    for _ in range(repeat):
        arg = setup() if setup is not None else None
        t0 = time.perf_counter()
        out = fn(arg) if setup is not None else fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def fresh(mesh):
    """A new TriMesh of the same arrays: its cached geometry (lengths, edges, loops) is rebuilt in the timed call."""
    from geodesia import TriMesh

    return lambda: TriMesh(mesh.vertices, mesh.faces)


def load_meshes(names, log):
    """(label, TriMesh) for each data set present under ../shared/datasets (others skipped)."""
    from geodesia.io import read_mesh

    out = []
    for stem in names:
        path = next((p for p in (DATASETS / "libigl_tutorial_meshes" / f"{stem}.off", DATASETS / "peyre_meshes" / f"{stem}.off")
                     if p.exists()), None)  # fmt: skip
        if path is None:
            log(f"{stem}: not found under {DATASETS}, skipped")
            continue
        out.append((stem, read_mesh(path, repair=True)))
    return out


def perturbed_sphere(level: int, amount: float = 0.45, seed: int = 0):
    """Unit icosphere with its vertices moved tangentially at random (obtuse faces)."""
    from geodesia import TriMesh

    base = TriMesh.icosphere(level)
    rng = np.random.default_rng(seed)
    v = base.vertices + amount * base.edge_lengths.mean() * rng.normal(size=base.vertices.shape)
    return TriMesh(v / np.linalg.norm(v, axis=1, keepdims=True), base.faces)


def _peer(name: str):
    try:
        return __import__(name)
    except ImportError:
        return None


def _negative_weights(L) -> tuple[float, int]:
    """The smallest edge weight (minus an off-diagonal entry of L) and how many are < -1e-12 (each edge once)."""
    C = L.tocoo()
    up = C.row < C.col
    w = -C.data[up]
    return (float(w.min()) if w.size else 0.0), int((w < -1e-12).sum())


def _rel(a, b) -> float:
    """max |a - b| / max |b|."""
    return float(abs(a - b).max() / abs(b).max())


# ---- section: laplacian -----------------------------------------------------------------
def _cotan_rows(meshes, repeat, log):
    from geodesia.surface.operators import laplacian, mass_matrix

    igl, rl = _peer("igl"), _peer("robust_laplacian")
    rows = []
    for label, mesh in meshes:
        V, F = np.array(mesh.vertices), np.array(mesh.faces)
        t_ours, (L, M) = timed(lambda m: (laplacian(m), mass_matrix(m)), repeat, fresh(mesh))
        row = [label, f"{mesh.n_vertices:,}", f"{mesh.n_faces:,}", f"{t_ours:.4f}"]
        if igl is not None:
            t_igl, (C, Mi) = timed(lambda: (igl.cotmatrix(V, F), igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)), repeat)
            row += [f"{t_igl:.4f}", f"{t_igl / t_ours:.2f}", f"{_rel(-C, L):.1e}", f"{_rel(Mi, M):.1e}"]
        else:
            row += ["-"] * 4
        if rl is not None:
            t_rl, _ = timed(lambda: rl.mesh_laplacian(V, F), repeat)
            row += [f"{t_rl:.4f}", f"{t_rl / t_ours:.2f}"]
        else:
            row += ["-"] * 2
        row.append(f"{_negative_weights(L)[1]:,}")
        log(f"cotan {label}: {' | '.join(row)}")
        rows.append(row)
    return rows


def _intrinsic_rows(meshes, repeat, log):
    from geodesia.surface.intrinsic import intrinsic_delaunay

    rl = _peer("robust_laplacian")
    rows = []
    for label, mesh in meshes:
        V, F = np.array(mesh.vertices), np.array(mesh.faces)

        def ours(m):
            tri = intrinsic_delaunay(m)
            return tri, tri.laplacian(), tri.mass_matrix("barycentric")

        t_ours, (tri, L, M) = timed(ours, repeat, fresh(mesh))
        w_min, n_neg = _negative_weights(L)
        row = [label, f"{mesh.n_faces:,}", f"{tri.n_flips:,} ({tri.sheets})", f"{t_ours:.3f}", f"{w_min:.1e}", f"{n_neg}"]
        if rl is not None:
            t_rl, (Lr, Mr) = timed(lambda: rl.mesh_laplacian(V, F, mollify_factor=0.0), repeat)
            r_min, r_neg = _negative_weights(Lr)
            row += [f"{t_rl:.3f}", f"{t_rl / t_ours:.2f}", f"{r_min:.1e}", f"{r_neg}", f"{_rel(L, Lr):.1e}", f"{_rel(M, Mr):.1e}"]
        else:
            row += ["-"] * 6
        log(f"intrinsic {label}: {' | '.join(row)}")
        rows.append(row)
    return rows


def _table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def section_laplacian(args, log) -> str:
    meshes = load_meshes(MESHES, log)
    meshes.append(("perturbed icosphere 5", perturbed_sphere(5)))
    if not args.quick:
        meshes.append(("perturbed icosphere 6", perturbed_sphere(6)))
    cot = _cotan_rows(meshes, args.repeat, log)
    intr = _intrinsic_rows(meshes, args.repeat, log)
    return "\n".join([
        "## Laplacians (`surface/operators.py`, `surface/intrinsic.py`)",
        "",
        "### Cotangent Laplacian + mixed mass matrix vs libigl (and robust-laplacian's time)",
        "",
        "`laplacian(mesh)` + `mass_matrix(mesh)` vs `igl.cotmatrix` + `igl.massmatrix(VORONOI)`; agreement is "
        "max |(-C) - L| / max |L| and max |M_igl - M| / max |M|. robust-laplacian builds a different operator "
        "(intrinsic Delaunay, mollified): its time only. Last column: negative cotangent weights of the mesh.",
        "",
        _table(["mesh", "vertices", "faces", "geodesia s", "libigl s", "libigl ratio", "L agreement", "M agreement",
                "robust-laplacian s", "robust ratio", "negative weights"], cot),  # fmt: skip
        "",
        "### Intrinsic Delaunay Laplacian vs robust-laplacian (`mollify_factor=0`)",
        "",
        "`intrinsic_delaunay(mesh)` then its `laplacian()` and barycentric `mass_matrix`; flips (sheets: 2 = the "
        "tufted cover of a mesh with a boundary); the smallest edge weight and the number below -1e-12; "
        "agreement max |L - L_rl| / max |L_rl|, max |M - M_rl| / max |M_rl|.",
        "",
        _table(["mesh", "faces", "flips (sheets)", "geodesia s", "min weight", "negative", "robust-laplacian s",
                "robust ratio", "rl min weight", "rl negative", "L agreement", "M agreement"], intr),  # fmt: skip
        "",
        "Reading: the cotangent Laplacian and the Voronoi mass matrix are libigl's to rounding (the operators, not "
        "just their spectra), in a time comparable to libigl's C++ from a few thousand faces up (the ratio moved "
        "between about 0.7 and 2 over runs on this shared machine; below a thousand faces a fixed ~1 ms of Python "
        "and scipy.sparse overhead dominates). The intrinsic Delaunay Laplacian is robust-laplacian's "
        "(`mollify_factor=0`) to rounding on every mesh, with no negative weight where the meshes' own cotangent "
        "weights have thousands; its flip loop is Python (about 20 microseconds per flip, the tufted cover doubling "
        "the flips on meshes with a boundary), so it is several times slower than robust-laplacian's C++, under "
        "a second up to about 80k faces.",
    ])


# ---- section: parameterize --------------------------------------------------------------
PARAM_MESHES = ("camelhead", "lion", "mannequin", "nefertiti", "venus")


def _without_cholmod():
    """A context in which scikit-sparse cannot be imported (factor.py then uses SuperLU)."""
    import contextlib

    @contextlib.contextmanager
    def ctx():
        saved = {k: sys.modules[k] for k in ("sksparse", "sksparse.cholmod") if k in sys.modules}
        sys.modules["sksparse"] = sys.modules["sksparse.cholmod"] = None  # import raises ImportError
        try:
            yield
        finally:
            for k in ("sksparse", "sksparse.cholmod"):
                del sys.modules[k]
            sys.modules.update(saved)

    return ctx()


def _igl_maps(igl, V, F, pins):
    """libigl's harmonic map on the unit circle and its LSCM with the same two pins as geodesia's."""
    def harmonic():
        bnd = igl.boundary_loop(F)
        return igl.harmonic(V, F, bnd, igl.map_vertices_to_circle(V, bnd), 1)

    def lscm():
        i, j = pins
        bc = np.array([[0.0, 0.0], [float(np.linalg.norm(V[i] - V[j])), 0.0]])
        out = igl.lscm(V, F, np.array([i, j]), bc)
        return out[0] if isinstance(out, tuple) else out  # (uv, Q)

    return {"harmonic": harmonic, "lscm": lscm}


def _interleaved(ours, peer, repeat, setup):
    """Median times of ``ours(setup())`` and ``peer()`` run in turn (the same load on both), and their last results."""
    t_ours, t_peer, out, out_peer = [], [], None, None
    for _ in range(repeat):
        arg = setup()
        t0 = time.perf_counter()
        out = ours(arg)
        t_ours.append(time.perf_counter() - t0)
        if peer is not None:
            t0 = time.perf_counter()
            out_peer = peer()
            t_peer.append(time.perf_counter() - t0)
    return statistics.median(t_ours), out, (statistics.median(t_peer) if t_peer else None), out_peer


def _param_rows(label, mesh, repeat, backend, log):
    from geodesia.surface.boundary import disk_boundary, farthest_boundary_pair
    from geodesia.surface.measures import distortion
    from geodesia.surface.parameterization import parameterize

    igl = _peer("igl")
    V, F = np.array(mesh.vertices), np.array(mesh.faces, dtype=np.int64)
    pins = farthest_boundary_pair(mesh, disk_boundary(mesh))
    peer = _igl_maps(igl, V, F, pins) if igl is not None else {}
    rows, times = [], {}
    for method in ("tutte", "harmonic", "lscm", "conformal"):
        t, p, t_igl, uv = _interleaved(lambda m, method=method: parameterize(m, method), peer.get(method), repeat, fresh(mesh))
        times[method] = t
        d = p.distortion
        row = [label, f"{mesh.n_faces:,}", backend, method, f"{1000 * t:.1f}", f"{d.mean_conformal:.4f}", f"{d.n_flipped}"]
        note = f"from {p.start}, {p.iterations} iterations ({t / times['lscm']:.2f}x lscm)" if method == "conformal" else ""
        if t_igl is not None:
            di = distortion(mesh, np.asarray(uv, dtype=np.float64)[:, :2])
            row += [f"{1000 * t_igl:.1f}", f"{t_igl / t:.2f}", f"{di.mean_conformal:.4f}", f"{di.n_flipped}"]
        else:
            row += ["-"] * 4
        rows.append(row + [note])
        log(f"parameterize {' | '.join(rows[-1])}")
    return rows


def _param_summary(rows) -> list[str]:
    """The issue's targets, checked on the rows of each backend."""
    out = []
    for backend in dict.fromkeys(r[2] for r in rows):
        by = {(r[0], r[3]): r for r in rows if r[2] == backend}
        meshes = list(dict.fromkeys(k[0] for k in by))
        flips = [m for m in meshes for meth in ("tutte", "conformal") if by[m, meth][6] != "0"]
        worse = [m for m in meshes if float(by[m, "conformal"][5]) > float(by[m, "lscm"][5])]
        slow = [f"{m} ({float(by[m, 'conformal'][4]) / float(by[m, 'lscm'][4]):.1f}x)" for m in meshes
                if float(by[m, "conformal"][4]) > 3 * float(by[m, "lscm"][4])]  # fmt: skip
        behind = [f"{m} ({by[m, 'harmonic'][8]})" for m in meshes if by[m, "harmonic"][8] != "-" and float(by[m, "harmonic"][8]) < 1]
        out.append(
            f"- {backend}: tutte and conformal flip {'no face on any mesh' if not flips else 'faces on ' + ', '.join(flips)}; "
            f"conformal's sigma1/sigma2 is at most LSCM's on {len(meshes) - len(worse)} of {len(meshes)} meshes"
            f"{' (not on ' + ', '.join(worse) + ')' if worse else ''}; conformal within 3x LSCM's time on "
            f"{len(meshes) - len(slow)} of {len(meshes)}{' (not on ' + ', '.join(slow) + ')' if slow else ''}; "
            f"harmonic at most libigl's time on {len(meshes) - len(behind)} of {len(meshes)}"
            f"{' (slower on ' + ', '.join(behind) + ', libigl ratio)' if behind else ''}."
        )
    return out


def section_parameterize(args, log) -> str:
    import scipy.sparse as sp

    from geodesia.surface.factor import SparseSolver

    meshes = load_meshes(PARAM_MESHES, log)
    backends = [("superlu", _without_cholmod)]
    if SparseSolver(sp.identity(2, format="csc")).backend == "cholmod":
        import contextlib

        backends.insert(0, ("cholmod", contextlib.nullcontext))
    rows = []
    for backend, context in backends:
        with context():
            for label, mesh in meshes:
                rows += _param_rows(label, mesh, args.repeat, backend, log)
    return "\n".join([
        "## Parameterization (`surface/parameterization.py`, `surface/measures.py`)",
        "",
        "`parameterize(mesh, method)` on a fresh TriMesh (its cached geometry and topology checks inside the clock; "
        "the distortion report, computed on first use, outside it) vs libigl 2.6.3 from the arrays: "
        "`igl.harmonic(V, F, bnd, igl.map_vertices_to_circle(V, bnd), 1)` with `bnd = igl.boundary_loop(F)`, and "
        "`igl.lscm` pinned at the same two boundary vertices as geodesia's LSCM (the farthest pair, at (0, 0) and "
        "(d, 0)). Time: median of --repeat runs, ms, geodesia's and libigl's runs taking turns; ratio = libigl time / "
        "geodesia time (> 1: geodesia faster). "
        "sigma1/sigma2: area-weighted mean over the faces of each map's Jacobian singular-value ratio, "
        "flips: faces with a non-positive signed uv area, both measured by `geodesia.surface.measures.distortion`. "
        "backend: the sparse factorisation of `surface/factor.py` (CHOLMOD from scikit-sparse when importable, "
        "else SuperLU).",
        "",
        _table(["mesh", "faces", "backend", "method", "geodesia ms", "geodesia sigma1/sigma2", "geodesia flips",
                "libigl ms", "libigl ratio", "libigl sigma1/sigma2", "libigl flips", "conformal"], rows),  # fmt: skip
        "",
        "Targets (from this run's rows):",
        "",
        *_param_summary(rows),
        "",
        "Reading: geodesia's harmonic and LSCM maps are libigl's (the same sigma1/sigma2 and the same flips, 4 on the "
        "mannequin for both). The conformal map never flips and is more conformal than LSCM: where LSCM has no flip it "
        "starts there and a few L-BFGS iterations on the MIPS energy reuse LSCM's own factorisation; on the mannequin, "
        "where LSCM and the harmonic map fold, it starts from Tutte's map moved toward LSCM as far as no face collapses, "
        "and a few L-BFGS iterations preconditioned by the projected MIPS Hessian there (one more factorisation, a "
        "looser stopping rule). On the large meshes the sparse "
        "factorisation is most of the fixed-boundary and LSCM times (LSCM's system is twice the size: about three "
        "times the work); below a few thousand faces a fixed few ms of Python and scipy.sparse overhead dominates. "
        "CHOLMOD (scikit-sparse, optional) was importable here only as scikit-sparse 0.4.15 built against Debian's "
        "SuiteSparse 5.12 on PYTHONPATH. The machine is shared (2 cores, other jobs running): times moved by up to 2x "
        "between runs, so the ratios of one run are the meaningful numbers.",
    ])


SECTIONS: dict[str, Callable] = {"laplacian": section_laplacian, "parameterize": section_parameterize}


# ---- results file --------------------------------------------------------------------------
def _versions() -> str:
    import subprocess
    from importlib import metadata

    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = ""
    vers = [f"geodesia at commit {commit or '?'}"]
    for dist in ("numpy", "scipy", "libigl", "robust-laplacian"):
        try:
            vers.append(f"{dist} {metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            vers.append(f"{dist} -")
    return ", ".join(vers)


def write_section(path: Path, name: str, body: str, command: str) -> None:
    """Replace (or append) the block of section ``name`` in the results file."""
    stamp = (f"Run {_dt.datetime.now(_dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node() or '?'} ({platform.machine()}, "
             f"Python {platform.python_version()}); {_versions()}. Command: `{command}`")  # fmt: skip
    block = f"<!-- section: {name} -->\n{body}\n\n{stamp}\n<!-- end: {name} -->"
    head = ("# geodesia.surface vs peers\n\nOne section per part (`python benchmarks/bench_surface.py --section NAME`). "
            "The machine is shared and noisy: compare ratios within one run only.\n")  # fmt: skip
    text = path.read_text() if path.exists() else head
    pattern = re.compile(rf"<!-- section: {re.escape(name)} -->.*?<!-- end: {re.escape(name)} -->", re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(text)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--section", choices=sorted(SECTIONS), action="append", help="run these sections (default: all)")
    ap.add_argument("--quick", action="store_true", help="smaller cases")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default=str(RESULTS))
    args = ap.parse_args(argv)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    for name in args.section or sorted(SECTIONS):
        body = SECTIONS[name](args, log)
        command = f"python benchmarks/bench_surface.py --section {name}" + (" --quick" if args.quick else "")
        write_section(Path(args.out), name, body, command)
        log(f"wrote section {name} of {args.out}")


if __name__ == "__main__":
    main()

"""Triangle meshes on disk: OFF, OBJ (read and written here), PLY (read here, written by
pyvista), VTP, VTK and STL (through pyvista, an optional dependency)."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from ..mesh.trimesh import TriMesh
from ._atomic import atomic_path, write_text
from .ply import read_ply

__all__ = ["read_mesh", "write_mesh"]

_PYVISTA = (".ply", ".vtp", ".vtk", ".stl")


def read_mesh(path: str | os.PathLike[str], *, repair: bool = False) -> TriMesh:
    """Read a triangle mesh (polygons are fanned into triangles).

    Parameters
    ----------
    path : path-like
        ``.off``, ``.obj`` (vertices and faces; other records ignored), ``.ply`` (ASCII or
        binary, checked against its header before any data are read), or ``.vtp``,
        ``.vtk``, ``.stl`` with pyvista installed.
    repair : bool
        Passed to :class:`~geodesia.TriMesh` (drop degenerate and duplicate faces).

    Examples
    --------
    >>> import tempfile, os, geodesia
    >>> f = os.path.join(tempfile.mkdtemp(), "s.off")
    >>> write_mesh(f, geodesia.TriMesh.icosphere(1))
    >>> read_mesh(f).n_vertices
    42
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such mesh file")
    suffix = p.suffix.lower()
    try:
        if suffix == ".off":
            v, f = _read_off(p)
        elif suffix == ".obj":
            v, f = _read_obj(p)
        elif suffix == ".ply":
            v, f = read_ply(p)  # VTK's reader crashes the process on a truncated file
        elif suffix in _PYVISTA:
            try:
                import pyvista as pv
            except ImportError:
                raise ImportError(f"{p}: reading {suffix} needs pyvista (pip install pyvista)") from None
            data = _vtk_read(p, pv)
            surface = data if isinstance(data, pv.PolyData) else data.extract_surface(algorithm="dataset_surface")
            return TriMesh.from_pyvista(surface, repair=repair)
        else:
            raise ValueError(f"{p}: unknown mesh format {suffix!r} (.off, .obj, {', '.join(_PYVISTA)})")
    except (ValueError, IndexError) as exc:
        if str(exc).startswith(str(p)):
            raise
        raise ValueError(f"{p}: {exc}") from None
    return TriMesh(v, f, repair=repair)


def _vtk_read(p: Path, pv: object) -> object:
    """``pv.read`` with VTK's complaints made errors: a truncated legacy ``.vtk`` is read
    with zeros where data are missing (VTK only warns), a cut STL as an empty mesh."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pyvista's "the reader raised an error": ours below says it
        with pv.VtkErrorCatcher(raise_errors=False, send_to_logging=False) as caught:
            data = pv.read(str(p))
    if caught.events:
        lines = [ln.strip() for e in caught.events for ln in str(e.alert).splitlines() if ln.strip()]
        said = next((ln for ln in lines if not ln.startswith("Generic Warning")), lines[0] if lines else "an error")
        raise ValueError(f"{p}: corrupt or truncated file (VTK: {said})")
    if data.n_points == 0:
        raise ValueError(f"{p}: no vertices read (an empty, truncated or corrupt file)")
    return data


def _fan(poly: list[int]) -> list[list[int]]:
    return [[poly[0], poly[k], poly[k + 1]] for k in range(1, len(poly) - 1)]


def _read_off(p: Path) -> tuple[np.ndarray, np.ndarray]:
    words = []
    for line in p.read_text(encoding="utf-8", errors="replace").splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            words.extend(line.split())
    if not words or not words[0].upper().endswith("OFF"):
        raise ValueError("not an OFF file (no OFF header)")
    try:
        nv, nf = int(words[1]), int(words[2])  # (COFF, NOFF...: the same counts follow)
    except (IndexError, ValueError):
        raise ValueError(f"corrupt OFF header {' '.join(words[:4])!r} (expected OFF, then the vertex and face counts)") from None
    k = 4
    if nv < 0 or nf < 0 or len(words) < k + 3 * nv + nf:
        raise ValueError(f"truncated OFF: the header declares {nv} vertices and {nf} faces, the file holds {len(words)} numbers")
    v = np.asarray(words[k : k + 3 * nv], dtype=np.float64).reshape(nv, 3)
    k += 3 * nv
    faces: list[list[int]] = []
    for j in range(nf):
        n = int(words[k]) if k < len(words) else -1
        if n < 3 or k + 1 + n > len(words):
            raise ValueError(f"truncated OFF: face {j} of the {nf} declared {'is cut short' if n >= 3 else 'is missing'}")
        faces.extend(_fan([int(x) for x in words[k + 1 : k + 1 + n]]))
        k += 1 + n
    return v, np.asarray(faces, dtype=np.int64).reshape(-1, 3)


def _read_obj(p: Path) -> tuple[np.ndarray, np.ndarray]:
    verts, faces = [], []
    for n, line in enumerate(p.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            if len(parts) < 4:
                raise ValueError(f"line {n}: a vertex with {len(parts) - 1} coordinates (a truncated file?)")
            verts.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            if len(parts) < 4:
                raise ValueError(f"line {n}: a face with {len(parts) - 1} vertices (a truncated file?)")
            idx = [int(t.split("/")[0]) for t in parts[1:]]
            idx = [i - 1 if i > 0 else len(verts) + i for i in idx]  # 1-based, or relative
            faces.extend(_fan(idx))
    return np.asarray(verts, dtype=np.float64).reshape(-1, 3), np.asarray(faces, dtype=np.int64).reshape(-1, 3)


def write_mesh(path: str | os.PathLike[str], mesh: TriMesh) -> None:
    """Write a triangle mesh atomically: ``.off``, ``.obj``, or with pyvista ``.ply``,
    ``.vtp``, ``.vtk``, ``.stl`` (see :func:`read_mesh`).

    Parameters
    ----------
    path : str or os.PathLike
        The suffix chooses the format.
    mesh : TriMesh

    Raises
    ------
    TypeError
        ``mesh`` is not a :class:`~geodesia.TriMesh`.
    ValueError
        An unknown suffix.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import geodesia as geo
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "sphere.off"
    >>> geo.io.write_mesh(path, geo.TriMesh.icosphere(1))
    >>> geo.io.read_mesh(path).n_vertices
    42
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a TriMesh, got {type(mesh).__name__}")
    p = Path(path)
    suffix = p.suffix.lower()
    v, f = mesh.vertices, mesh.faces
    if suffix == ".off":
        lines = ["OFF", f"{len(v)} {len(f)} 0"]
        lines += [f"{a:.9g} {b:.9g} {c:.9g}" for a, b, c in v] + [f"3 {a} {b} {c}" for a, b, c in f]
        write_text(p, "\n".join(lines) + "\n")
    elif suffix == ".obj":
        lines = ["# written by geodesia"] + [f"v {a:.9g} {b:.9g} {c:.9g}" for a, b, c in v]
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
        write_text(p, "\n".join(lines) + "\n")
    elif suffix in _PYVISTA:
        try:
            import pyvista  # noqa: F401
        except ImportError:
            raise ImportError(f"{p}: writing {suffix} needs pyvista (pip install pyvista)") from None
        with atomic_path(p, suffix) as tmp:
            mesh.to_pyvista().save(str(tmp))
    else:
        raise ValueError(f"{p}: unknown mesh format {suffix!r} (.off, .obj, {', '.join(_PYVISTA)})")

"""PLY meshes: ASCII and binary read back exactly, and a truncated or corrupt file is a
ValueError naming it (VTK's reader crashed the process on such files)."""

import subprocess
import sys

import numpy as np
import pytest

from geodesia import TriMesh
from geodesia.io import read_mesh, write_mesh


def _header(fmt, nv, nf, extra=""):
    return (f"ply\nformat {fmt} 1.0\ncomment test\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            f"property float z\n{extra}element face {nf}\nproperty list uchar int vertex_indices\nend_header\n").encode()  # fmt: skip


def _binary(mesh, order="<"):
    v = mesh.vertices.astype(order + "f4")
    rec = np.zeros(len(mesh.faces), [("n", "u1"), ("i", order + "i4", (3,))])
    rec["n"], rec["i"] = 3, mesh.faces
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    return _header(fmt, len(v), len(rec)) + v.tobytes() + rec.tobytes()


def _ascii(mesh):
    rows = [f"{a:.9g} {b:.9g} {c:.9g}" for a, b, c in mesh.vertices] + [f"3 {a} {b} {c}" for a, b, c in mesh.faces]
    return _header("ascii", mesh.n_vertices, len(mesh.faces)) + ("\n".join(rows) + "\n").encode()


@pytest.mark.parametrize("make", [_ascii, _binary, lambda m: _binary(m, ">")], ids=["ascii", "little", "big"])
def test_ply_reads_back_exactly(tmp_path, make):
    mesh = TriMesh.icosphere(1)
    f = tmp_path / "s.ply"
    f.write_bytes(make(mesh))
    back = read_mesh(f)
    np.testing.assert_allclose(back.vertices, mesh.vertices, atol=1e-6)
    np.testing.assert_array_equal(back.faces, mesh.faces)


def test_ply_quads_and_extra_properties_are_fanned(tmp_path):
    f = tmp_path / "q.ply"
    head = _header("ascii", 4, 1).replace(b"element face 1\nproperty list uchar int vertex_indices\n",
                                          b"element face 1\nproperty uchar flag\nproperty list uchar int vertex_indices\n")  # fmt: skip
    f.write_bytes(head + b"0 0 0\n1 0 0\n1 1 0\n0 1 0\n7 4 0 1 2 3\n")
    assert read_mesh(f).faces.tolist() == [[0, 1, 2], [0, 2, 3]]


@pytest.mark.parametrize("cut", [0.3, 0.6, 0.99])
@pytest.mark.parametrize("make", [_ascii, _binary], ids=["ascii", "binary"])
def test_truncated_ply_names_the_counts(tmp_path, make, cut):
    data = make(TriMesh.icosphere(1))
    f = tmp_path / "s.ply"
    f.write_bytes(data[: int(len(data) * cut)])
    with pytest.raises(ValueError, match=r"s\.ply: (truncated PLY|corrupt PLY|not a PLY file)"):
        read_mesh(f)


def test_ply_counts_larger_than_the_file_are_refused_before_reading(tmp_path):
    data = _binary(TriMesh.icosphere(1)).replace(b"element vertex 42", b"element vertex 999999999")
    f = tmp_path / "s.ply"
    f.write_bytes(data)
    with pytest.raises(
        ValueError, match=r"s\.ply: truncated PLY: element 'vertex' \(999999999 items\) needs 11999999988 more bytes"
    ):
        read_mesh(f)


def test_corrupt_ply_fails_cleanly_in_a_subprocess(tmp_path):
    """Cut, flipped and inserted bytes: every file reads or raises ValueError; none crashes."""
    data = _binary(TriMesh.icosphere(1))
    rng = np.random.default_rng(3)
    for k in range(40):
        d = bytearray(data)
        if k % 2:
            d = d[: rng.integers(0, len(d))]
        else:
            for _ in range(5):
                d[rng.integers(0, len(d))] = rng.integers(0, 256)
        (tmp_path / f"c{k}.ply").write_bytes(bytes(d))
    code = ("import sys, glob\nfrom geodesia.io import read_mesh\nfor f in sorted(glob.glob(sys.argv[1] + '/*.ply')):\n"
            "    try:\n        read_mesh(f)\n    except ValueError:\n        pass\nprint('done')")  # fmt: skip
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip() == "done"


VTK_CHECK = """
import sys
from pathlib import Path
from geodesia import TriMesh
from geodesia.io import read_mesh, write_mesh
folder = Path(sys.argv[1])
mesh = TriMesh.icosphere(1)
for suffix in (".vtk", ".stl", ".vtp"):
    f = folder / f"s{suffix}"
    write_mesh(f, mesh)
    assert read_mesh(f).n_faces == mesh.n_faces
    data = f.read_bytes()
    for cut in (0.3, 0.7, 0.95):
        g = folder / f"cut{int(cut * 100)}{suffix}"
        g.write_bytes(data[: int(len(data) * cut)])
        try:
            read_mesh(g, repair=True)
        except ValueError as exc:
            assert str(exc).startswith(str(g)), exc
            print(g.name, "error", "corrupt or truncated" in str(exc) or "no vertices read" in str(exc))
        else:
            print(g.name, "read")
"""


def test_truncated_vtk_stl_vtp_are_errors_not_zero_filled_meshes(tmp_path):
    """A legacy .vtk cut short is read by VTK with zeros for the missing faces (repair=True
    then dropped them and kept a mesh with a hole); VTK's warnings are errors now."""
    pytest.importorskip("pyvista")
    r = subprocess.run([sys.executable, "-c", VTK_CHECK, str(tmp_path)], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.split("\n")[:-1]
    assert len(lines) == 9 and all(line.endswith("error True") for line in lines), r.stdout


@pytest.mark.parametrize("cut", [0.2, 0.5, 0.8, 0.99])
def test_truncated_off_names_the_declared_counts(tmp_path, cut):
    f = tmp_path / "s.off"
    write_mesh(f, TriMesh.icosphere(1))
    data = f.read_text()
    f.write_text(data[: int(len(data) * cut)])
    with pytest.raises(
        ValueError, match=r"s\.off: truncated OFF: (the header declares 42 vertices and 80 faces|face \d+ of the 80)"
    ):
        read_mesh(f)


@pytest.mark.parametrize(("line", "what"), [("v 0.5 0.25", "a vertex with 2 coordinates"), ("f 1 2", "a face with 2 vertices")])
def test_obj_lines_cut_short_are_errors_naming_the_line(tmp_path, line, what):
    f = tmp_path / "s.obj"
    write_mesh(f, TriMesh.icosphere(1))
    f.write_text(f.read_text() + line)
    n = len(f.read_text().splitlines())
    with pytest.raises(ValueError, match=rf"s\.obj: line {n}: {what} \(a truncated file\?\)"):
        read_mesh(f)

"""Mesh files: OFF/OBJ here, PLY/VTP through pyvista; the shared datasets' meshes load."""

from pathlib import Path

import numpy as np
import pytest

import geodesia
from geodesia.io import read_mesh, write_mesh

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "datasets"


@pytest.mark.parametrize("suffix", [".off", ".obj", ".ply", ".vtp"])
def test_round_trip(tmp_path, suffix):
    if suffix in (".ply", ".vtp"):
        pytest.importorskip("pyvista")
    m = geodesia.TriMesh.icosphere(2)
    write_mesh(tmp_path / f"m{suffix}", m)
    back = read_mesh(tmp_path / f"m{suffix}")
    np.testing.assert_allclose(back.vertices, m.vertices, atol=1e-6)
    np.testing.assert_array_equal(back.faces, m.faces)


def test_polygons_are_fanned_and_errors_name_the_file(tmp_path):
    f = tmp_path / "quad.obj"
    f.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/2 3/3 4/4\n")
    assert read_mesh(f).n_faces == 2
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(ValueError, match="bad.off"):
        read_mesh(bad)
    with pytest.raises(FileNotFoundError, match="nope.off"):
        read_mesh(tmp_path / "nope.off")
    with pytest.raises(ValueError, match="unknown mesh format"):
        write_mesh(tmp_path / "a.xyz", geodesia.TriMesh.icosphere(0))
    with pytest.raises(TypeError, match="mesh"):
        write_mesh(tmp_path / "a.off", "mesh")


@pytest.mark.skipif(not DATA.is_dir(), reason="needs ../shared/datasets")
@pytest.mark.parametrize("name", ["peyre_meshes/elephant-50kv.off", "libigl_tutorial_meshes/bunny.off", "libigl_tutorial_meshes/camel_b.obj"])
def test_shared_meshes_load(name):
    m = read_mesh(DATA / name, repair=True)
    assert m.n_vertices > 1000 and m.n_faces > 1000

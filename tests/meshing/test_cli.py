"""``geodesia mesh``, ``compress`` and ``decompress``, run in process."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from geodesia.cli import main
from geodesia.io import read_mesh
from geodesia.meshing import cartoon_image, decompress, psnr


@pytest.fixture
def png(tmp_path):
    path = tmp_path / "cartoon.png"
    Image.fromarray(np.round(cartoon_image(48, seed=8)).astype(np.uint8)).save(path)
    return path


def test_mesh_writes_a_lifted_mesh_and_its_rendering(png, tmp_path, capsys):
    out, render = tmp_path / "m.obj", tmp_path / "r.png"
    assert main(["mesh", str(png), "--vertices", "60", "--lift", "0.5", "-o", str(out), "--render", str(render)]) == 0
    m = read_mesh(out)
    assert m.n_vertices == 60 and np.ptp(m.vertices[:, 2]) > 10
    assert np.asarray(Image.open(render)).shape == (48, 48)
    assert "60 vertices" in capsys.readouterr().out


def test_compress_then_decompress(png, tmp_path):
    stream, back = tmp_path / "c.gtri", tmp_path / "b.png"
    assert main(["compress", str(png), "--bpp", "0.5", "-o", str(stream)]) == 0
    data = stream.read_bytes()
    assert abs(8 * len(data) / 48**2 - 0.5) <= 0.02 * 0.5
    assert main(["decompress", str(stream), "-o", str(back)]) == 0
    img = np.asarray(Image.open(back))
    assert np.array_equal(img, decompress(data)) and psnr(img, np.asarray(Image.open(png))) > 25


def test_usage_and_data_errors_exit_cleanly(png, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["mesh", str(png), "--vertices", "3", "-o", str(tmp_path / "m.obj")])
    assert exc.value.code == 2 and "--vertices" in capsys.readouterr().err
    bad = tmp_path / "bad.gtri"
    bad.write_bytes(b"GT\x02\x00")
    assert main(["decompress", str(bad), "-o", str(tmp_path / "x.png")]) == 1
    assert "truncated header" in capsys.readouterr().err

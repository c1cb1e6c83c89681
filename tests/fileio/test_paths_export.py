"""Path export: SWC (tree/forest, physical units, radii), CSV, VTP; atomic writes."""

import numpy as np
import pytest

import geodesia
from geodesia import IsotropicMetric, minimal_path
from geodesia.io import read_swc, write_csv, write_swc, write_vtp


def _paths():
    m = IsotropicMetric(np.ones((30, 40)), spacing=(0.5, 0.25), origin=(10.0, -2.0)).with_radius(np.full((30, 40), 0.7))
    main = minimal_path(m, [[5, 2], [5, 35]])
    branch = minimal_path(m, [[5, 20], [25, 20]])
    alone = minimal_path(m, [[28, 2], [28, 10]])
    return main, branch, alone


def test_swc_tree_in_physical_units(tmp_path):
    main, branch, alone = _paths()
    f = tmp_path / "trace.swc"
    rows = write_swc(f, [main, branch, alone])
    back = read_swc(f)
    np.testing.assert_allclose(back, rows, rtol=1e-5, atol=1e-5)
    assert (rows[:, 0] == np.arange(1, len(rows) + 1)).all()
    roots = np.flatnonzero(rows[:, 6] == -1)
    assert roots.tolist() == [0, len(main) + len(branch)]  # main and the lone path
    # the branch hangs on the main path's node nearest to its first point
    first_branch = len(main)
    parent = int(rows[first_branch, 6]) - 1
    assert parent < len(main)
    np.testing.assert_allclose(rows[parent, 2:5], rows[first_branch, 2:5], atol=0.5)
    # x is the last numpy axis, y the first (2D), z = 0; physical coordinates
    np.testing.assert_allclose(rows[0, 2:5], [-2.0 + 2 * 0.25, 10.0 + 5 * 0.5, 0.0])
    np.testing.assert_allclose(rows[:, 5], 0.7)
    assert (rows[:, 1] == 3).all()
    assert (rows[:, 6] < rows[:, 0]).all()  # parents before children


def test_swc_forest_types_and_default_radius(tmp_path):
    p = minimal_path(np.ones((5, 9)), [[2, 1], [2, 7]])
    rows = write_swc(tmp_path / "a.swc", [p, p], tree=False, structure="axon", radius=2.5)
    assert (rows[:, 6] == -1).sum() == 2 and (rows[:, 1] == 2).all() and (rows[:, 5] == 2.5).all()
    with pytest.raises(ValueError, match="structure"):
        write_swc(tmp_path / "b.swc", p, structure="vessel")
    with pytest.raises(TypeError, match="paths"):
        write_swc(tmp_path / "b.swc", [p, "p"])
    with pytest.raises(ValueError, match="paths"):
        write_swc(tmp_path / "b.swc", [])
    assert not (tmp_path / "b.swc").exists()


def test_read_swc_rejects_malformed_files(tmp_path):
    f = tmp_path / "bad.swc"
    f.write_text("1 1 0 0 0 1 -1\n2 3 1 0 0\n")
    with pytest.raises(ValueError, match="line 2"):
        read_swc(f)
    f.write_text("1 1 0 0 0 1 5\n")
    with pytest.raises(ValueError, match="parent 5"):
        read_swc(f)


def test_csv_columns(tmp_path):
    main, branch, _ = _paths()
    f = tmp_path / "t.csv"
    write_csv(f, [main, branch])
    import csv

    rows = list(csv.DictReader(f.read_text().splitlines()))
    assert len(rows) == len(main) + len(branch)
    assert rows[0]["path"] == "0" and rows[-1]["path"] == "1"
    assert float(rows[0]["x"]) == pytest.approx(-1.5) and float(rows[0]["radius"]) == pytest.approx(0.7)
    assert sum(int(r["waypoint"]) for r in rows) == 4


def test_vtp_round_trip(tmp_path):
    pv = pytest.importorskip("pyvista")
    main, branch, _ = _paths()
    f = tmp_path / "t.vtp"
    write_vtp(f, [main, branch])
    poly = pv.read(f)
    assert poly.n_points == len(main) + len(branch) and poly.n_lines == 2
    np.testing.assert_allclose(poly.point_data["radius"], 0.7)


def test_failed_writes_leave_nothing(tmp_path, monkeypatch):
    p = minimal_path(np.ones((5, 9)), [[2, 1], [2, 7]])
    with pytest.raises(FileNotFoundError, match="does not exist"):
        write_swc(tmp_path / "missing" / "a.swc", p)
    f = tmp_path / "keep.csv"
    f.write_text("old")
    import geodesia.io._atomic as atomic

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(atomic.os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        write_csv(f, p)
    assert f.read_text() == "old"
    assert [x.name for x in tmp_path.iterdir()] == ["keep.csv"]  # no temporary left


def test_path_geometry_helpers():
    p = geodesia.minimal_path(np.ones((5, 30)), [[2, 0], [2, 29]], spacing=2.0)
    assert p.length == pytest.approx(58.0)
    q = p.resample(4.0)
    assert q.length == pytest.approx(58.0) and np.allclose(q.segment_lengths, 58.0 / len(q.segment_lengths))
    assert q.waypoints.tolist() == [0, len(q) - 1]
    with pytest.raises(ValueError, match="step"):
        p.resample(0)

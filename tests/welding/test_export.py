import numpy as np
import pytest

from weldsph.welding.export import ExportError, SnapshotSeries, read_pvd, read_vtu, write_vtu


def test_vtu_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    n = 257
    pos = rng.random((n, 3)).astype(np.float32)
    T = rng.uniform(300, 2500, n).astype(np.float32)
    phase = rng.integers(0, 3, n).astype(np.uint8)
    vel = rng.normal(size=(n, 3)).astype(np.float32)
    mat = rng.integers(0, 3, n).astype(np.int32)
    f = write_vtu(tmp_path / "s.vtu", pos, temperature=T, phase=phase, velocity=vel, material_id=mat,
                  fixed=np.zeros(n, bool))
    m = read_vtu(f)
    np.testing.assert_allclose(m.points, pos)
    np.testing.assert_array_equal(m.point_data["temperature"], T)
    np.testing.assert_array_equal(m.point_data["phase"], phase)
    np.testing.assert_array_equal(m.point_data["velocity"], vel)
    np.testing.assert_array_equal(m.point_data["material_id"], mat)
    assert m.cells[0].type == "vertex" and len(m.cells[0].data) == n


def test_series_index(tmp_path):
    s = SnapshotSeries(tmp_path / "run", "particles")
    for k in range(3):
        s.write(0.05 * k, np.full((4, 3), k, np.float32), temperature=np.full(4, 300.0 + k))
    entries = read_pvd(s.pvd_path)
    assert [t for t, _ in entries] == pytest.approx([0.0, 0.05, 0.1])
    last = read_vtu(entries[-1][1])
    assert float(last.point_data["temperature"][0]) == 302.0
    with pytest.raises(ExportError, match="increase"):
        s.write(0.05, np.zeros((1, 3)))


def test_bad_export_input(tmp_path):
    with pytest.raises(ExportError, match="positions"):
        write_vtu(tmp_path / "x.vtu", np.zeros((3, 2)))
    with pytest.raises(ExportError, match="temperature"):
        write_vtu(tmp_path / "x.vtu", np.zeros((3, 3)), temperature=np.zeros(4))

import numpy as np
import pytest
import trimesh

from weldsph.welding.meshfill import MeshError, fill_mesh, mesh_part, mesh_problems, repair_mesh
from weldsph.scenarios.loader import SCENARIO_DIR

L = 0.02  # 20 mm
H = L / 40


def test_cube_count_matches_volume():
    for offset in (0.0, 0.3 * H, L / 2):
        m = trimesh.creation.box((L, L, L))
        m.apply_translation((offset, offset / 3, offset / 7))
        f = fill_mesh(m, H)
        assert f.count == pytest.approx((L / H) ** 3, rel=0.03)
        assert f.axis_disagreement <= 0.001 * f.count


def test_sphere_count_matches_volume():
    s = trimesh.creation.icosphere(4, radius=L / 2)
    f = fill_mesh(s, H)
    assert f.count == pytest.approx(s.volume / H ** 3, rel=0.02)
    r = np.linalg.norm(f.positions, axis=1)
    assert r.max() <= L / 2 + 1e-9


def test_torus_has_its_hole_empty():
    t = trimesh.creation.torus(major_radius=L / 2, minor_radius=L / 6)
    f = fill_mesh(t, H)
    assert f.count == pytest.approx(t.volume / H ** 3, rel=0.03)
    assert not np.any(np.linalg.norm(f.positions[:, :2], axis=1) < L / 2 - L / 6 - 1e-9)


def _holed_sphere():
    s = trimesh.creation.icosphere(3, radius=L / 2)
    s.update_faces(np.arange(len(s.faces)) >= 4)
    s.remove_unreferenced_vertices()
    return s


def test_mesh_with_a_hole_is_refused_clearly():
    s = _holed_sphere()
    assert any("not watertight" in p for p in mesh_problems(s))
    with pytest.raises(MeshError, match="not watertight.*repair=True"):
        fill_mesh(s, H)


def test_repair_fills_the_hole_and_says_so():
    s = _holed_sphere()
    f = fill_mesh(s, H, repair=True)
    assert any("filled" in r and "hole" in r for r in f.repairs)
    closed = trimesh.creation.icosphere(3, radius=L / 2)
    assert f.count == pytest.approx(closed.volume / H ** 3, rel=0.02)


def test_repair_of_flipped_normals_and_winding():
    s = trimesh.creation.icosphere(3, radius=L / 2)
    inv = s.copy()
    inv.invert()
    with pytest.raises(MeshError, match="inward"):
        fill_mesh(inv, H)
    fixed, report = repair_mesh(inv)
    assert "inverted all normals" in " ".join(report) and fixed.volume > 0
    mixed = s.copy()
    mixed.faces[:30] = mixed.faces[:30, ::-1]
    with pytest.raises(MeshError, match="winding"):
        fill_mesh(mixed, H)
    f = fill_mesh(mixed, H, repair=True)
    assert any("flipped 30 faces" in r for r in f.repairs)
    assert f.count == pytest.approx(s.volume / H ** 3, rel=0.02)


def test_flat_mesh_has_no_volume(tmp_path):
    square = trimesh.Trimesh([[0, 0, 0], [L, 0, 0], [L, L, 0], [0, L, 0]], [[0, 1, 2], [0, 2, 3]])
    with pytest.raises(MeshError):
        fill_mesh(square, H)
    with pytest.raises(MeshError):
        fill_mesh(square, H, repair=True)


def test_file_formats_and_errors(tmp_path):
    s = trimesh.creation.icosphere(3, radius=10.0)  # mm
    for ext in ("stl", "ply", "obj"):
        f = tmp_path / f"ball.{ext}"
        s.export(f)
        ps, fill = mesh_part(f, 1e-3, scale=1e-3)
        assert len(ps) == pytest.approx(s.volume * 1e-9 / 1e-9, rel=0.05)
        assert ps.positions[:, 2].min() > 0  # placed on the table
    with pytest.raises(MeshError, match="not found"):
        mesh_part(tmp_path / "nope.stl", 1e-3)
    bad = tmp_path / "bad.txt"
    bad.write_text("hello")
    with pytest.raises(MeshError, match="unsupported mesh format"):
        mesh_part(bad, 1e-3)


def test_shipped_bunny_is_closed_and_has_a_notch():
    ps, fill = mesh_part(SCENARIO_DIR / "meshes" / "bunny_like.obj", 1e-3, scale=1e-3)
    assert fill.repairs == [] and fill.axis_disagreement == 0
    assert len(ps) == pytest.approx(fill.mesh_volume / 1e-9, rel=0.02)
    # a slice across the back: the top surface dips at y = 0 (the gap to fill)
    p = ps.positions
    sl = np.abs(p[:, 0] + 0.006) < 0.6e-3
    top_centre = p[sl & (np.abs(p[:, 1]) < 1e-3), 2].max()
    top_side = p[sl & (np.abs(np.abs(p[:, 1]) - 4e-3) < 1e-3), 2].max()
    assert top_side - top_centre >= 2e-3

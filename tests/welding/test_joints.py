import math

import numpy as np
import pytest

from weldsph.scenarios.loader import SCENARIO_DIR
from weldsph.welding.joints import JOINTS, domain_for, joint_setup
from weldsph.welding.workpieces import WorkpieceError

DIMS = {"length": 0.03, "width": 0.01, "thickness": 0.004, "gap": 1e-3, "groove_angle": math.radians(60),
        "overlap": 0.006}


@pytest.mark.parametrize("joint", JOINTS)
def test_every_gateway_joint_builds_with_a_path_aimed_at_it(joint, tmp_path):
    mesh = SCENARIO_DIR / "meshes" / "bunny_like.obj" if joint == "mesh" else None
    dims = DIMS if joint != "mesh" else {}
    if mesh is not None:
        # the gateway stores uploaded meshes in metres; scale the mm bunny into a copy
        import trimesh
        m = trimesh.load(mesh, force="mesh")
        m.apply_scale(1e-3)
        mesh = tmp_path / "bunny_m.stl"
        m.export(mesh)
    s = joint_setup(joint, dims, 1e-3, "mild_steel", travel_speed=0.005, mesh_path=mesh)
    assert len(s.workpiece) > 100 and np.all(s.table.fixed)
    assert s.table.positions[:, 2].max() < s.workpiece.positions[:, 2].min()
    lo, hi = domain_for(s)
    assert np.all(s.workpiece.positions > lo) and np.all(s.workpiece.positions < hi)
    assert s.path.travel_speed(s.path.duration / 2) == pytest.approx(0.005)
    work = s.workpiece.positions.astype(np.float64)
    for t in np.linspace(0, s.path.duration, 7):
        tip, ax = s.path.pose(t)
        rel = work - tip
        along = rel @ ax
        perp = np.linalg.norm(rel - along[:, None] * ax, axis=1)
        hit = (along > 0) & (along < 0.02) & (perp < 1.6e-3)
        assert hit.any(), f"{joint}: torch at {tip} misses"


def test_bad_joint_specs():
    with pytest.raises(WorkpieceError, match="unknown joint"):
        joint_setup("scarf", DIMS, 1e-3)
    with pytest.raises(WorkpieceError, match="unknown dimensions"):
        joint_setup("butt", {**DIMS, "height": 1.0}, 1e-3)
    with pytest.raises(WorkpieceError, match="groove_angle"):
        joint_setup("v_groove", {**DIMS, "groove_angle": 0.0}, 1e-3)
    with pytest.raises(WorkpieceError, match="mesh"):
        joint_setup("mesh", {}, 1e-3)

import math

import numpy as np
import pytest

from weldsph.welding.materials import get_material
from weldsph.welding.workpieces import (ParticleSet, WorkpieceError, butt_bars, lap_joint, lattice_in_box, plate,
                                        t_joint, table, v_groove)

H = 0.5e-3


def _count_ok(ps, volume, rel=0.03):
    assert len(ps) == pytest.approx(volume / ps.spacing ** 3, rel=rel)


def test_common_format():
    ps = butt_bars(0.02, 0.005, 0.003, 1e-3, H, material="stainless_304", clamp_width=1e-3)
    assert ps.positions.dtype == np.float32 and ps.positions.shape[1] == 3
    assert ps.material_id.dtype == np.int32 and np.all(ps.material_id == get_material("stainless_304").id)
    assert ps.fixed.dtype == bool and ps.part_id.dtype == np.int32
    assert ps.part_names == ["bar_left", "bar_right"]
    # lattice points are cell centres of the global lattice
    frac = ps.positions / H - 0.5
    assert np.allclose(frac, np.round(frac), atol=1e-3)


def test_butt_bars_count_gap_and_clamp():
    L, W, T, g = 0.03, 0.008, 0.003, 1.5e-3
    ps = butt_bars(L, W, T, g, H, clamp_width=2e-3)
    _count_ok(ps, 2 * L * W * T)
    y = ps.positions[:, 1]
    assert np.all(np.abs(y) >= g / 2 - 1e-9)  # nothing in the gap
    assert np.min(y[ps.part("bar_right")]) - np.max(y[ps.part("bar_left")]) >= g
    edge_distance = g / 2 + W - np.abs(y)
    assert np.all(edge_distance[ps.fixed] <= 2e-3 + H / 2) and np.all(edge_distance[~ps.fixed] >= 2e-3 - H / 2)
    assert 0 < ps.fixed.sum() < len(ps)
    assert ps.positions[:, 2].min() > 0  # stands on the table top z = 0


def test_v_groove_angle_root_gap_and_face():
    L, W, T, ang, gap, rf = 0.02, 0.01, 0.006, 60.0, 1e-3, 1e-3
    ps = v_groove(L, W, T, ang, gap, rf, 0.25e-3)
    tan_half = math.tan(math.radians(ang / 2))
    vol_plates = 2 * L * (W * T - 0.5 * (T - rf) ** 2 * tan_half)
    _count_ok(ps, vol_plates)
    right = ps.positions[ps.part("plate_right")]
    zs = np.unique(np.round(right[:, 2], 7))
    inner = np.array([right[np.isclose(right[:, 2], z, atol=1e-7), 1].min() for z in zs])
    # root face: vertical below rf, bevel above; slope of inner edge vs z = tan(angle/2)
    assert np.all(np.abs(inner[zs < rf] - inner[0]) < 1e-9)
    above = zs > rf + 0.25e-3
    slope = np.polyfit(zs[above], inner[above], 1)[0]
    assert slope == pytest.approx(tan_half, rel=0.05)
    assert inner[0] == pytest.approx(gap / 2 + 0.125e-3, abs=1e-7)
    left = ps.positions[ps.part("plate_left")]
    assert np.allclose(np.sort(-left[:, 1]), np.sort(right[:, 1]), atol=1e-7)  # mirror-symmetric


def test_t_joint_and_lap_joint():
    ps = t_joint(0.02, 0.024, 0.004, 0.012, 0.004, H, clamp_width=2e-3)
    _count_ok(ps, 0.02 * (0.024 * 0.004 + 0.012 * 0.004))
    web = ps.positions[ps.part("web")]
    assert web[:, 2].min() > 0.004 and np.all(np.abs(web[:, 1]) < 0.002)
    assert not np.any(ps.fixed[ps.part("web")])
    lap = lap_joint(0.02, 0.01, 0.002, 0.004, H)
    _count_ok(lap, 2 * 0.02 * 0.01 * 0.002)
    up, lo = lap.positions[lap.part("plate_upper")], lap.positions[lap.part("plate_lower")]
    assert up[:, 2].min() > lo[:, 2].max()
    overlap = min(up[:, 1].max(), lo[:, 1].max()) - max(up[:, 1].min(), lo[:, 1].min()) + H
    assert overlap == pytest.approx(0.004, abs=1e-7)


def test_plate_table_and_concat():
    pl = plate(0.01, 0.01, 0.002, H)
    tb = table((-0.002, -0.007, -3 * H), (0.012, 0.007, 0.0), H, hole=((0.003, -0.002), (0.007, 0.002)))
    assert np.all(tb.fixed)
    _count_ok(tb, (0.014 * 0.014 - 0.004 * 0.004) * 3 * H, rel=0.01)
    both = ParticleSet.concat([pl, tb])
    assert len(both) == len(pl) + len(tb) and both.part_names == ["plate", "table"]
    assert np.sum(both.part("table")) == len(tb)
    # parts on one lattice: no two particles closer than the spacing
    p = both.positions.astype(np.float64)
    key = np.round(p / H - 0.5).astype(np.int64)
    assert len(np.unique(key, axis=0)) == len(p)


@pytest.mark.parametrize("call, message", [
    (lambda: butt_bars(0.02, 0.005, 0.003, -1e-3, H), "gap"),
    (lambda: butt_bars(0.02, 0.005, 0.003, 1e-3, 0.0), "spacing"),
    (lambda: v_groove(0.02, 0.01, 0.006, 170.0, 1e-3, 1e-3, H), "groove_angle"),
    (lambda: v_groove(0.02, 0.01, 0.006, 60.0, 1e-3, 7e-3, H), "root_face"),
    (lambda: t_joint(0.02, 0.004, 0.004, 0.01, 0.005, H), "web_thickness"),
    (lambda: butt_bars(0.02, 0.1e-3, 0.003, 1e-3, H), "no particles"),
    (lambda: lattice_in_box((0, 0, 0), (1.0, 1.0, 1.0), 1e-5), "coarsen"),
    (lambda: plate(0.01, 0.01, 0.002, H, material="cheese"), "unknown material"),
])
def test_bad_builder_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_workpiece_error_is_value_error():
    assert issubclass(WorkpieceError, ValueError)

import numpy as np
import pytest

from weldsph.welding.paths import (HoldPath, KeyframePath, PathError, PolylinePath, StraightPath, WeavePath,
                                   path_from_spec, read_csv_path, read_gcode_path)


def test_straight_travel_speed_is_exact():
    p = StraightPath((0.0, 0.0, 0.005), (0.03, 0.01, 0.005), speed=0.006)
    t = np.linspace(0.01, p.duration - 0.01, 50)
    np.testing.assert_allclose(p.travel_speed(t), 0.006, rtol=1e-9)
    assert p.duration == pytest.approx(np.hypot(0.03, 0.01) / 0.006)
    tip, axis = p.pose(p.duration / 2)
    np.testing.assert_allclose(tip, (0.015, 0.005, 0.005))
    np.testing.assert_allclose(axis, (0, 0, -1))
    assert p.arc_on(1.0) and not p.arc_on(-0.1) and not p.arc_on(p.duration + 0.1)
    np.testing.assert_allclose(p.pose(p.duration + 5)[0], (0.03, 0.01, 0.005))


@pytest.mark.parametrize("pattern", ["sine", "zigzag", "triangle", "circle"])
def test_weave_amplitude_and_mean_travel(pattern):
    A, f = 1.5e-3, 2.0
    p = WeavePath((0, 0, 0.005), (0.02, 0, 0.005), 0.004, A, f, pattern)
    t, tip, _, _ = p.sample(1e-4)
    assert np.max(np.abs(tip[:, 1])) == pytest.approx(A, rel=1e-3)
    # over whole periods the lateral offset averages out, the mean travel speed is `speed`
    whole = t <= np.floor(p.duration * f) / f
    assert abs(np.mean(tip[whole, 1])) < 0.02 * A
    assert tip[-1, 0] == pytest.approx(0.02, abs=2 * A if pattern == "circle" else 1e-9)
    # lateral period is 1/f
    k = int(round(0.25 / f / 1e-4))
    assert tip[k, 1] == pytest.approx(A, rel=1e-3)


def test_hold_and_polyline():
    h = HoldPath((0.01, 0, 0.005), 3.0)
    assert h.duration == 3.0 and h.arc_time == 3.0
    assert float(h.travel_speed(1.0)) == 0.0
    pl = PolylinePath([(0, 0, 0), (0.01, 0, 0), (0.01, 0.01, 0)], 0.005)
    assert pl.duration == pytest.approx(4.0)
    np.testing.assert_allclose(pl.pose(3.0)[0], (0.01, 0.005, 0))


def test_keyframes_arc_flags_and_axis_interpolation():
    p = KeyframePath([0, 1, 2], [(0, 0, 0), (1e-2, 0, 0), (2e-2, 0, 0)],
                     [(0, 0, -1), (0, 0, -1), (0, 1, -1)], [True, False])
    assert p.arc_on(0.5) and not p.arc_on(1.5)
    assert p.arc_time == pytest.approx(1.0)
    _, ax = p.pose(2.0)
    np.testing.assert_allclose(ax, np.array([0, 1, -1]) / np.sqrt(2))
    assert np.linalg.norm(p.pose(1.5)[1]) == pytest.approx(1.0)
    with pytest.raises(PathError, match="increase strictly"):
        KeyframePath([0, 1, 1], np.zeros((3, 3)))


GOOD_CSV = """t,x,y,z,ax,ay,az,arc
# a comment
0.0, 0.000, 0.0, 0.005, 0, 0, -1, 1
1.0, 0.005, 0.0, 0.005, 0, 0, -2, 1
2.0, 0.010, 0.0, 0.005, 0, 0.5, -1, off
3.0, 0.015, 0.0, 0.005, 0, 0, -1, 0
"""


def test_csv_good(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text(GOOD_CSV)
    p = read_csv_path(f)
    assert p.duration == 3.0
    assert p.arc_on(0.5) and p.arc_on(1.5) and not p.arc_on(2.5)
    np.testing.assert_allclose(p.pose(1.0)[1], (0, 0, -1))
    np.testing.assert_allclose(p.pose(0.5)[0], (0.0025, 0, 0.005))
    p2 = read_csv_path("0,0,0,0,0,0,-1\n1,0.001,0,0,0,0,-1\n")
    assert p2.duration == 1.0 and p2.arc_on(0.5)


@pytest.mark.parametrize("text, line, message", [
    ("0,0,0,0,0,0,-1\n1,0,0,abc,0,0,-1\n", 2, "not a number"),
    ("0,0,0,0,0,0,-1\n0,0,0,0,0,0,-1\n", 2, "does not increase"),
    ("0,0,0,0,0,0,-1\n1,0,0,0,0,0\n", 2, "expected 7 or 8 columns"),
    ("0,0,0,0,0,0,-1\n1,0,0,0,0,0,0\n", 2, "axis"),
    ("t,x,y,z,ax,ay,az,arc\n0,0,0,0,0,0,-1,1\n\n1,0,0,0,0,0,-1,maybe\n", 4, "arc must be"),
])
def test_csv_bad_line_is_named(tmp_path, text, line, message):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(PathError, match=rf"bad.csv line {line}: .*{message}"):
        read_csv_path(f)


GOOD_GCODE = """%
(WAAM test: one layer, then a dwell)
G21 G90          ; mm, absolute
G0 X10 Y0 Z5
M3               ; arc on
G1 X30 F600      ; 10 mm/s
G4 P0.5
G91
G1 X-10 Y5
M5
G0 Z10
G20
G1 X1 F60        ; inch: 60 in/min
M30
G1 X99
"""


def test_gcode_good():
    p = read_gcode_path(GOOD_GCODE, origin=(0.0, 0.0, 0.0))
    t_first_rapid = np.linalg.norm([10, 0, 5]) * 1e-3 / 0.05
    # rapid: arc off; feed move 20 mm at 10 mm/s = 2 s, arc on
    assert not p.arc_on(t_first_rapid * 0.5)
    t_feed_mid = t_first_rapid + 1.0
    assert p.arc_on(t_feed_mid)
    np.testing.assert_allclose(p.pose(t_feed_mid)[0], (0.020, 0.0, 0.005), atol=1e-12)
    np.testing.assert_allclose(p.travel_speed(t_feed_mid), 0.010, rtol=1e-6)
    # dwell: stationary, arc kept on
    t_dwell = t_first_rapid + 2.0 + 0.25
    assert p.arc_on(t_dwell) and float(p.travel_speed(t_dwell)) == pytest.approx(0.0, abs=1e-9)
    # relative move (G91) X-10 Y5 from (30, 0, 5) -> (20, 5, 5)
    t_rel_end = t_first_rapid + 2.5 + np.hypot(10, 5) * 1e-3 / 0.010
    np.testing.assert_allclose(p.pose(t_rel_end)[0], (0.020, 0.005, 0.005), atol=1e-12)
    # inch move at 1 in/min, arc off after M5; M30 ends the program (the last line is ignored)
    np.testing.assert_allclose(p.points[-1], (0.020 + 0.0254, 0.005, 0.015), atol=1e-12)
    assert p.times[-1] - p.times[-2] == pytest.approx(1.0)  # 1 in at 60 in/min
    assert not p.arc_on(p.times[-1] - 1.0)
    assert p.arc_time == pytest.approx(2.0 + 0.5 + np.hypot(10, 5) / 10)


@pytest.mark.parametrize("text, line, message", [
    ("G21\nG1 X10\n", 2, "without a feed rate"),
    ("G21\nG2 X10 Y0 I5 J0 F100\n", 2, "unsupported G-code G2"),
    ("G1 X1 F100\nM8\n", 2, "unsupported M-code M8"),
    ("G1 X1 F100\nG1 X2 A30\n", 2, "unsupported word A30"),
    ("G1 X1 F100\nG1 X2 Y3 @\n", 2, "cannot parse"),
    ("G1 X1 F-5\n", 1, "feed rate F must be positive"),
    ("G1 X1 F100\nG4 P-1\n", 2, "dwell P"),
    ("G1 X1 F100\n(unclosed comment\n", 2, "parenthesis"),
    ("X5\n", 1, "without a motion mode"),
])
def test_gcode_bad_line_is_named(text, line, message):
    with pytest.raises(PathError, match=rf"line {line}: .*{message}"):
        read_gcode_path(text)


def test_gcode_file_and_spec(tmp_path):
    f = tmp_path / "job.gcode"
    f.write_text("G21 G90\nM3\nG1 X10 F300\nM5\n")
    p = path_from_spec("gcode", {"file": "job.gcode", "origin": [0.0, 0.0, 0.004]}, base_dir=tmp_path)
    assert p.duration == pytest.approx(2.0)
    np.testing.assert_allclose(p.pose(2.0)[0], (0.010, 0.0, 0.004))
    with pytest.raises(PathError, match="not found"):
        read_gcode_path(tmp_path / "missing.gcode")
    with pytest.raises(PathError, match="unknown path kind"):
        path_from_spec("spiral", {})
    with pytest.raises(PathError, match="travel speed"):
        path_from_spec("straight", {"start": [0, 0, 0], "end": [1e-2, 0, 0], "speed": -1.0})

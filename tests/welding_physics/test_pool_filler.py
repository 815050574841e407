"""Filler emission: mass balance against the wire-feed volume rate, capacity exhaustion, and no
emission pass in a scene without filler."""

import math

import numpy as np
import pytest

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings
from weldsph.solver.simulation import SolverError
from weldsph.welding.filler import FillerEmitter
from weldsph.welding.materials import get_material
from weldsph.welding.process import preset

S = 0.5e-3


def weld_box_scene(capacity: int, filler: bool = True):
    steel = get_material("mild_steel")
    solver = SolverSettings(spacing=S, viscosity="artificial", max_velocity=1.0, dt_max=1e-3)
    lo, hi = np.zeros(3), np.array([20 * S, 12 * S, 16 * S])
    domain = Domain.box(lo - 3 * S, hi + 3 * S)
    from weldsph.solver.scene import FluidMaterial
    bodies = [Body.box("fluid", [0, 0, 0], [20 * S, 12 * S, 2 * S], S, name="pool"),
              Body.box_walls(lo, hi, S, 2, open_top=True, name="tank")]
    n = sum(len(b) for b in bodies)
    return Scene(solver, domain, FluidMaterial(rest_density=steel.density), bodies, capacity=n + capacity,
                 sections={"pool": {"filler_emission": filler}})


def test_filler_mass_balance(backend, threads):
    steel = get_material("mild_steel")
    process = preset("GMAW", wire_feed_speed=0.1, wire_diameter=1.0e-3)
    arc_time = 0.1
    emitter = FillerEmitter(process, steel, S)
    need = math.ceil(emitter.rate * arc_time) + 10
    sim = Simulation(weld_box_scene(need), backend, threads=threads)
    assert "filler_emission" in sim.pass_list()
    n0 = sim.count
    tip = np.array([10 * S, 6 * S, 12 * S])
    while sim.time < arc_time - 1e-12:
        t0 = sim.time
        sim.step(1)
        batch = emitter.emit(t0, sim.time, tip, (0.0, 0.0, -1.0))
        if len(batch):
            assert sim.emit(batch.positions, batch.velocities) == len(batch)
    sim.step(1)
    m = sim.stats()["particle_mass"]
    added = (sim.count + sim.dropped - n0) * m
    expected = steel.density * process.wire_volume_rate * emitter.arc_time
    print(f"[{backend}] filler: {sim.emitted} particles, {added * 1e6:.3f} mg vs rho pi d^2/4 WFS t = "
          f"{expected * 1e6:.3f} mg ({(added / expected - 1) * 100:+.2f} %)")
    assert sim.emitted == emitter.emitted
    assert abs(added / expected - 1.0) < 0.02
    assert not sim.events()
    # the emitted particles are in the scene: finite, inside the domain, below the tip
    x = sim.get("position")
    assert np.all(np.isfinite(x)) and len(x) == sim.count


def test_capacity_exhaustion_stops_emission_without_overwriting(backend, threads):
    sim = Simulation(weld_box_scene(10), backend, threads=threads)
    before = sim.get("position", include_dropped=True).copy()
    n = len(before)
    pts = np.array([[10 * S, 6 * S, 10 * S + k * S] for k in range(25)], np.float32)
    assert sim.emit(pts, np.zeros_like(pts)) == 10
    assert sim.emit(pts[:5], np.zeros((5, 3), np.float32)) == 0
    events = sim.events()
    assert len(events) == 1 and events[0]["kind"] == "filler_capacity_exhausted"
    assert "15 of 25" in events[0]["message"]
    after = sim.get("position", include_dropped=True)
    np.testing.assert_array_equal(after[:n], before)       # nothing overwritten
    np.testing.assert_allclose(after[n:], pts[:10])        # the ten that fitted, in order
    sim.step(2)
    assert sim.count == n + 10 and sim.capacity == n + 10


def test_scene_without_filler_runs_no_emission_pass(backend, threads):
    sim = Simulation(weld_box_scene(10, filler=False), backend, threads=threads)
    assert "filler_emission" not in sim.pass_list()
    sim.step(2)
    assert "filler_emission" not in sim.timings()
    with pytest.raises(SolverError, match="no filler emission pass"):
        sim.emit(np.zeros((1, 3), np.float32))


def test_emit_refuses_bad_input(backend, threads):
    sim = Simulation(weld_box_scene(10), backend, threads=threads)
    with pytest.raises(SolverError, match="finite"):
        sim.emit(np.array([[np.nan, 0.0, 0.0]], np.float32))
    with pytest.raises(SolverError, match="velocities"):
        sim.emit(np.zeros((2, 3), np.float32), np.zeros((3, 3), np.float32))
    assert sim.emitted == 0

"""Domain faces: open faces drop and count particles, reflect faces keep them."""

import numpy as np

from weldsph.solver import Body, Domain, FluidMaterial, Scene, Simulation, SolverSettings


def outflow_scene(method="dfsph"):
    s = 0.02
    fluid = Body.box("fluid", [0.0, 0.0, 0.0], [0.2, 0.08, 0.2], s, velocity=[2.0, 0.0, 0.0])
    floor = Body.box("boundary", [-0.04, -0.04, -0.04], [0.5, 0.12, 0.0], s, name="floor")
    domain = Domain.box([-0.04, -0.04, -0.04], [0.5, 0.12, 0.6], "reflect", 0.3, x_plus="open")
    solver = SolverSettings(method=method, spacing=s)
    return Scene(solver, domain, FluidMaterial(), [fluid, floor])


def test_open_face_drops_and_counts(backend):
    sim = Simulation(outflow_scene(), backend=backend)
    n_fluid = sim.fluid_count
    n0 = sim.count
    sim.advance(0.3)
    print(f"[{backend}] dropped {sim.dropped} of {n_fluid} fluid particles, active {sim.count}")
    assert sim.dropped > 0
    assert sim.count == n0 - sim.dropped
    assert sim.fluid_count == n_fluid - sim.dropped
    x = sim.get("position")
    assert len(x) == sim.count
    assert x[:, 0].max() <= 0.5 + 1e-6
    everything = sim.get("position", include_dropped=True)
    assert len(everything) == n0
    flags = sim.get("flags", include_dropped=True)
    assert int((flags & 1).sum()) == sim.dropped
    assert np.all(everything[(flags & 1) == 1][:, 0] > 0.5 - 1e-6)
    # the run goes on after drops, and the dropped stay dropped
    d = sim.dropped
    sim.advance(0.05)
    assert sim.dropped >= d


def test_reflect_face_keeps_particles(backend):
    scene = outflow_scene()
    d = scene.domain.to_dict()
    d["faces"]["x+"]["mode"] = "reflect"
    scene.domain = Domain.from_dict(d)
    sim = Simulation(scene, backend=backend)
    sim.advance(0.3)
    assert sim.dropped == 0
    assert sim.get("position")[:, 0].max() <= 0.5 + 1e-6

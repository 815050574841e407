"""Solid particles: attached solid holds still, a detached solid cluster falls as a rigid body."""

import numpy as np

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings
from weldsph.solver.simulation import SolverError

S = 1e-3


def solid_scene(rigid: bool = True):
    solver = SolverSettings(spacing=S, viscosity="none", max_velocity=1.0, dt_max=1e-3)
    domain = Domain.box([-0.01, -0.01, -0.01], [0.02, 0.02, 0.04])
    base = Body.box("fluid", [0, 0, 0], [8 * S, 8 * S, 2 * S], S, name="base")
    # an L-shaped droplet (no symmetry to hide a rotation or shear): 4 x 2 x 2 plus 2 x 2 x 2 on top
    lo = np.array([2 * S, 3 * S, 12 * S])
    drop = np.concatenate([Body.box("fluid", lo, lo + [4 * S, 2 * S, 2 * S], S).positions,
                           Body.box("fluid", lo + [0, 0, 2 * S], lo + [2 * S, 2 * S, 4 * S], S).positions])
    bodies = [base, Body("fluid", drop, name="droplet")]
    pool = {"solid_hold": True, "rigid_clusters": rigid}
    return Scene(solver, domain, bodies=bodies, sections={"pool": pool})


def make(backend, threads, rigid=True):
    sim = Simulation(solid_scene(rigid), backend, threads=threads)
    n = sim._s.count_total
    base = np.zeros(n, bool)
    base[sim.body_slices["base"]] = True
    sim.set_solid(solid=np.ones(n, bool), fixed=base)
    return sim


def pair_distances(x):
    d = x[:, None, :] - x[None, :, :]
    return np.sqrt((d * d).sum(-1))


def test_detached_cluster_falls_rigidly_attached_stays(backend, threads):
    sim = make(backend, threads)
    assert {"solid_state", "rigid_clusters", "solid_hold"} <= set(sim.pass_list())
    drop = sim.body_slices["droplet"]
    base = sim.body_slices["base"]
    x0 = sim.get("position").astype(np.float64)
    t = 0.03
    sim.advance(t)
    x1 = sim.get("position").astype(np.float64)
    st = sim.pool_stats()
    fall = x0[drop, 2].mean() - x1[drop, 2].mean()
    dt = t / sim.steps
    expected = 0.5 * 9.81 * t * (t + dt)   # symplectic Euler's free fall after t / dt equal steps
    shear = np.abs(pair_distances(x1[drop]) - pair_distances(x0[drop])).max()
    print(f"[{backend}] droplet fell {fall * 1e3:.3f} mm in {t} s (free fall {expected * 1e3:.3f} mm), "
          f"largest change of a pair distance {shear * 1e6:.3f} um, detached particles {st['detached_particles']:.0f}, "
          f"label sweeps {st['cluster_iterations']:.0f}, {sim.steps} steps")
    assert st["detached_particles"] == drop.stop - drop.start
    assert abs(fall - expected) < 0.01 * expected
    assert shear < 1e-3 * S                     # shape preserved
    assert np.abs(x1[drop, :2] - x0[drop, :2]).max() < 1e-3 * S   # no drift or spin sideways
    np.testing.assert_array_equal(x1[base], x0[base])             # the anchored block holds still


def test_cluster_lands_on_the_anchored_block_and_stops(backend, threads):
    sim = make(backend, threads)
    drop = sim.body_slices["droplet"]
    sim.advance(0.07)   # 10 mm of gap: contact after ~0.045 s
    x1 = sim.get("position")
    v = sim.get("velocity")
    assert sim.pool_stats()["detached_particles"] == 0   # bonded to the block: held
    assert np.abs(v[drop]).max() == 0.0
    assert x1[drop, 2].min() > 2 * S - 0.2 * S           # rests on the block, not inside it


def test_without_rigid_clusters_every_solid_particle_is_frozen(backend, threads):
    sim = make(backend, threads, rigid=False)
    assert "rigid_clusters" not in sim.pass_list() and "solid_hold" in sim.pass_list()
    x0 = sim.get("position")
    sim.advance(0.01)
    np.testing.assert_array_equal(sim.get("position"), x0)


def test_liquid_particles_are_not_held(backend, threads):
    sim = Simulation(solid_scene(), backend, threads=threads)
    drop = sim.body_slices["droplet"]
    x0 = sim.get("position")
    sim.advance(0.01)
    assert (x0[drop, 2] - sim.get("position")[drop, 2]).mean() > 0.3e-3   # liquid falls


def test_set_solid_checks_its_input(backend, threads):
    sim = Simulation(solid_scene(), backend, threads=threads)
    try:
        sim.set_solid(solid=np.ones(3, bool))
    except SolverError as exc:
        assert "one per particle" in str(exc)
    else:
        raise AssertionError("a wrong-sized mask must be refused")


def test_spinning_cluster_keeps_its_shape_and_angular_momentum(backend, threads):
    """Zero gravity: the detached droplet spun about z keeps its shape (exact rotation about the
    centre of mass), its centre of mass and its angular momentum."""
    sc = solid_scene()
    sc.solver.gravity = [0.0, 0.0, 0.0]
    sim = Simulation(sc, backend, threads=threads)
    n = sim._s.count_total
    base = np.zeros(n, bool)
    base[sim.body_slices["base"]] = True
    sim.set_solid(solid=np.ones(n, bool), fixed=base)
    drop = sim.body_slices["droplet"]
    x0 = sim.get("position", include_dropped=True).astype(np.float64)
    c0 = x0[drop].mean(axis=0)
    w = 20.0   # rad/s about z through the centre of mass
    v = np.zeros_like(x0)
    r = x0[drop] - c0
    v[drop, 0] = -w * r[:, 1]
    v[drop, 1] = w * r[:, 0]
    sim.set("velocity", v)

    def spin(x, u):
        d = x[drop] - x[drop].mean(axis=0)
        return np.cross(d, u[drop]).sum(axis=0)

    L0 = spin(x0, v)
    sim.advance(0.05)   # one rad
    x1 = sim.get("position", include_dropped=True).astype(np.float64)
    v1 = sim.get("velocity", include_dropped=True).astype(np.float64)
    L1 = spin(x1, v1)
    shear = np.abs(pair_distances(x1[drop]) - pair_distances(x0[drop])).max()
    print(f"[{backend}] spinning droplet: L_z {L0[2]:.4g} -> {L1[2]:.4g} (per unit mass), centre moved "
          f"{np.linalg.norm(x1[drop].mean(axis=0) - c0) * 1e6:.2f} um, largest pair-distance change "
          f"{shear * 1e6:.2f} um over {sim.steps} steps")
    # the vector L, to the second-order drift of turning the positions but not the velocities
    # between projections (~1 % per radian at w dt = 0.02)
    np.testing.assert_allclose(L1, L0, rtol=0, atol=0.02 * np.linalg.norm(L0))
    assert np.linalg.norm(x1[drop].mean(axis=0) - c0) < 0.01 * S
    assert shear < 1e-3 * S       # exact rotation about the centre of mass: no dilation
    # it did turn: a point off the axis moved by about its radius times one radian
    k = int(np.argmax(np.linalg.norm(r[:, :2], axis=1)))
    assert np.linalg.norm(x1[drop][k] - x0[drop][k]) > 0.5 * np.linalg.norm(r[k, :2])


def test_liquid_rests_on_held_solid_as_on_a_wall(backend, threads):
    """Held solid particles are a wall in the pressure solve (zero velocity, Akinci-style mirror):
    a water column on a held solid floor stands as on a boundary floor instead of seeping through."""
    s = 0.01

    def column(held: bool):
        solver = SolverSettings(spacing=s, viscosity="artificial", dt_max=5e-3)
        domain = Domain.box([-0.05, -0.05, -0.05], [0.15, 0.1, 0.3])
        water = Body.box("fluid", [0, 0, 0.04], [0.08, 0.04, 0.2], s, name="water")
        walls = Body.box_walls([0, 0, 0], [0.08, 0.04, 0.3], s, 2, open_top=True, name="walls")
        floor = Body.box("fluid" if held else "boundary", [0, 0, 0], [0.08, 0.04, 0.04], s, name="floor")
        sim = Simulation(Scene(solver, domain, bodies=[water, floor, walls], sections={"pool": {"solid_hold": True}}),
                         backend, threads=threads)
        if held:
            m = np.zeros(sim._s.count_total, bool)
            m[sim.body_slices["floor"]] = True
            sim.set_solid(solid=m, fixed=m)
        sim.advance(0.5)
        x = sim.get("position")[sim.body_slices["water"]]
        return x[:, 2].min(), x[:, 2].mean(), sim.stats()["pressure_iterations_avg"]

    zb, mb, ib = column(False)
    zh, mh, ih = column(True)
    print(f"[{backend}] water column on a boundary floor: min z {zb * 1e3:.1f} mm, mean {mb * 1e3:.1f} mm, "
          f"{ib:.1f} it; on a held solid floor: min z {zh * 1e3:.1f} mm, mean {mh * 1e3:.1f} mm, {ih:.1f} it")
    assert zh > 0.04 - 0.3 * s           # nothing sinks into the floor (its top is z = 40 mm)
    assert abs(mh - mb) < 0.1 * s
    assert ih < 2 * ib + 5

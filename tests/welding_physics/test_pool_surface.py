"""Surface tension (Akinci et al. 2013): a liquid cube in zero gravity relaxes towards a sphere."""

import time

import numpy as np

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings


def cube_scene(gamma: float, spacing=1e-3, n=8, **pool):
    L = n * spacing
    solver = SolverSettings(spacing=spacing, gravity=[0.0, 0.0, 0.0], viscosity="artificial",
                            viscosity_coefficient=0.05, max_velocity=0.3, dt_max=2e-3)
    domain = Domain.box([-2 * L] * 3, [3 * L] * 3)
    body = Body.box("fluid", [0, 0, 0], [L, L, L], spacing)
    sections = {"pool": {"surface_tension": gamma > 0, "surface_tension_coefficient": gamma, **pool}}
    return Scene(solver, domain, bodies=[body], sections=sections)


def shape(sim):
    x = sim.get("position").astype(np.float64)
    r = np.linalg.norm(x - x.mean(axis=0), axis=1)
    return r.max(), float(np.mean(r * r))


def test_cube_relaxes_towards_sphere(backend, threads):
    sim = Simulation(cube_scene(0.5), backend, threads=threads)
    assert "surface_tension" in sim.pass_list()
    r0, s0 = shape(sim)
    t0 = time.perf_counter()
    sim.advance(0.05)
    wall = time.perf_counter() - t0
    r1, s1 = shape(sim)
    n = sim.count
    V = n * sim.scene.solver.spacing ** 3
    R = (3 * V / (4 * np.pi)) ** (1 / 3)
    print(f"[{backend}] cube {n} particles, {sim.steps} steps (dt limit {sim.dt_limit}) in {wall:.2f} s: "
          f"max radius {r0 * 1e3:.2f} -> {r1 * 1e3:.2f} mm (sphere of equal volume {R * 1e3:.2f} mm), "
          f"mean r^2 {s0 * 1e6:.2f} -> {s1 * 1e6:.2f} mm^2 (sphere {0.6 * R * R * 1e6:.2f})")
    assert sim.dt_limit in ("capillary", "end")
    # the corners (0.87 L from the centre) pull in towards the sphere's radius (0.62 L)
    assert r1 < r0 - 0.5 * (r0 - R)
    # the second moment falls from the cube's L^2 / 4 towards the sphere's 0.6 R^2 (-7.6 %)
    assert s1 < 0.96 * s0
    assert np.all(np.isfinite(sim.get("velocity")))


def test_without_surface_tension_the_cube_keeps_its_corners(backend, threads):
    sim = Simulation(cube_scene(0.0), backend, threads=threads)
    assert "surface_tension" not in sim.pass_list()
    r0, _ = shape(sim)
    sim.advance(0.02)
    r1, _ = shape(sim)
    assert r1 > 0.97 * r0

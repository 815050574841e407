"""Implicit viscosity (Weiler et al. 2018): a block of 1e4 Pa s metal-like fluid stays stable at
the step the fluid needs, where the explicit laminar model would need a step below dt_min."""

import time

import numpy as np
import pytest

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings
from weldsph.solver.simulation import SolverError

S = 2e-3
MU = 1.0e4          # Pa s: the mushy-zone cap, 1e4 x a liquid metal's ~5e-3 Pa s x 200
RHO = 1000.0


def block_scene(implicit: bool, mu: float = MU, **solver):
    settings = dict(spacing=S, viscosity="none", max_velocity=0.5, dt_max=5e-3)
    settings.update(solver)
    s = SolverSettings(**settings)
    lo, hi = np.zeros(3), np.array([16 * S, 16 * S, 12 * S])
    domain = Domain.box(lo - 3 * S, hi + 3 * S)
    bodies = [Body.box("fluid", [4 * S, 4 * S, 0.0], [12 * S, 12 * S, 8 * S], S, name="block"),
              Body.box_walls(lo, hi, S, 2, open_top=True, name="tank")]
    pool = {"viscosity_implicit": implicit, "dynamic_viscosity": mu, "viscosity_tolerance": 1e-3,
            "viscosity_max_iterations": 500}
    from weldsph.solver.scene import FluidMaterial
    return Scene(s, domain, FluidMaterial(rest_density=RHO, kinematic_viscosity=mu / RHO), bodies,
                 sections={"pool": pool})


def test_stiff_block_is_stable_at_the_fluid_step(backend, threads):
    sim = Simulation(block_scene(True), backend, threads=threads)
    assert "viscosity_implicit" in sim.pass_list()
    x0 = sim.get("position")
    block = sim.body_slices["block"]
    t0 = time.perf_counter()
    sim.advance(0.2)
    wall = time.perf_counter() - t0
    x = sim.get("position")
    v = sim.get("velocity")
    st = sim.pool_stats()
    explicit_dt = 0.125 * S * S / (MU / RHO)
    print(f"[{backend}] mu = {MU:g} Pa s: {sim.steps} steps, dt = {sim.dt:.3g} s ({sim.dt_limit}), "
          f"CG iterations {st['viscosity_iterations_avg']:.1f}/step (residual {st['viscosity_residual']:.2g}), "
          f"vmax {np.abs(v).max():.3g} m/s, sag {(x0[block, 2].max() - x[block, 2].max()) * 1e3:.3f} mm, "
          f"{wall:.2f} s wall; explicit laminar would need dt <= {explicit_dt:.3g} s "
          f"({sim.dt / explicit_dt:.0f}x smaller)")
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(v))
    assert sim.dt > 1000 * explicit_dt
    assert np.abs(v).max() < 0.05
    # a paste of 1e4 Pa s barely sags in 0.2 s: its top stays within a spacing
    assert x0[block, 2].max() - x[block, 2].max() < S


def test_implicit_viscosity_damps_a_shear_flow(backend, threads):
    """A sheared block (v_x = gamma' z) loses its shear at 1e4 Pa s within a few steps."""
    sim = Simulation(block_scene(True, gravity=[0.0, 0.0, 0.0]), backend, threads=threads)
    x = sim.get("position", include_dropped=True)
    v = np.zeros_like(x)
    block = sim.body_slices["block"]
    v[block, 0] = 2.0 * (x[block, 2] - x[block, 2].mean())
    sim.set("velocity", v)
    sim.step(3)
    u = sim.get("velocity")[block, 0]
    assert np.all(np.isfinite(u))
    assert np.abs(u).max() < 0.1 * np.abs(v[block, 0]).max()


def test_explicit_viscosity_cannot_take_the_fluid_step(backend, threads):
    sim = Simulation(block_scene(False, viscosity="laminar"), backend, threads=threads)
    with pytest.raises(SolverError, match="viscous"):
        sim.step(1)


def sheared_metal(backend, threads, temperature):
    """A mild-steel block at `temperature` (heat on, zero gravity) with a shear wave v_x(z)."""
    from weldsph.welding.materials import get_material
    m = get_material("mild_steel")
    s = 0.5e-3
    solver = SolverSettings(spacing=s, viscosity="none", gravity=[0.0, 0.0, 0.0], max_velocity=0.5, dt_max=2e-4)
    domain = Domain.box([-4 * s] * 3, [12 * s] * 3)
    from weldsph.solver.scene import FluidMaterial
    block = Body.box("fluid", [0, 0, 0], [8 * s, 8 * s, 8 * s], s, name="block")
    scene = Scene(solver, domain, FluidMaterial(rest_density=m.density), [block],
                  sections={"thermal": {"material": "mild_steel", "temperature": temperature},
                            "pool": {"viscosity_implicit": True, "viscosity_tolerance": 1e-4}})
    sim = Simulation(scene, backend, threads=threads)
    x = sim.get("position")
    v = np.zeros_like(x)
    # zero momentum and angular momentum (a linear shear would carry a rigid rotation along)
    z = x[:, 2] - x[:, 2].mean()
    v[:, 0] = 0.1 * np.cos(2 * np.pi * z / (8 * s))
    v[:, 0] -= v[:, 0].mean()
    sim.set("velocity", v)
    sim.step(5)
    u = sim.get("velocity")[:, 0]
    return float(np.abs(u).max() / np.abs(v[:, 0]).max()), sim


def test_viscosity_rises_as_the_liquid_fraction_falls(backend, threads):
    """mu(f) from the material tables: the same shear survives in liquid steel (6 mPa s) and is
    damped out in the mushy zone near the solidus (f = 0.1: 60 Pa s, 1e4 x the liquid)."""
    liquid, sim = sheared_metal(backend, threads, 1850.0)
    mushy, _ = sheared_metal(backend, threads, 1755.0)
    print(f"[{backend}] shear left after 5 steps of {sim.dt:.2g} s: liquid {liquid:.3f}, mushy (f = 0.1) {mushy:.3f}; "
          f"CG {sim.pool_stats()['viscosity_iterations_avg']:.1f} it/step")
    assert liquid > 0.5
    assert mushy < 0.2 * liquid

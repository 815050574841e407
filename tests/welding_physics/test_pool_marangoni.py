"""Marangoni force: liquid metal with a temperature gradient along its free surface flows towards
higher surface tension, i.e. towards the cold end where d gamma/dT < 0 (low-sulphur steel) and
towards the hot end where d gamma/dT > 0 (high-sulphur 304)."""

import numpy as np
import pytest

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings
from weldsph.solver.scene import FluidMaterial
from weldsph.welding.materials import get_material

S = 0.5e-3
STRIPS = 8


def slab_scene(material: str, marangoni: bool = True):
    """A liquid slab (16 x 6 x 4 spacings) in zero gravity made of strips along x at 1900..2600 K,
    heat conduction running (it smooths the gradient only slowly over the few steps)."""
    m = get_material(material)
    solver = SolverSettings(spacing=S, gravity=[0.0, 0.0, 0.0], viscosity="none", max_velocity=0.5,
                            dt_max=2e-4)
    domain = Domain.box([-4 * S, -4 * S, -4 * S], [20 * S, 10 * S, 8 * S])
    bodies, strips = [], {}
    for k in range(STRIPS):
        name = f"strip{k}"
        bodies.append(Body.box("fluid", [2 * k * S, 0, 0], [2 * (k + 1) * S, 6 * S, 4 * S], S, name=name))
        strips[name] = {"temperature": 1900.0 + 100.0 * k}
    thermal = {"material": material, "bodies": strips}
    pool = {"marangoni": marangoni}
    return Scene(solver, domain, FluidMaterial(rest_density=m.density), bodies,
                 sections={"thermal": thermal, "pool": pool})


def surface_flow(backend, threads, material, marangoni=True):
    sim = Simulation(slab_scene(material, marangoni), backend, threads=threads)
    x0 = sim.get("position")
    top = x0[:, 2] > x0[:, 2].max() - 0.5 * S
    inner = (x0[:, 0] > 3 * S) & (x0[:, 0] < 13 * S)     # away from the slab's ends
    sim.step(5)
    v = sim.get("velocity")
    return sim, float(v[top & inner, 0].mean())


@pytest.mark.parametrize("material, sign", [("mild_steel", -1.0), ("stainless_304_high_sulphur", +1.0)])
def test_marangoni_flow_follows_the_sign_of_dgamma_dT(backend, threads, material, sign):
    sim, u = surface_flow(backend, threads, material)
    assert "marangoni" in sim.pass_list()
    slope = get_material(material).surface_tension_slope
    print(f"[{backend}] {material}: d gamma/dT = {slope:+.2e} N/(m K), surface flow u_x = {u:+.3e} m/s "
          f"(T rises along +x)")
    assert np.sign(u) == sign and abs(u) > 1e-4


def test_no_marangoni_pass_no_surface_flow(backend, threads):
    sim, u = surface_flow(backend, threads, "mild_steel", marangoni=False)
    assert "marangoni" not in sim.pass_list()
    assert abs(u) < 1e-5

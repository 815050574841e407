"""CUDA backend against the CPU backend on the same scene (GPU hosts only)."""

import numpy as np
import pytest

from weldsph.solver import Scene, Simulation

pytestmark = pytest.mark.gpu


@pytest.mark.parametrize("method", ["dfsph", "wcsph"])
def test_cpu_and_cuda_agree_on_a_dam_break(cuda_or_skip, method):
    scene = Scene.dam_break(spacing=0.02, method=method, tank=(0.8, 0.08, 0.5), column=(0.2, None, 0.3))
    sims = {b: Simulation(scene, backend=b) for b in ("cpu", "cuda")}
    steps = 30 if method == "dfsph" else 150
    for s in sims.values():
        s.step(steps)
    a, b = sims["cpu"], sims["cuda"]
    xa, xb = a.get("position"), b.get("position")
    err = np.abs(xa - xb).max()
    va, vb = a.get("velocity"), b.get("velocity")
    verr = np.abs(va - vb).max()
    print(f"{method}: after {steps} steps (t = {a.time:.4f} s / {b.time:.4f} s) max |dx| = {err:.2e} m, "
          f"max |dv| = {verr:.2e} m/s, front cpu {xa[:, 0].max():.4f} cuda {xb[:, 0].max():.4f}")
    vmax = float(np.linalg.norm(va, axis=1).max())
    assert a.count == b.count
    # Float sums run in another order on the GPU: the adaptive step (from the largest speed) and
    # DFSPH's iteration counts may differ slightly, so compare with tolerances.
    assert abs(a.time - b.time) < 1e-3 * a.time
    assert err < 0.05 * 0.02          # 5 % of a particle spacing
    assert verr < 0.05 * vmax + 1e-3


def test_cuda_device_reported(cuda_or_skip):
    sim = Simulation(Scene.dam_break(spacing=0.04, tank=(0.4, 0.08, 0.3), column=(0.12, None, 0.16)),
                     backend="cuda")
    assert sim.backend == "cuda"
    assert sim.device_name
    sim.step(3)
    assert sim.timings()["sort"]["calls"] == 4

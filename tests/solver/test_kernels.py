"""Smoothing kernels: normalisation, compact support, gradient antisymmetry and consistency."""

import numpy as np
import pytest

from weldsph import _core

KINDS = ["cubic", "wendland"]


def lattice(h, n):
    x = (np.arange(n) + 0.5) / n * 2 * h - h
    g = np.stack(np.meshgrid(x, x, x, indexing="ij"), -1).reshape(-1, 3)
    return g.astype(np.float32), (2 * h / n) ** 3


@pytest.mark.parametrize("kind", KINDS)
def test_normalisation(kind):
    h = 0.04
    r, dv = lattice(h, 60)
    W, _ = _core.kernel_eval(kind, r, h)
    integral = float(W.astype(np.float64).sum() * dv)
    print(f"{kind}: integral of W = {integral:.5f}")
    assert abs(integral - 1.0) < 2e-3


@pytest.mark.parametrize("kind", KINDS)
def test_support_and_positivity(kind):
    h = 0.1
    rng = np.random.default_rng(1)
    r = rng.normal(size=(2000, 3)).astype(np.float32) * h
    W, G = _core.kernel_eval(kind, r, h)
    dist = np.linalg.norm(r, axis=1)
    assert np.all(W[dist >= h] == 0) and np.all(G[dist >= h] == 0)
    assert np.all(W[dist < h * 0.999] > 0)
    # W decreases with distance: its gradient points back towards the centre.
    inside = (dist < h * 0.999) & (dist > 1e-4)
    assert np.all(np.einsum("ij,ij->i", G[inside], r[inside]) < 0)


@pytest.mark.parametrize("kind", KINDS)
def test_gradient_antisymmetric_and_consistent(kind):
    h = 0.05
    rng = np.random.default_rng(2)
    r = (rng.uniform(-1, 1, size=(500, 3)) * h * 0.9).astype(np.float32)
    _, G = _core.kernel_eval(kind, r, h)
    _, Gm = _core.kernel_eval(kind, -r, h)
    np.testing.assert_allclose(G, -Gm, rtol=0, atol=1e-6 * np.abs(G).max())
    # Central finite differences of W agree with the analytic gradient.
    eps = 1e-5 * h
    fd = np.zeros_like(G, dtype=np.float64)
    r64 = r.astype(np.float64)
    for a in range(3):
        d = np.zeros(3)
        d[a] = eps
        Wp, _ = _core.kernel_eval(kind, (r64 + d).astype(np.float32), h)
        Wm, _ = _core.kernel_eval(kind, (r64 - d).astype(np.float32), h)
        fd[:, a] = (Wp.astype(np.float64) - Wm) / (2 * eps)
    scale = np.abs(G).max()
    assert np.max(np.abs(fd - G)) < 2e-2 * scale


def test_unknown_kernel():
    with pytest.raises(RuntimeError, match="unknown kernel"):
        _core.kernel_eval("poly9", np.zeros((1, 3), np.float32), 0.1)

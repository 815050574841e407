"""Reference solutions of the validation study (SI units): analytic formulas, the digitised
experimental dam-break data, and the observed order of convergence of a spacing sweep.

Pure math only (numpy + math): the cases in `weldsph.validation.cases` compare solver output
against these."""

from __future__ import annotations

import math

import numpy as np

# Constant-property metal of the heat references: rho 7800, k 30, cp 500 -> alpha 7.69e-6 m^2/s.
RHO, K, CP = 7800.0, 30.0, 500.0
ALPHA = K / (RHO * CP)
MELT = {"solidus": 1000.0, "liquidus": 1001.0, "latent_heat": 2.5e5}
G = 9.81

# Martin, J. C. & Moyce, W. J. (1952), "Part IV. An experimental study of the collapse of liquid
# columns on a rigid horizontal plane", Phil. Trans. R. Soc. Lond. A 244 (882), 312-324: surge
# front of a square water column (n^2 = height/width = 1, a = 2.25 in), Z = x / a against
# T = t sqrt(2 g / a). Digitised from their figure as it is commonly reproduced in the SPH and
# MPS literature (e.g. Koshizuka & Oka 1996); values read to about +-0.05. (Entered from that
# reproduction, not re-digitised from the original figure: check against the paper before quoting
# the dam-break error to better than ~0.05 in Z.)
MARTIN_MOYCE_1952_SQUARE = np.array([
    # T      Z
    [0.00, 1.00],
    [0.41, 1.11],
    [0.84, 1.22],
    [1.19, 1.44],
    [1.43, 1.67],
    [1.63, 1.89],
    [1.83, 2.11],
    [1.98, 2.33],
    [2.20, 2.56],
    [2.32, 2.78],
    [2.51, 3.00],
    [2.65, 3.22],
    [2.83, 3.44],
    [2.98, 3.67],
    [3.11, 3.89],
    [3.33, 4.11],
])


def hydrostatic_pressure(depth, rho0: float = 1000.0, g: float = G):
    """p = rho0 g d below a free surface."""
    return rho0 * g * np.asarray(depth, float)


def erfc_two_half_spaces(x, t: float, T_left: float, T_right: float, alpha: float = ALPHA):
    """Infinite bar, T_left for x < 0 and T_right for x > 0 at t = 0."""
    x = np.asarray(x, float)
    return T_right + 0.5 * (T_left - T_right) * np.vectorize(math.erfc)(x / (2.0 * math.sqrt(alpha * t)))


def neumann_lambda(stefan: float) -> float:
    """Root of lambda exp(lambda^2) erf(lambda) = St / sqrt(pi) (one-phase Stefan problem)."""
    lo, hi = 1e-6, 5.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid * math.exp(mid * mid) * math.erf(mid) < stefan / math.sqrt(math.pi):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def neumann_front(t: float, T_hot: float, T_melt: float = MELT["solidus"], cp: float = CP,
                  latent: float = MELT["latent_heat"], alpha: float = ALPHA) -> float:
    """Melt front X(t) = 2 lambda sqrt(alpha t) of a bar at its melting point, face held at T_hot."""
    return 2.0 * neumann_lambda(cp * (T_hot - T_melt) / latent) * math.sqrt(alpha * t)


def rosenthal_thick_plate(xi, y, z, power: float, speed: float, T0: float, thickness=None, width=None,
                          images: int = 3, k: float = K, alpha: float = ALPHA):
    """Quasi-steady temperature of a point source `power` moving at `speed` along +x on the
    surface (z = 0, body below) of a semi-infinite body, T0 + Q/(2 pi k R) exp(-v (xi + R)/(2 alpha));
    with `thickness` / `width` the images in the insulated bottom and side faces make it a plate's."""
    xi, y, z = (np.asarray(a, float) for a in (xi, y, z))
    ni = images if thickness else 0
    nj = images if width else 0
    rise = np.zeros_like(xi)
    for i in range(-ni, ni + 1):
        for j in range(-nj, nj + 1):
            zz = z - 2.0 * i * (thickness or 0.0)
            yy = y - j * (width or 0.0)
            R = np.sqrt(xi * xi + yy * yy + zz * zz)
            rise += power / (2.0 * math.pi * k * R) * np.exp(-speed * (xi + R) / (2.0 * alpha))
    return T0 + rise


def martin_moyce_front(T):
    """Z(T) interpolated in the Martin & Moyce table (T beyond the table: NaN)."""
    tab = MARTIN_MOYCE_1952_SQUARE
    T = np.asarray(T, float)
    return np.where(T <= tab[-1, 0], np.interp(T, tab[:, 0], tab[:, 1]), np.nan)


def observed_order(spacings, errors) -> float | None:
    """Least-squares slope of log(error) against log(spacing): error ~ C h^p. None when fewer
    than two positive errors."""
    h = np.asarray(spacings, float)
    e = np.asarray(errors, float)
    ok = np.isfinite(e) & (e > 0) & (h > 0)
    if ok.sum() < 2 or len(np.unique(h[ok])) < 2:
        return None
    p = np.polyfit(np.log(h[ok]), np.log(e[ok]), 1)[0]
    return float(p)

// Boundary particle volume (Akinci et al. 2012, "Versatile rigid-fluid coupling"):
//   V_b = 1 / sum_k W(x_b - x_k) over boundary neighbours k (b included),
// and its fluid-facing mass psi_b = rho0 * V_b, stored in pos.w of the boundary particle.
// psi_b enters the fluid density, rho_i += sum_b psi_b W_ib, and the pressure force
// a_i -= sum_b psi_b (p_i / rho_i^2) grad W_ib (the boundary mirrors the fluid pressure).
#pragma once
#include "weldsph/kernels/SphKernel.h"
#include "weldsph/neighbours/UniformGrid.h"

namespace weldsph {

struct BoundaryVolume_Akinci2012 {
  UniformGrid grid;
  SphKernel kernel;
  const uint32_t* cell_start;
  const Vec4* pos;
  uint32_t first;     // index of the first boundary particle
  float rest_density;
  float* psi;         // out: psi of boundary particle first + k

  WELDSPH_HD void operator()(uint32_t k) const {
    const Vec3 xb = xyz(pos[first + k]);
    float sum = 0.0f;
    for_each_neighbour(
        grid, cell_start, pos, xb, kernel.h2, [](uint32_t, const Vec4&, Vec3, float) {},
        [&](uint32_t, const Vec4&, Vec3, float r2) { sum += kernel.W(sqrtf(r2)); });
    psi[k] = sum > 0.0f ? rest_density / sum : 0.0f;
  }
};

// Second step, so that no thread writes pos while others read it.
struct StoreBoundaryPsi {
  Vec4* pos;
  uint32_t first;
  const float* psi;
  WELDSPH_HD void operator()(uint32_t k) const { pos[first + k].w = psi[k]; }
};

}  // namespace weldsph

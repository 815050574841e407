// SPH heat conduction (Cleary & Monaghan 1999, J. Comput. Phys. 148, 227-264):
//
//   dh_i/dt = 1/rho_i sum_j V_j 4 k_i k_j / (k_i + k_j) (T_i - T_j) (x_ij . grad_i W_ij) / (r_ij^2 + eta^2)
//
// over every live neighbour (fluid, solid and boundary particles alike). The harmonic mean makes
// the flux continuous across a jump of conductivity and zero towards an insulated particle
// (k = 0). With one particle volume V for all particles, m_i dh_i/dt is antisymmetric in i, j:
// conduction moves energy but never makes any. The pass also counts each particle's neighbours
// (itself included), which the surface-loss pass reads as its free-surface criterion.
#pragma once
#include <cmath>

#include "weldsph/heat/MaterialLookup.h"
#include "weldsph/kernels/SphKernel.h"
#include "weldsph/neighbours/UniformGrid.h"

namespace weldsph {

struct HeatConduction_Cleary1999 {
  UniformGrid grid;
  SphKernel kernel;
  const uint32_t* cell_start;
  const Vec4* pos;
  const float* temperature;
  const float* conductivity;
  const uint8_t* material;
  MaterialLookup tables;
  float volume;   // V_j [m^3]
  float eta2;     // 0.01 h^2
  float* dhdt;    // written
  uint16_t* neighbours;  // written

  WELDSPH_HD void operator()(uint32_t i) const {
    const Vec3 xi = xyz(pos[i]);
    const float Ti = temperature[i];
    const float ki = conductivity[i];
    float sum = 0.0f;
    uint32_t count = 0;
    auto add = [&](uint32_t j, const Vec4&, Vec3 d, float r2) {
      ++count;
      const float kj = conductivity[j];
      const float ks = ki + kj;
      if (j == i || !(ks > 0.0f)) return;
      const float r = sqrtf(r2);
      const float F = kernel.grad_factor(r) * r2 / (r2 + eta2);
      sum += (4.0f * ki * kj / ks) * (Ti - temperature[j]) * F;
    };
    for_each_neighbour(grid, cell_start, pos, xi, kernel.h2, add, add);
    dhdt[i] = sum * volume / tables.head[material[i]].density;
    neighbours[i] = static_cast<uint16_t>(count > 65535u ? 65535u : count);
  }
};

// Lattice sums at rest (particles at the cell centres of the scene spacing), host side: the
// neighbour count of an interior particle and of one on a flat face, and the diagonal of the
// conduction operator, D = 2 alpha V sum_j |F_ij|, so that an explicit step is stable for
// dt <= 1 / D (Gershgorin bound on the largest eigenvalue 2 D).
struct ConductionLattice {
  int interior_count = 0;
  int face_count = 0;
  double sum_abs_f = 0.0;  // sum_j |F_ij| [1/m^2]

  static ConductionLattice make(const SphKernel& kernel, double spacing, double support_factor) {
    ConductionLattice L;
    const int r = static_cast<int>(std::ceil(support_factor)) + 1;
    const double h2 = double(kernel.h) * kernel.h, eta2 = 0.01 * h2;
    for (int i = -r; i <= r; ++i)
      for (int j = -r; j <= r; ++j)
        for (int k = -r; k <= r; ++k) {
          const double d2 = spacing * spacing * double(i * i + j * j + k * k);
          if (!(d2 < h2)) continue;
          ++L.interior_count;
          if (k <= 0) ++L.face_count;
          if (i == 0 && j == 0 && k == 0) continue;
          const float rr = static_cast<float>(std::sqrt(d2));
          L.sum_abs_f += std::fabs(double(kernel.grad_factor(rr)) * d2 / (d2 + eta2));
        }
    return L;
  }
};

}  // namespace weldsph

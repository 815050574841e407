// Marangoni (thermocapillary) force: the surface-tension gradient along the free surface,
//   f = (d gamma / dT) (I - n n) grad T  |grad c|        (per unit volume, continuum surface force)
//   a_i = f / rho_i,   grad T_i = sum_j (m_j / rho_j) (T_j - T_i) grad W_ij,   n = grad c / |grad c|
// with |grad c| and the normal from the Akinci 2013 normals pass (w = |grad c|). Metal flows
// towards higher surface tension: outwards from the hot centre when d gamma/dT < 0 (low-sulphur
// steel), inwards when it is > 0 (high sulphur). The slope comes per particle from the material
// tables, or as one value for scenes without tables.
#pragma once
#include "weldsph/kernels/SphKernel.h"
#include "weldsph/neighbours/UniformGrid.h"

namespace weldsph {

struct Marangoni {
  UniformGrid grid;
  SphKernel kernel;
  const uint32_t* cell_start;
  const Vec4* pos;
  const float* density;
  const Vec4* normal;          // xyz: h grad c, w: |grad c|
  const float* temperature;
  const float* slope;          // per particle d gamma/dT [N/(m K)], or null: slope0
  float slope0;
  Vec4* accel;
  const uint8_t* flags = nullptr;  // held solid particles (kFlagHeld) get no force: they stay put

  WELDSPH_HD void operator()(uint32_t i) const {
    if (flags && (flags[i] & kFlagHeld)) return;
    const Vec4 ni = normal[i];
    const float gc = ni.w;
    const float rho_i = density[i];
    if (gc <= 0.0f || rho_i <= 0.0f) return;
    const Vec3 xi = xyz(pos[i]);
    const float Ti = temperature[i];
    Vec3 gT{0.0f, 0.0f, 0.0f};
    auto fluid = [&](uint32_t j, const Vec4& pj, Vec3 d, float r2) {
      if (j == i) return;
      const float rho = density[j];
      if (rho > 0.0f) gT += (pj.w / rho * (temperature[j] - Ti)) * kernel.gradW(d, sqrtf(r2));
    };
    auto boundary = [](uint32_t, const Vec4&, Vec3, float) {};
    for_each_neighbour(grid, cell_start, pos, xi, kernel.h2, fluid, boundary);
    const float inv_len = 1.0f / sqrtf(fmaxf(norm2(xyz(ni)), 1e-30f));
    const Vec3 n = inv_len * xyz(ni);
    const Vec3 gs = gT - dot(gT, n) * n;  // tangential part
    const float s = (slope ? slope[i] : slope0) * gc / rho_i;
    Vec4 a = accel[i];
    a.x += s * gs.x;
    a.y += s * gs.y;
    a.z += s * gs.z;
    accel[i] = a;
  }
};

}  // namespace weldsph

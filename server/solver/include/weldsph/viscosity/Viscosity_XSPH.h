// XSPH velocity smoothing (Monaghan 1989), applied as an acceleration over one step:
//   a_i += (epsilon / dt) sum_j (m_j / rho_j) (v_j - v_i) W_ij.
#pragma once
#include "weldsph/core/Platform.h"

namespace weldsph {

struct Viscosity_XSPH {
  WELDSPH_HD static Vec3 accel(float eps_over_dt, float m_j, float rho_j, Vec3 v_ij, float W) {
    return (-eps_over_dt * (m_j / rho_j) * W) * v_ij;
  }
};

}  // namespace weldsph

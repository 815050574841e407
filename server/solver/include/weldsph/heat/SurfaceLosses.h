// Heat lost to the surroundings from free-surface particles: Newton convection and grey-body
// radiation, q_i = A_i (h_c (T_i - T_amb) + eps sigma (T_i^4 - T_amb^4)).
//
// Free surface from the neighbour count: an interior particle at rest has `interior` neighbours,
// one on a flat face `face`. The exposed area grows with the missing neighbours,
// A_i = s^2 clamp((missing - dead) / (interior - face - dead), 0, 3), with a dead zone of a
// quarter of a face's deficit so that the jitter of a moving interior loses nothing: a flat face
// gets s^2, an edge ~1.7 s^2, a corner ~2.2 s^2, a lone droplet particle 3 s^2.
// The loss of one substep is limited to what the particle holds above ambient (see below).
#pragma once
#include "weldsph/heat/MaterialLookup.h"

namespace weldsph {

constexpr float kStefanBoltzmann = 5.670374419e-8f;  // [W/(m^2 K^4)]

struct SurfaceLosses {
  MaterialLookup tables;
  const float* temperature;
  const uint8_t* material;
  const uint8_t* tflags;
  const uint16_t* neighbours;
  float interior, dead, span;   // neighbour counts: full, dead zone, (interior - face - dead)
  float face_area;              // s^2 [m^2]
  float volume;                 // [m^3]
  float ambient;                // [K]
  float convection;             // h_c [W/(m^2 K)]
  float radiation;              // 1: on, 0: off
  float dt;                     // [s] of this substep, for the energy count
  float* dhdt;                  // added to
  float* lost;                  // += J lost this substep

  WELDSPH_HD void operator()(uint32_t i) const {
    if (!(tflags[i] & kThermConducts) || (tflags[i] & kThermFixed)) return;  // held: its heater pays
    const float missing = interior - static_cast<float>(neighbours[i]);
    const float area = face_area * clampf((missing - dead) / span, 0.0f, 3.0f);
    if (!(area > 0.0f)) return;
    const int m = material[i];
    const MaterialHead& H = tables.head[m];
    const float T = temperature[i];
    const float T2 = T * T, A2 = ambient * ambient;
    float q = area * (convection * (T - ambient) + radiation * H.emissivity * kStefanBoltzmann * (T2 * T2 - A2 * A2));
    // Limiter: an explicit T^4 loss can take more in one substep than the particle holds above
    // ambient (an arc far above the process range: the enthalpy ran to -inf). Losses only ever
    // bring a particle to the ambient temperature, never past it.
    if (dt > 0.0f) {
      const float above = tables.by_t(m, kColEnthalpy, T) - tables.by_t(m, kColEnthalpy, ambient);
      const float qmax = fabsf(above) * H.density * volume / dt;
      q = clampf(q, -qmax, qmax);
    }
    dhdt[i] -= q / (H.density * volume);
    lost[i] += q * dt;
  }
};

}  // namespace weldsph

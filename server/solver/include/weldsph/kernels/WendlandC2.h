// Wendland C2 kernel in 3-D (Wendland 1995; Dehnen & Aly 2012), support radius h.
#pragma once
#include "weldsph/core/Platform.h"

namespace weldsph {

struct WendlandC2 {
  WELDSPH_HD static float sigma(float h) { return 21.0f / (2.0f * kPi * h * h * h); }

  WELDSPH_HD static float W(float q, float sigma) {
    if (q >= 1.0f) return 0.0f;
    const float t = 1.0f - q;
    const float t2 = t * t;
    return sigma * t2 * t2 * (1.0f + 4.0f * q);
  }

  // (dW/dr)/r = -20 sigma (1-q)^3 / h^2: regular at r = 0.
  WELDSPH_HD static float grad_factor(float q, float /*r*/, float sigma, float inv_h) {
    if (q >= 1.0f) return 0.0f;
    const float t = 1.0f - q;
    return -20.0f * sigma * t * t * t * inv_h * inv_h;
  }
};

}  // namespace weldsph

// Cubic B-spline kernel (Monaghan 1992), written over the support radius h (W = 0 for r >= h),
// normalised in 3-D: integral of W over space = 1.
#pragma once
#include "weldsph/core/Platform.h"

namespace weldsph {

struct CubicSpline_Monaghan1992 {
  WELDSPH_HD static float sigma(float h) { return 8.0f / (kPi * h * h * h); }

  // W(r) with q = r / h.
  WELDSPH_HD static float W(float q, float sigma) {
    if (q <= 0.5f) return sigma * (6.0f * q * q * (q - 1.0f) + 1.0f);
    if (q < 1.0f) {
      const float t = 1.0f - q;
      return sigma * 2.0f * t * t * t;
    }
    return 0.0f;
  }

  // (dW/dr) / r, so that grad W = x_ij * gradFactor. Finite as r -> 0.
  WELDSPH_HD static float grad_factor(float q, float r, float sigma, float inv_h) {
    if (q >= 1.0f || r <= 1e-9f) return 0.0f;
    float dWdq;
    if (q <= 0.5f) {
      dWdq = sigma * 6.0f * q * (3.0f * q - 2.0f);
    } else {
      const float t = 1.0f - q;
      dWdq = -sigma * 6.0f * t * t;
    }
    return dWdq * inv_h / r;
  }
};

}  // namespace weldsph

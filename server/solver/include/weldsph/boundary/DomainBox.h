// Domain box with one mode per face: reflect (clamp onto the face, reverse the normal velocity
// scaled by the restitution coefficient) or open (the particle is dropped: flagged, counted and
// excluded from every pass afterwards; the regular sort moves it behind the live particles).
#pragma once
#include "weldsph/core/Config.h"
#include "weldsph/core/Platform.h"

namespace weldsph {

struct DomainBox {
  float lo[3];
  float hi[3];
  int mode[6];          // x-, x+, y-, y+, z-, z+
  float restitution[6];

  static DomainBox make(const SolverConfig& c) {
    DomainBox b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = c.domain_min[a];
      b.hi[a] = c.domain_max[a];
    }
    for (int f = 0; f < 6; ++f) {
      b.mode[f] = c.face_mode[f];
      b.restitution[f] = c.restitution[f];
    }
    return b;
  }

  // Returns true when the particle left through an open face.
  WELDSPH_HD bool apply(Vec4& p, Vec4& v) const {
    float* x[3] = {&p.x, &p.y, &p.z};
    float* u[3] = {&v.x, &v.y, &v.z};
    bool dropped = false;
    for (int a = 0; a < 3; ++a) {
      if (*x[a] < lo[a]) {
        if (mode[2 * a] == kFaceOpen) {
          dropped = true;
        } else {
          *x[a] = lo[a];
          if (*u[a] < 0.0f) *u[a] = -restitution[2 * a] * *u[a];
        }
      } else if (*x[a] > hi[a]) {
        if (mode[2 * a + 1] == kFaceOpen) {
          dropped = true;
        } else {
          *x[a] = hi[a];
          if (*u[a] > 0.0f) *u[a] = -restitution[2 * a + 1] * *u[a];
        }
      }
    }
    return dropped;
  }
};

}  // namespace weldsph

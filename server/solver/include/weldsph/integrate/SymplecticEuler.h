// Semi-implicit (symplectic) Euler: v += dt a (optional), x += dt v; then the domain box faces.
#pragma once
#include "weldsph/boundary/DomainBox.h"

namespace weldsph {

struct SymplecticEuler {
  Vec4* pos;
  Vec4* vel;
  const Vec4* accel;   // null: velocities are already final (DFSPH)
  uint8_t* flags;
  DomainBox box;
  float dt;

  WELDSPH_HD void operator()(uint32_t i) const {
    Vec4 v = vel[i];
    if (accel) {
      const Vec4 a = accel[i];
      v.x += dt * a.x;
      v.y += dt * a.y;
      v.z += dt * a.z;
    }
    Vec4 p = pos[i];
    p.x += dt * v.x;
    p.y += dt * v.y;
    p.z += dt * v.z;
    if (box.apply(p, v)) flags[i] |= kFlagDropped;
    pos[i] = p;
    vel[i] = v;
  }
};

}  // namespace weldsph

// Solid particles: held still where they are connected to an anchor, rigid bodies where not.
//
// Connected components of the solid particles (bond: distance < link), by label propagation
// with pointer jumping over the neighbour grid, identical on CPU and GPU:
//   label_i = 0 for an anchored solid particle (clamped: kFlagFixed, or touching a boundary
//   particle), id_i + 1 for another solid particle, kNoLabel for liquid;
//   repeat  label_i = min(label_i, label_j over bonded solid j, label of the particle whose id is
//   label_i - 1)  until nothing changes.
// Every update only lowers a label to another valid one, so in-place updates (racing threads on
// the GPU) converge to the same fixed point: the smallest label of the cluster. Label 0 clusters
// are held (kFlagHeld); the others are detached (a solidified droplet, spatter).
//
// A detached cluster moves as one rigid body (thesis 3.1.10): after the pressure solve, the
// particle velocities of each cluster (which carry gravity, pressure and contact impulses) are
// replaced by the rigid field v = V + w x (x - c) with the cluster's momentum and angular
// momentum conserved: V = P / M, w = I^-1 L about the centre of mass c. The sums go by atomics
// into a table indexed by the slot of the cluster's root particle.
#pragma once
#include "weldsph/kernels/SphKernel.h"
#include "weldsph/neighbours/UniformGrid.h"

namespace weldsph {

constexpr uint32_t kNoLabel = 0xffffffffu;

WELDSPH_HD void atomic_add_f(float* a, float v) {
#if defined(__CUDA_ARCH__)
  atomicAdd(a, v);
#else
#pragma omp atomic
  *a += v;
#endif
}

struct CountAccum {
  uint32_t n;
  uint32_t pad;
  WELDSPH_HD static CountAccum identity() { return CountAccum{0u, 0u}; }
  WELDSPH_HD static CountAccum combine(CountAccum a, CountAccum b) { return CountAccum{a.n + b.n, a.pad + b.pad}; }
};

// slot_of_id[id] = current (sorted) slot.
struct InverseIds {
  const uint32_t* id;
  uint32_t* slot_of_id;
  WELDSPH_HD void operator()(uint32_t i) const { slot_of_id[id[i]] = i; }
};

struct ClusterLabelInit {
  UniformGrid grid;
  SphKernel kernel;
  const uint32_t* cell_start;
  const Vec4* pos;
  const uint32_t* id;
  const uint8_t* flags;
  float link2;
  uint32_t* label;
  WELDSPH_HD void operator()(uint32_t i) const {
    const uint8_t f = flags[i];
    if (!(f & kFlagSolid) || (f & kFlagDropped)) {
      label[i] = kNoLabel;
      return;
    }
    bool anchored = (f & kFlagFixed) != 0;
    if (!anchored) {
      auto fluid = [](uint32_t, const Vec4&, Vec3, float) {};
      auto boundary = [&](uint32_t, const Vec4&, Vec3, float r2) { anchored = anchored || r2 < link2; };
      for_each_neighbour(grid, cell_start, pos, xyz(pos[i]), kernel.h2, fluid, boundary);
    }
    label[i] = anchored ? 0u : id[i] + 1u;
  }
};

// One sweep; returns the number of labels lowered.
struct ClusterLabelPropagate {
  UniformGrid grid;
  SphKernel kernel;
  const uint32_t* cell_start;
  const Vec4* pos;
  const uint32_t* slot_of_id;
  float link2;
  uint32_t* label;
  WELDSPH_HD CountAccum operator()(uint32_t i) const {
    const uint32_t l0 = label[i];
    if (l0 == kNoLabel || l0 == 0u) return CountAccum{0u, 0u};
    uint32_t l = l0;
    auto fluid = [&](uint32_t j, const Vec4&, Vec3, float r2) {
      if (r2 >= link2) return;
      const uint32_t lj = label[j];
      if (lj < l) l = lj;
    };
    auto boundary = [](uint32_t, const Vec4&, Vec3, float) {};
    for_each_neighbour(grid, cell_start, pos, xyz(pos[i]), kernel.h2, fluid, boundary);
    if (l > 0u) {  // pointer jump: the label of the particle named by the label
      const uint32_t lr = label[slot_of_id[l - 1u]];
      if (lr < l) l = lr;
    }
    if (l < l0) {
      label[i] = l;
      return CountAccum{1u, 0u};
    }
    return CountAccum{0u, 0u};
  }
};

// Held flag from the labels; returns the number of detached solid particles (n) and of held
// ones (pad).
struct ClusterFlags {
  const uint32_t* label;
  uint8_t* flags;
  WELDSPH_HD CountAccum operator()(uint32_t i) const {
    const uint32_t l = label[i];
    uint8_t f = flags[i] & uint8_t(~kFlagHeld);
    const bool held = l == 0u;
    if (held) f |= kFlagHeld;
    flags[i] = f;
    return CountAccum{(l != kNoLabel && !held) ? 1u : 0u, held ? 1u : 0u};
  }
};

// Every solid particle held (rigid clusters off: the thesis's freeze); returns the held count (n).
struct HoldAllSolid {
  uint8_t* flags;
  WELDSPH_HD CountAccum operator()(uint32_t i) const {
    uint8_t f = flags[i] & uint8_t(~kFlagHeld);
    const bool held = (f & kFlagSolid) && !(f & kFlagDropped);
    if (held) f |= kFlagHeld;
    flags[i] = f;
    return CountAccum{held ? 1u : 0u, 0u};
  }
};

// Held particles: zero velocity (and acceleration, where one is pending).
struct SolidHold {
  const uint8_t* flags;
  Vec4* vel;
  Vec4* accel;  // may be null
  WELDSPH_HD void operator()(uint32_t i) const {
    if (!(flags[i] & kFlagHeld)) return;
    Vec4 v = vel[i];
    v.x = v.y = v.z = 0.0f;
    vel[i] = v;
    if (accel) accel[i] = Vec4{0.0f, 0.0f, 0.0f, 0.0f};
  }
};

// Cluster table, per root slot: s0 = (M, M dx) about the root particle's position, s1 = (P, -),
// s2 = (L about c, -), s3 = (Ixx Iyy Izz -), s4 = (Ixy Ixz Iyz -).
struct ClusterTable {
  Vec4* s0;
  Vec4* s1;
  Vec4* s2;
  Vec4* s3;
  Vec4* s4;
};

WELDSPH_HD bool detached(uint32_t l) { return l != kNoLabel && l != 0u; }

struct ClusterMoments {
  const Vec4* pos;
  const Vec4* vel;
  const uint32_t* label;
  const uint32_t* slot_of_id;
  ClusterTable t;
  WELDSPH_HD void operator()(uint32_t i) const {
    const uint32_t l = label[i];
    if (!detached(l)) return;
    const uint32_t r = slot_of_id[l - 1u];
    const Vec4 p = pos[i];
    const Vec4 pr = pos[r];
    const float m = p.w;
    const Vec4 v = vel[i];
    atomic_add_f(&t.s0[r].x, m);
    atomic_add_f(&t.s0[r].y, m * (p.x - pr.x));
    atomic_add_f(&t.s0[r].z, m * (p.y - pr.y));
    atomic_add_f(&t.s0[r].w, m * (p.z - pr.z));
    atomic_add_f(&t.s1[r].x, m * v.x);
    atomic_add_f(&t.s1[r].y, m * v.y);
    atomic_add_f(&t.s1[r].z, m * v.z);
  }
};

// Centre-of-mass offset of particle i in its cluster (and the cluster's V).
WELDSPH_HD Vec3 cluster_offset(const Vec4* pos, const ClusterTable& t, uint32_t i, uint32_t r, Vec3& V) {
  const Vec4 s0 = t.s0[r];
  const float inv_m = s0.x > 0.0f ? 1.0f / s0.x : 0.0f;
  const Vec4 s1 = t.s1[r];
  V = Vec3{s1.x * inv_m, s1.y * inv_m, s1.z * inv_m};
  const Vec4 p = pos[i];
  const Vec4 pr = pos[r];
  return Vec3{p.x - pr.x - s0.y * inv_m, p.y - pr.y - s0.z * inv_m, p.z - pr.z - s0.w * inv_m};
}

struct ClusterAngular {
  const Vec4* pos;
  const Vec4* vel;
  const uint32_t* label;
  const uint32_t* slot_of_id;
  ClusterTable t;
  float particle_inertia;  // added to I per particle (per unit mass), a regulariser
  WELDSPH_HD void operator()(uint32_t i) const {
    const uint32_t l = label[i];
    if (!detached(l)) return;
    const uint32_t r = slot_of_id[l - 1u];
    Vec3 V;
    const Vec3 d = cluster_offset(pos, t, i, r, V);
    const float m = pos[i].w;
    const Vec3 u = xyz(vel[i]) - V;
    atomic_add_f(&t.s2[r].x, m * (d.y * u.z - d.z * u.y));
    atomic_add_f(&t.s2[r].y, m * (d.z * u.x - d.x * u.z));
    atomic_add_f(&t.s2[r].z, m * (d.x * u.y - d.y * u.x));
    const float d2 = norm2(d);
    const float own = m * particle_inertia;
    atomic_add_f(&t.s3[r].x, m * (d2 - d.x * d.x) + own);
    atomic_add_f(&t.s3[r].y, m * (d2 - d.y * d.y) + own);
    atomic_add_f(&t.s3[r].z, m * (d2 - d.z * d.z) + own);
    atomic_add_f(&t.s4[r].x, -m * d.x * d.y);
    atomic_add_f(&t.s4[r].y, -m * d.x * d.z);
    atomic_add_f(&t.s4[r].z, -m * d.y * d.z);
  }
};

// w = I^-1 L at each root (stored in s2.xyz; s2.w = 1 marks it solved).
struct ClusterSolve {
  const uint32_t* label;
  const uint32_t* id;
  ClusterTable t;
  WELDSPH_HD void operator()(uint32_t i) const {
    const uint32_t l = label[i];
    if (!detached(l) || l != id[i] + 1u) return;
    const Vec4 L = t.s2[i];
    const Vec4 D = t.s3[i];
    const Vec4 O = t.s4[i];
    const float a = D.x, b = D.y, c = D.z, d = O.x, e = O.y, f = O.z;
    const float A = b * c - f * f, B = e * f - d * c, C = d * f - b * e;
    const float det = a * A + d * B + e * C;
    Vec3 w{0.0f, 0.0f, 0.0f};
    if (fabsf(det) > 0.0f && is_finite(det)) {
      const float s = 1.0f / det;
      const float ia = A * s, ib = (a * c - e * e) * s, ic = (a * b - d * d) * s;
      const float id_ = B * s, ie = C * s, if_ = (d * e - a * f) * s;
      w = Vec3{ia * L.x + id_ * L.y + ie * L.z, id_ * L.x + ib * L.y + if_ * L.z, ie * L.x + if_ * L.y + ic * L.z};
    }
    t.s2[i] = Vec4{w.x, w.y, w.z, 1.0f};
  }
};

// Rigid velocity field; also the position correction that turns the integrator's straight
// step x += dt v into the exact rotation about the centre of mass (Rodrigues), so the shape is
// kept to rounding instead of dilating by (w dt)^2 / 2 per step.
struct ClusterVelocity {
  const Vec4* pos;
  Vec4* vel;
  const uint32_t* label;
  const uint32_t* slot_of_id;
  ClusterTable t;
  float dt;
  Vec4* correction;
  WELDSPH_HD void operator()(uint32_t i) const {
    const uint32_t l = label[i];
    if (!detached(l)) return;
    const uint32_t r = slot_of_id[l - 1u];
    Vec3 V;
    const Vec3 d = cluster_offset(pos, t, i, r, V);
    const Vec4 w4 = t.s2[r];
    const Vec3 w{w4.x, w4.y, w4.z};
    const Vec3 wxd{w.y * d.z - w.z * d.y, w.z * d.x - w.x * d.z, w.x * d.y - w.y * d.x};
    Vec4 v = vel[i];
    v.x = V.x + wxd.x;
    v.y = V.y + wxd.y;
    v.z = V.z + wxd.z;
    vel[i] = v;
    const float wn = sqrtf(norm2(w));
    Vec3 c{0.0f, 0.0f, 0.0f};
    if (wn > 0.0f) {
      const float th = wn * dt;
      const Vec3 k = (1.0f / wn) * w;
      const Vec3 kxd = (1.0f / wn) * wxd;
      const Vec3 Rd = cosf(th) * d + sinf(th) * kxd + ((1.0f - cosf(th)) * dot(k, d)) * k;
      c = Rd - d - dt * wxd;
    }
    correction[i] = Vec4{c.x, c.y, c.z, 0.0f};
  }
};

// After the integrator: x += correction for the particles of detached clusters.
struct ClusterRotate {
  const uint32_t* label;
  const Vec4* correction;
  Vec4* pos;
  WELDSPH_HD void operator()(uint32_t i) const {
    if (!detached(label[i])) return;
    const Vec4 c = correction[i];
    Vec4 p = pos[i];
    p.x += c.x;
    p.y += c.y;
    p.z += c.z;
    pos[i] = p;
  }
};

}  // namespace weldsph

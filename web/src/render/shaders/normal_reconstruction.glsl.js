// View-space normals from the smoothed eye-distance texture: positions of neighbouring texels
// are unprojected, and along each axis the smaller of the forward/backward differences is used
// so normals at silhouettes do not bend towards the background.
export const normalReconstructionFragment = /* glsl */ `
precision highp float;
layout(location = 0) out highp vec4 fragColor;
in vec2 vUv;
uniform sampler2D tDepth;
uniform vec2 uTexel;
uniform vec2 uInvFocal; // (1/P00, 1/P11) of the projection
vec3 viewPos(vec2 uv, float d) {
  vec2 ndc = uv * 2.0 - 1.0;
  return vec3(ndc * uInvFocal * d, -d);
}
vec3 at(vec2 uv, vec3 fallback) {
  vec4 s = texture(tDepth, uv);
  return s.a > 0.0 ? viewPos(uv, s.r) : fallback;
}
void main() {
  vec4 c = texture(tDepth, vUv);
  if (c.a <= 0.0) { fragColor = vec4(0.0); return; }
  vec3 p = viewPos(vUv, c.r);
  vec3 big = p + vec3(0.0, 0.0, 1e3);
  vec3 dxf = at(vUv + vec2(uTexel.x, 0.0), big) - p;
  vec3 dxb = p - at(vUv - vec2(uTexel.x, 0.0), big);
  vec3 dyf = at(vUv + vec2(0.0, uTexel.y), big) - p;
  vec3 dyb = p - at(vUv - vec2(0.0, uTexel.y), big);
  vec3 dx = abs(dxf.z) < abs(dxb.z) ? dxf : dxb;
  vec3 dy = abs(dyf.z) < abs(dyb.z) ? dyf : dyb;
  vec3 n = normalize(cross(dx, dy));
  if (n.z < 0.0) n = -n;
  fragColor = vec4(n, c.r);
}`;

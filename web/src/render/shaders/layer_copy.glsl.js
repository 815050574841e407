// Copies the cached static-particle layer into the working depth target, restoring its depth
// buffer from the stored eye distance, so dynamic particles are depth-tested against it.
export const layerCopyFragment = /* glsl */ `
precision highp float;
layout(location = 0) out highp vec4 fragColor;
in vec2 vUv;
uniform sampler2D tLayer;
uniform mat4 uProjection;
void main() {
  vec4 s = texture(tLayer, vUv);
  if (s.a <= 0.0) discard;
  float z = -s.r;
  float clipZ = uProjection[2][2] * z + uProjection[3][2];
  float clipW = -z;
  gl_FragDepth = 0.5 * clipZ / clipW + 0.5;
  fragColor = s;
}`;

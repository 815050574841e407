// Pass 2: separable bilateral smoothing of the particle depth (horizontal then vertical,
// `iterations` times), turning the bumpy sphere carpet into a continuous metal surface.
import * as THREE from 'three';
import { FullScreenQuad } from 'three/addons/postprocessing/Pass.js';
import { fullscreenVertex } from '../shaders/fullscreen.glsl.js';
import { bilateralDepthFragment } from '../shaders/bilateral_depth.glsl.js';

export class BilateralDepthPass {
  constructor({ iterations = 2, filterScale = 3.0, depthFalloff = 6.0 } = {}) {
    this.iterations = iterations;
    this.material = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: fullscreenVertex, fragmentShader: bilateralDepthFragment,
      uniforms: {
        tDepth: { value: null }, uDirection: { value: new THREE.Vector2() },
        uRadius: { value: 0.001 }, uProjScale: { value: 1000 },
        uFilterScale: { value: filterScale }, uDepthFalloff: { value: depthFalloff },
      },
      depthTest: false, depthWrite: false,
    });
    this.quad = new FullScreenQuad(this.material);
  }

  /** Smooths `source` using ping-pong targets a/b; returns the target holding the result. */
  render(renderer, source, a, b, radius, projScale) {
    if (this.iterations <= 0) return source;
    const u = this.material.uniforms;
    u.uRadius.value = radius;
    u.uProjScale.value = projScale;
    let input = source;
    for (let i = 0; i < this.iterations; i++) {
      u.tDepth.value = input.texture;
      u.uDirection.value.set(1 / source.width, 0);
      renderer.setRenderTarget(a);
      this.quad.render(renderer);
      u.tDepth.value = a.texture;
      u.uDirection.value.set(0, 1 / source.height);
      renderer.setRenderTarget(b);
      this.quad.render(renderer);
      input = b;
    }
    return b;
  }
}

// Pass 3: view-space normals rebuilt from the smoothed depth.
import * as THREE from 'three';
import { FullScreenQuad } from 'three/addons/postprocessing/Pass.js';
import { fullscreenVertex } from '../shaders/fullscreen.glsl.js';
import { normalReconstructionFragment } from '../shaders/normal_reconstruction.glsl.js';

export class NormalReconstructionPass {
  constructor() {
    this.material = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: fullscreenVertex, fragmentShader: normalReconstructionFragment,
      uniforms: { tDepth: { value: null }, uTexel: { value: new THREE.Vector2() }, uInvFocal: { value: new THREE.Vector2() } },
      depthTest: false, depthWrite: false,
    });
    this.quad = new FullScreenQuad(this.material);
  }

  render(renderer, depth, camera, target) {
    const u = this.material.uniforms;
    u.tDepth.value = depth.texture;
    u.uTexel.value.set(1 / depth.width, 1 / depth.height);
    const e = camera.projectionMatrix.elements;
    u.uInvFocal.value.set(1 / e[0], 1 / e[5]);
    renderer.setRenderTarget(target);
    this.quad.render(renderer);
  }
}

// Restores the cached static-particle layer (colour and depth) into the working target, or
// copies a thickness layer, before this frame's dynamic particles are added.
import * as THREE from 'three';
import { FullScreenQuad } from 'three/addons/postprocessing/Pass.js';
import { fullscreenVertex } from '../shaders/fullscreen.glsl.js';
import { layerCopyFragment } from '../shaders/layer_copy.glsl.js';

export class LayerCopyPass {
  constructor() {
    this.depthCopy = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: fullscreenVertex, fragmentShader: layerCopyFragment,
      uniforms: { tLayer: { value: null }, uProjection: { value: new THREE.Matrix4() } },
      depthTest: true, depthWrite: true,
    });
    this.plainCopy = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: fullscreenVertex,
      fragmentShader: 'precision highp float; layout(location = 0) out highp vec4 fragColor; in vec2 vUv; uniform sampler2D tLayer; void main(){ fragColor = texture(tLayer, vUv); }',
      uniforms: { tLayer: { value: null } }, depthTest: false, depthWrite: false,
    });
    this.quad = new FullScreenQuad(this.depthCopy);
  }

  /** Clears `target` and fills it with `layer` (colour + reconstructed depth). */
  copyWithDepth(renderer, layer, camera, target) {
    this.depthCopy.uniforms.tLayer.value = layer.texture;
    this.depthCopy.uniforms.uProjection.value.copy(camera.projectionMatrix);
    this.run(renderer, this.depthCopy, target);
  }

  copy(renderer, layer, target) {
    this.plainCopy.uniforms.tLayer.value = layer.texture;
    this.run(renderer, this.plainCopy, target);
  }

  run(renderer, material, target) {
    renderer.setRenderTarget(target);
    renderer.setClearColor(0x000000, 0);
    renderer.clear(true, true, false);
    this.quad.material = material;
    this.quad.render(renderer);
  }
}

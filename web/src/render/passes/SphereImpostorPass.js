// Pass 1: particles as ray-cast sphere impostors into a float target (eye distance,
// temperature, phase) with a depth buffer; and the thickness variant (additive, no depth test).
import * as THREE from 'three';
import { sphereVertex, sphereDepthFragment, sphereThicknessFragment } from '../shaders/sphere_impostor.glsl.js';

export class SphereImpostorPass {
  constructor() {
    this.uniforms = {
      uRadius: { value: 0.001 },
      uProjScale: { value: 1000 },
      uProjection: { value: new THREE.Matrix4() },
    };
    this.depthMaterial = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: sphereVertex, fragmentShader: sphereDepthFragment,
      uniforms: this.uniforms, depthTest: true, depthWrite: true,
    });
    this.thicknessMaterial = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: sphereVertex, fragmentShader: sphereThicknessFragment,
      uniforms: this.uniforms, depthTest: false, depthWrite: false,
      blending: THREE.CustomBlending, blendEquation: THREE.AddEquation,
      blendSrc: THREE.OneFactor, blendDst: THREE.OneFactor,
    });
  }

  setView(camera, radius, viewportHeight) {
    this.uniforms.uRadius.value = radius;
    this.uniforms.uProjScale.value = viewportHeight * 0.5 * camera.projectionMatrix.elements[5];
    this.uniforms.uProjection.value.copy(camera.projectionMatrix);
  }

  /** Splats `scene`'s points into `target`; clear=false keeps what is there (depth-tested). */
  renderDepth(renderer, scene, camera, target, clear) {
    this.render(renderer, scene, camera, target, clear, this.depthMaterial);
  }

  renderThickness(renderer, scene, camera, target, clear) {
    this.render(renderer, scene, camera, target, clear, this.thicknessMaterial);
  }

  render(renderer, scene, camera, target, clear, material) {
    scene.overrideMaterial = material;
    renderer.setRenderTarget(target);
    if (clear) {
      renderer.setClearColor(0x000000, 0);
      renderer.clear(true, true, false);
    }
    const auto = renderer.autoClear;
    renderer.autoClear = false; // render() would otherwise wipe the restored static layer
    renderer.render(scene, camera);
    renderer.autoClear = auto;
    scene.overrideMaterial = null;
  }
}

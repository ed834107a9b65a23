// The 3D view's renderer for a browser whose WebGL is software (SwiftShader,
// llvmpipe: a machine without a GPU, a remote desktop, a headless browser).
// Such a WebGL is slow to draw a scene of ~100k points and is read back into
// the page's compositor after every frame, stalling the page's thread; this
// one projects the points itself into a depth-tested 2D image, which the
// compositor takes as it is. It draws what the WebGL view draws: square
// points of a fixed size in pixels, nearest in front, the target and sample
// rings on top, the last action's arrow.

import * as THREE from 'three';
import { packRgb, splatPoints } from './splat.js';

function cssColour(hex) { return `#${hex.toString(16).padStart(6, '0')}`; }

export class PointSplatter {
  constructor() {
    this.domElement = document.createElement('canvas');
    this.context = this.domElement.getContext('2d', { alpha: false });
    this.pixelRatio = 1;
    this.width = 0;
    this.height = 0;
    this.clearPixel = packRgb(0, 0, 0);
    this.imageData = null;  // the canvas's pixels: `pixels` (packed RGBA) and `depth` over them
    this.pixels = null;
    this.depth = null;
    this.matrix = new THREE.Matrix4();
    this.scratch = new THREE.Vector4();
    this.info = { render: { points: 0 } };
  }

  setPixelRatio(ratio) { this.pixelRatio = ratio; }

  setClearColor(hex) { this.clearPixel = packRgb((hex >> 16) & 255, (hex >> 8) & 255, hex & 255); }

  /** Sizes the canvas in CSS pixels; its buffers are in device pixels. */
  setSize(cssWidth, cssHeight) {
    const w = Math.max(1, Math.floor(cssWidth * this.pixelRatio));
    const h = Math.max(1, Math.floor(cssHeight * this.pixelRatio));
    this.domElement.style.width = `${cssWidth}px`;
    this.domElement.style.height = `${cssHeight}px`;
    if (w === this.width && h === this.height) return;
    this.width = w;
    this.height = h;
    this.domElement.width = w;
    this.domElement.height = h;
    this.imageData = this.context.createImageData(w, h);
    this.pixels = new Uint32Array(this.imageData.data.buffer);
    this.depth = new Float32Array(w * h);
  }

  dispose() { this.imageData = null; this.pixels = null; this.depth = null; }

  /**
   * Draws `n` points (xyz in `positions`, 8-bit rgb in `colours`) of `size`
   * CSS pixels seen by `camera`, then `rings` ({position, radius, colour})
   * and `arrows` ({from, to, headLength, headWidth, colour}) on top.
   */
  render({ positions, colours, n, size }, camera, rings = [], arrows = []) {
    if (!this.imageData) return;
    camera.updateMatrixWorld();
    const m = this.matrix.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse).elements;
    splatPoints({ positions, colours, n }, m,
      { near: camera.near, far: camera.far, size: size * this.pixelRatio, clearPixel: this.clearPixel }, this);
    this.context.putImageData(this.imageData, 0, 0);
    this.info.render.points = n;
    const focal = camera.projectionMatrix.elements[5] * this.height / 2;  // pixels per metre at unit depth
    for (const r of rings) this.drawRing(r, focal);
    for (const a of arrows) this.drawArrow(a, focal);
  }

  /** The point's pixel position and depth, or null when it is not in front of the camera. */
  project(p) {
    const v = this.scratch.set(p.x, p.y, p.z, 1).applyMatrix4(this.matrix);
    if (!(v.w > 0)) return null;
    return { x: (v.x / v.w + 1) * this.width / 2, y: (1 - v.y / v.w) * this.height / 2, depth: v.w };
  }

  drawRing({ position, radius, colour }, focal) {
    const c = this.project(position);
    if (!c) return;
    // The WebGL view's ring spans 0.7 to 1 of its radius.
    const outer = radius * focal / c.depth;
    const ctx = this.context;
    ctx.beginPath();
    ctx.arc(c.x, c.y, outer * 0.85, 0, 2 * Math.PI);
    ctx.strokeStyle = cssColour(colour);
    ctx.lineWidth = Math.max(1, outer * 0.3);
    ctx.stroke();
  }

  drawArrow({ from, to, headLength, headWidth, colour }, focal) {
    const direction = new THREE.Vector3().subVectors(to, from);
    const length = direction.length();
    if (!(length > 0)) return;
    direction.divideScalar(length);
    const tail = this.project(from);
    const tip = this.project(to);
    const neck = this.project(to.clone().addScaledVector(direction, -Math.min(headLength, length)));
    if (!tail || !tip || !neck) return;
    const ctx = this.context;
    ctx.strokeStyle = ctx.fillStyle = cssColour(colour);
    ctx.lineWidth = Math.max(1, this.pixelRatio);
    ctx.beginPath();
    ctx.moveTo(tail.x, tail.y);
    ctx.lineTo(neck.x, neck.y);
    ctx.stroke();
    // The head: a triangle across the shaft on screen, as wide as the cone.
    const dx = tip.x - neck.x, dy = tip.y - neck.y;
    const d = Math.hypot(dx, dy);
    const halfWidth = (headWidth / 2) * focal / neck.depth;
    const nx = d > 0 ? -dy / d : 1, ny = d > 0 ? dx / d : 0;
    ctx.beginPath();
    ctx.moveTo(tip.x, tip.y);
    ctx.lineTo(neck.x + nx * halfWidth, neck.y + ny * halfWidth);
    ctx.lineTo(neck.x - nx * halfWidth, neck.y - ny * halfWidth);
    ctx.closePath();
    ctx.fill();
  }
}

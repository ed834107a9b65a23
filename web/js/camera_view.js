// The camera view: the scene's RGB image rebuilt from the map frame's pixel
// indices (row × width + column of the organised cloud), the selected
// layer's colours blended over it by weight, the chosen target's supervoxel
// outlined. Drawn at most once per animation frame.

import { colourPoints } from './colours.js';
import { NO_SEGMENT } from './frame.js';
import { h, replaceChildren } from './dom.js';
import { pageStatus } from './state.js';

export class CameraView {
  constructor(root) {
    this.root = root;
    this.canvas = h('canvas', { class: 'camera', 'aria-label': 'Camera image with the map overlaid' });
    this.note = h('p', { class: 'muted camera-note' });
    replaceChildren(root, this.canvas, this.note);
    this.ctx = this.canvas.getContext('2d');
    this.scene = null;
    this.overlay = null;
    this.layer = 'rgb';
    this.threshold = 0;
    this.highlight = null;
    this.scheduled = false;
  }

  setScene(frame) { this.scene = frame; this.schedule(); }
  setOverlay(frame) { this.overlay = frame; this.schedule(); }
  setLayer(layer) { this.layer = layer; this.schedule(); }
  setThreshold(t) { this.threshold = t; this.schedule(); }
  setHighlight(segment) { this.highlight = segment; this.schedule(); }

  schedule() {
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => { this.scheduled = false; this.draw(); });
  }

  draw() {
    const scene = this.scene;
    if (!scene) { this.note.textContent = 'No map yet.'; return; }
    if (!scene.width || !scene.height) {
      this.note.textContent = 'The cloud is not organised: no camera image.';
      pageStatus.cameraPixelsDrawn = 0;
      return;
    }
    const { width, height } = scene;
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
    const image = this.ctx.createImageData(width, height);
    const data = image.data;
    const size = width * height;
    // Decimated frames leave holes: each point fills a block as large as the
    // decimation step, so the image stays readable.
    const step = scene.decimated && scene.n ? Math.max(1, Math.ceil(Math.sqrt(scene.totalPoints / scene.n))) : 1;
    const plot = (frame, colours, alphaOf) => {
      let drawn = 0;
      for (let i = 0; i < frame.n; i += 1) {
        const p = frame.pixels[i];
        if (p >= size) continue;
        const a = alphaOf(i);
        if (a <= 0) continue;
        const x0 = p % width, y0 = (p - x0) / width;
        for (let dy = 0; dy < step && y0 + dy < height; dy += 1) {
          for (let dx = 0; dx < step && x0 + dx < width; dx += 1) {
            const o = 4 * ((y0 + dy) * width + x0 + dx);
            data[o] = data[o] * (1 - a) + colours[3 * i] * a;
            data[o + 1] = data[o + 1] * (1 - a) + colours[3 * i + 1] * a;
            data[o + 2] = data[o + 2] * (1 - a) + colours[3 * i + 2] * a;
            data[o + 3] = 255;
          }
        }
        drawn += 1;
      }
      return drawn;
    };
    const rgb = new Uint8Array(3 * scene.n);
    colourPoints(scene, 'rgb', 0, null, rgb);
    let drawn = plot(scene, rgb, () => 1);
    const overlayLayer = this.layer === 'rgb' ? null : this.layer;
    let note = `${width}×${height}, iteration ${scene.iteration}`;
    if (overlayLayer === 'supervoxels') {
      const c = new Uint8Array(3 * scene.n);
      colourPoints(scene, 'supervoxels', 0, this.highlight, c);
      plot(scene, c, (i) => (scene.segments[i] === NO_SEGMENT ? 0 : 0.6));
    } else if (overlayLayer && this.overlay && this.overlay.width === width && this.overlay.height === height) {
      const o = this.overlay;
      const c = new Uint8Array(3 * o.n);
      colourPoints(o, overlayLayer, this.threshold, this.highlight, c);
      const cut = this.threshold * 255;
      plot(o, c, (i) => (o.segments[i] === NO_SEGMENT || o.rgbw[4 * i + 3] < cut ? 0 : 0.35 + 0.5 * (o.rgbw[4 * i + 3] / 255)));
      if (o.iteration !== scene.iteration) note += ` (${overlayLayer} of iteration ${o.iteration})`;
    } else if (overlayLayer) {
      note += `; no ${overlayLayer} map yet`;
    }
    if (scene.targetSegment >= 0) {
      const t = new Uint8Array(3 * scene.n).fill(255);
      plot(scene, t, (i) => (scene.segments[i] === scene.targetSegment ? 0.7 : 0));
      note += `; target: supervoxel ${scene.targetSegment} (white)`;
    }
    this.ctx.putImageData(image, 0, 0);
    pageStatus.cameraPixelsDrawn = drawn;
    this.note.textContent = note;
  }
}

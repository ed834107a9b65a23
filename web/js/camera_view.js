// The camera view: the scene's RGB image rebuilt from the map frame's pixel
// indices (row × width + column of the organised cloud), the selected
// layer's colours blended over it by weight, the chosen target's supervoxel
// in green. Drawn at most once per animation frame.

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
    this.image = null;
    this.colours = new Uint8Array(0);
    this.alphas = new Float32Array(0);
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

  /** Scratch arrays of at least n points (kept between draws). */
  scratch(n) {
    if (this.colours.length < 3 * n) {
      this.colours = new Uint8Array(3 * n);
      this.alphas = new Float32Array(n);
    }
    return [this.colours, this.alphas];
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
    if (!this.image || this.image.width !== width || this.image.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
      this.image = this.ctx.createImageData(width, height);
    }
    const data = this.image.data;
    data.fill(0);
    // Decimated frames leave holes: each point fills a block as large as the
    // decimation step, so the image stays readable.
    const step = scene.decimated && scene.n ? Math.max(1, Math.ceil(Math.sqrt(scene.totalPoints / scene.n))) : 1;
    const [colours, alphas] = this.scratch(Math.max(scene.n, this.overlay ? this.overlay.n : 0));

    colourPoints(scene, 'rgb', 0, null, colours);
    alphas.fill(1, 0, scene.n);
    const drawn = blend(data, width, height, step, scene.pixels, scene.n, colours, alphas);

    const overlayLayer = this.layer === 'rgb' ? null : this.layer;
    let note = `${width}×${height}, iteration ${scene.iteration}`;
    if (overlayLayer === 'supervoxels') {
      colourPoints(scene, 'supervoxels', 0, this.highlight, colours);
      for (let i = 0; i < scene.n; i += 1) alphas[i] = scene.segments[i] === NO_SEGMENT ? 0 : 0.6;
      blend(data, width, height, step, scene.pixels, scene.n, colours, alphas);
    } else if (overlayLayer && this.overlay && this.overlay.width === width && this.overlay.height === height) {
      const o = this.overlay;
      colourPoints(o, overlayLayer, this.threshold, this.highlight, colours);
      const cut = this.threshold * 255;
      for (let i = 0; i < o.n; i += 1) {
        const w = o.rgbw[4 * i + 3];
        alphas[i] = o.segments[i] === NO_SEGMENT || w < cut ? 0 : 0.35 + 0.5 * (w / 255);
      }
      blend(data, width, height, step, o.pixels, o.n, colours, alphas);
      if (o.iteration !== scene.iteration) note += ` (${overlayLayer} of iteration ${o.iteration})`;
    } else if (overlayLayer) {
      note += `; no ${overlayLayer} map yet`;
    }
    if (scene.targetSegment >= 0) {
      for (let i = 0; i < scene.n; i += 1) {
        alphas[i] = scene.segments[i] === scene.targetSegment ? 0.7 : 0;
        colours[3 * i] = 57; colours[3 * i + 1] = 255; colours[3 * i + 2] = 20;
      }
      blend(data, width, height, step, scene.pixels, scene.n, colours, alphas);
      note += `; target: supervoxel ${scene.targetSegment} (green)`;
    }
    this.ctx.putImageData(this.image, 0, 0);
    pageStatus.cameraPixelsDrawn = drawn;
    this.note.textContent = note;
  }
}

/**
 * Blends n points' colours into RGBA `data` at their pixel indices, each as a
 * step × step block, with alpha per point (0: skipped). Returns the points drawn.
 */
function blend(data, width, height, step, pixels, n, colours, alphas) {
  const size = width * height;
  let drawn = 0;
  for (let i = 0; i < n; i += 1) {
    const a = alphas[i];
    const p = pixels[i];
    if (a <= 0 || p >= size) continue;
    const r = colours[3 * i], g = colours[3 * i + 1], b = colours[3 * i + 2];
    const x0 = p % width, y0 = (p - x0) / width;
    const x1 = Math.min(width, x0 + step), y1 = Math.min(height, y0 + step);
    for (let y = y0; y < y1; y += 1) {
      for (let o = 4 * (y * width + x0), end = 4 * (y * width + x1); o < end; o += 4) {
        if (a >= 1) {
          data[o] = r; data[o + 1] = g; data[o + 2] = b;
        } else {
          data[o] += (r - data[o]) * a; data[o + 1] += (g - data[o + 1]) * a; data[o + 2] += (b - data[o + 2]) * a;
        }
        data[o + 3] = 255;
      }
    }
    drawn += 1;
  }
  return drawn;
}

// Colours of the maps, the same as the engine's (engine/perception/display.cpp):
// the blue → white → red ramp of weights, and one colour per
// supervoxel id (golden-ratio hues).

import { NO_SEGMENT } from './frame.js';

/** [r, g, b] bytes of a weight in [0, 1] on the maps' ramp. */
export function weightColour(w) {
  w = Math.min(1, Math.max(0, w));
  const clamp = (v) => Math.min(1, Math.max(0, v));
  const r = clamp(2 * w - 0.5) * 2;
  const g = 1 - Math.abs(2 * w - 1);
  const b = clamp(1.5 - 2 * w) * 2;
  const byte = (v) => Math.round(255 * Math.min(v, 1));
  return [byte(r), byte(g), byte(b)];
}

/** A CSS gradient of the ramp (for legends). */
export function rampGradient() {
  const stops = [];
  for (let i = 0; i <= 20; i += 1) {
    const [r, g, b] = weightColour(i / 20);
    stops.push(`rgb(${r},${g},${b}) ${i * 5}%`);
  }
  return `linear-gradient(to right, ${stops.join(', ')})`;
}

/** [r, g, b] bytes of a supervoxel id. */
export function segmentColour(id) {
  const hue = ((0.1 + 0.6180339887 * id) % 1) * 6;
  const s = 0.75;
  const v = 0.55 + (0.4 * ((Math.imul(id, 7919) >>> 0) % 5)) / 4;
  const sector = Math.floor(hue);
  const f = hue - sector, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  const table = [[v, t, p], [q, v, p], [p, v, t], [p, q, v], [t, p, v], [v, p, q]];
  return table[sector].map((x) => Math.round(255 * x));
}

const palette = [];
function paletteColour(id) {
  let c = palette[id];
  if (!c) { c = segmentColour(id); palette[id] = c; }
  return c;
}

const GREY = 60;
const HIGHLIGHT = [255, 0, 255];

/**
 * Fills `out` (3 bytes a point) with the colours of `frame` shown as `layer`:
 * rgb / relevance / choice / affordances take the frame's colours (weights
 * under `threshold` in grey for the weighted layers), supervoxels one colour
 * per id; points of supervoxel `highlight` in magenta.
 */
export function colourPoints(frame, layer, threshold, highlight, out) {
  const { n, rgbw, segments } = frame;
  const cut = Math.round(threshold * 255);
  const weighted = layer === 'relevance' || layer === 'choice' || layer === 'affordances';
  for (let i = 0, j = 0, k = 0; i < n; i += 1, j += 4, k += 3) {
    const seg = segments[i];
    if (highlight !== null && seg === highlight) {
      out[k] = HIGHLIGHT[0]; out[k + 1] = HIGHLIGHT[1]; out[k + 2] = HIGHLIGHT[2];
    } else if (layer === 'supervoxels') {
      if (seg === NO_SEGMENT) { out[k] = out[k + 1] = out[k + 2] = 25; continue; }
      const c = paletteColour(seg);
      out[k] = c[0]; out[k + 1] = c[1]; out[k + 2] = c[2];
    } else if (weighted && cut > 0 && rgbw[j + 3] < cut) {
      out[k] = out[k + 1] = out[k + 2] = GREY;
    } else {
      out[k] = rgbw[j]; out[k + 1] = rgbw[j + 1]; out[k + 2] = rgbw[j + 2];
    }
  }
}

// The canvas renderer's core (web/js/splat.js), in node: where points land,
// which one a pixel keeps, what is clipped.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { packRgb, splatPoints } from '../../web/js/splat.js';

// clip = (x, y, 0, z): a camera at the origin looking along +z, the image
// spanning x/z and y/z in [−1, 1] (WebGL's normalised coordinates, y up).
const M = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0];
const CLEAR = packRgb(17, 20, 24);
const OPTIONS = { near: 0.01, far: 50, size: 2, clearPixel: CLEAR };

function image(width = 10, height = 10) {
  return { width, height, pixels: new Uint32Array(width * height), depth: new Float32Array(width * height) };
}

function draw(points, img = image(), options = OPTIONS) {
  const positions = new Float32Array(points.flatMap((p) => p.xyz));
  const colours = new Uint8Array(points.flatMap((p) => p.rgb));
  const drawn = splatPoints({ positions, colours, n: points.length }, M, options, img);
  return { img, drawn };
}

/** The pixels (as [column, row]) holding `colour`. */
function where(img, colour) {
  const out = [];
  img.pixels.forEach((p, k) => { if (p === colour) out.push([k % img.width, Math.floor(k / img.width)]); });
  return out;
}

test('a packed pixel reads back as its bytes, opaque', () => {
  const px = new Uint32Array([packRgb(1, 2, 3)]);
  assert.deepEqual([...new Uint8Array(px.buffer)], [1, 2, 3, 255]);
});

test('a point is a square of its size around where it projects', () => {
  const { img, drawn } = draw([{ xyz: [0, 0, 1], rgb: [255, 0, 0] }]);
  assert.equal(drawn, 1);
  assert.deepEqual(where(img, packRgb(255, 0, 0)), [[4, 4], [5, 4], [4, 5], [5, 5]]);
  assert.equal(where(img, CLEAR).length, 96);
  // Three pixels wide: centred on the pixel it falls in.
  const wide = draw([{ xyz: [0.1, 0, 1], rgb: [0, 255, 0] }], image(), { ...OPTIONS, size: 3 });
  assert.deepEqual(where(wide.img, packRgb(0, 255, 0)).map(([x]) => x).sort(), [4, 4, 4, 5, 5, 5, 6, 6, 6]);
});

test('up in the camera is up in the image, and right is right', () => {
  const { img } = draw([{ xyz: [0.6, 0.6, 1], rgb: [0, 0, 255] }]);
  for (const [x, y] of where(img, packRgb(0, 0, 255))) {
    assert.ok(x >= 7 && y <= 2, `pixel ${x}, ${y}`);
  }
});

test('the nearer point keeps the pixel, whichever is drawn first', () => {
  const near = { xyz: [0, 0, 0.5], rgb: [9, 9, 9] }, far = { xyz: [0, 0, 2], rgb: [200, 200, 200] };
  for (const order of [[near, far], [far, near]]) {
    const { img } = draw(order);
    assert.equal(where(img, packRgb(9, 9, 9)).length, 4);
    assert.equal(where(img, packRgb(200, 200, 200)).length, 0);
  }
});

test('points behind the camera, nearer than near, past far or not finite are not drawn', () => {
  const points = [[0, 0, -1], [0, 0, 0.001], [0, 0, 60], [NaN, 0, 1], [0, 0, NaN], [5, 0, 1]]
    .map((xyz) => ({ xyz, rgb: [255, 255, 255] }));
  const { img, drawn } = draw(points);
  assert.equal(drawn, 0);
  assert.equal(where(img, CLEAR).length, 100);
});

test('a point on the image edge is clipped to what is inside', () => {
  const { img, drawn } = draw([{ xyz: [-1, 0, 1], rgb: [1, 1, 1] }]);
  assert.equal(drawn, 1);
  assert.deepEqual(where(img, packRgb(1, 1, 1)), [[0, 4], [0, 5]]);
});

test('each draw starts from a cleared image', () => {
  const img = image();
  draw([{ xyz: [0, 0, 1], rgb: [255, 0, 0] }], img);
  draw([{ xyz: [0.6, 0.6, 1], rgb: [0, 0, 255] }], img);
  assert.equal(where(img, packRgb(255, 0, 0)).length, 0);
  assert.equal(where(img, packRgb(0, 0, 255)).length, 4);
});

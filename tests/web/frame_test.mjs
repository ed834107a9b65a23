// The dashboard's map-frame decoding and point colouring (web/js/frame.js,
// web/js/colours.js), in node: frames built to the layout of docs/api.md.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { FrameError, NO_SEGMENT, decodeFrame } from '../../web/js/frame.js';
import { colourPoints, segmentColour, weightColour } from '../../web/js/colours.js';

/** A frame of `points` ({xyz, rgbw, segment, pixel}) with header fields. */
function makeFrame(points, { stream = 2, flags = 0, headerSize = 64, run = 3, iteration = 12, total = points.length,
  width = 4, height = 2, targetSegment = 5, target = [0.1, -0.2, 0.9], max = 1, captured = 4000000000 } = {}) {
  const n = points.length;
  const buffer = new ArrayBuffer(headerSize + 24 * n);
  const v = new DataView(buffer);
  'AFM1'.split('').forEach((c, i) => v.setUint8(i, c.charCodeAt(0)));
  v.setUint8(4, stream);
  v.setUint8(5, flags);
  v.setUint16(6, headerSize, true);
  v.setBigInt64(8, BigInt(run), true);
  v.setBigInt64(16, BigInt(iteration), true);
  v.setUint32(24, n, true);
  v.setUint32(28, total, true);
  v.setUint32(32, width, true);
  v.setUint32(36, height, true);
  v.setInt32(40, targetSegment, true);
  const t = target || [NaN, NaN, NaN];
  t.forEach((x, i) => v.setFloat32(44 + 4 * i, x, true));
  v.setFloat32(56, max, true);
  v.setUint32(60, captured, true);
  points.forEach((p, i) => {
    p.xyz.forEach((x, c) => v.setFloat32(headerSize + 12 * i + 4 * c, x, true));
    p.rgbw.forEach((x, c) => v.setUint8(headerSize + 12 * n + 4 * i + c, x));
    v.setUint32(headerSize + 16 * n + 4 * i, p.segment, true);
    v.setUint32(headerSize + 20 * n + 4 * i, p.pixel, true);
  });
  return buffer;
}

const twoPoints = [
  { xyz: [0.5, -0.25, 1.5], rgbw: [255, 0, 0, 200], segment: 5, pixel: 6 },
  { xyz: [-1, 2, 3], rgbw: [0, 0, 255, 20], segment: NO_SEGMENT, pixel: 1 },
];

test('a frame decodes to its header fields and point arrays', () => {
  const f = decodeFrame(makeFrame(twoPoints, { flags: 1, total: 9 }));
  assert.equal(f.stream, 'relevance');
  assert.equal(f.decimated, true);
  assert.equal(f.run, 3);
  assert.equal(f.iteration, 12);
  assert.equal(f.n, 2);
  assert.equal(f.totalPoints, 9);
  assert.deepEqual([f.width, f.height, f.targetSegment], [4, 2, 5]);
  assert.equal(f.capturedMs, 4000000000);
  assert.equal(f.maxValue, 1);
  assert.deepEqual(f.target.map((x) => Math.round(x * 10) / 10), [0.1, -0.2, 0.9]);
  assert.deepEqual([...f.positions], [0.5, -0.25, 1.5, -1, 2, 3]);
  assert.deepEqual([...f.rgbw], [255, 0, 0, 200, 0, 0, 255, 20]);
  assert.deepEqual([...f.segments], [5, NO_SEGMENT]);
  assert.deepEqual([...f.pixels], [6, 1]);
});

test('a larger header is skipped by its size; no target gives null', () => {
  const f = decodeFrame(makeFrame(twoPoints, { headerSize: 80, target: null, targetSegment: -1, stream: 4 }));
  assert.equal(f.stream, 'affordances');
  assert.equal(f.target, null);
  assert.equal(f.targetSegment, -1);
  assert.deepEqual([...f.pixels], [6, 1]);
});

test('an empty frame decodes', () => {
  const f = decodeFrame(makeFrame([], { stream: 1 }));
  assert.equal(f.n, 0);
  assert.equal(f.positions.length, 0);
});

test('frames off the layout are refused naming what is wrong', () => {
  const good = makeFrame(twoPoints);
  const bad = (mutate) => { const b = good.slice(0); mutate(new DataView(b)); return b; };
  assert.throws(() => decodeFrame(new ArrayBuffer(10)), new FrameError('map frame of 10 bytes is shorter than its header'));
  assert.throws(() => decodeFrame(bad((v) => v.setUint8(0, 0x42))), { name: 'FrameError', message: 'map frame magic is "BFM1", expected "AFM1"' });
  assert.throws(() => decodeFrame(bad((v) => v.setUint8(4, 9))), { message: 'map frame stream 9 is unknown' });
  assert.throws(() => decodeFrame(bad((v) => v.setUint16(6, 62, true))), { message: 'map frame header size 62 is not a multiple of 4 ≥ 64' });
  assert.throws(() => decodeFrame(bad((v) => v.setUint32(24, 3, true))), { message: 'map frame of 3 points has 112 bytes, expected 136' });
  assert.throws(() => decodeFrame('AFM1'), { message: 'map frame is not binary' });
});

test('the ramp and the supervoxel colours are the engine\'s', () => {
  assert.deepEqual(weightColour(0), [0, 0, 255]);
  assert.deepEqual(weightColour(1), [255, 0, 0]);
  assert.deepEqual(weightColour(0.25), [0, 128, 255]);
  assert.deepEqual(weightColour(2), weightColour(1));
  assert.deepEqual(segmentColour(0), segmentColour(0));
  assert.notDeepEqual(segmentColour(1), segmentColour(2));
  for (const c of segmentColour(7)) assert.ok(c >= 0 && c <= 255);
});

test('points are coloured by layer, threshold and highlight', () => {
  const f = decodeFrame(makeFrame(twoPoints));
  const out = new Uint8Array(6);
  colourPoints(f, 'relevance', 0, null, out);
  assert.deepEqual([...out], [255, 0, 0, 0, 0, 255]);
  colourPoints(f, 'relevance', 0.5, null, out); // weight 20 < 128: grey
  assert.deepEqual([...out], [255, 0, 0, 60, 60, 60]);
  colourPoints(f, 'rgb', 0.5, null, out); // no threshold on RGB
  assert.deepEqual([...out], [255, 0, 0, 0, 0, 255]);
  colourPoints(f, 'supervoxels', 0, null, out);
  assert.deepEqual([...out], [...segmentColour(5), 25, 25, 25]);
  colourPoints(f, 'relevance', 0, 5, out);
  assert.deepEqual([...out], [255, 0, 255, 0, 0, 255]);
});

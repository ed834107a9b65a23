// The dashboard's map-frame decoding and point colouring (web/js/frame.js,
// web/js/colours.js), in node: frames built to the layout of docs/api.md.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { FrameError, NO_SEGMENT, composeMap, decodeFrame } from '../../web/js/frame.js';
import { colourPoints, segmentColour, weightColour } from '../../web/js/colours.js';

/** Writes the fields every frame starts with. */
function writeCommon(v, magic, { stream, flags = 0, headerSize, run, iteration, scene, n, captured }) {
  magic.split('').forEach((c, i) => v.setUint8(i, c.charCodeAt(0)));
  v.setUint8(4, stream);
  v.setUint8(5, flags);
  v.setUint16(6, headerSize, true);
  v.setBigInt64(8, BigInt(run), true);
  v.setBigInt64(16, BigInt(iteration), true);
  v.setBigUint64(24, BigInt(scene), true);
  v.setUint32(32, n, true);
  v.setUint32(36, captured, true);
}

/**
 * A scene frame of `points` ({xyz, rgb, segment, pixel}, in pixel order), positions quantised as
 * the server does; supervoxel ids in 16 bits unless `wide`, pixels as a bitmap when width × height > 0.
 */
function makeScene(points, { flags = 0, headerSize = 80, run = 3, iteration = 12, scene = '18446744073709551557',
  total = points.length, width = 4, height = 2, stride = 1, captured = 4000000000, wide = false } = {}) {
  const n = points.length;
  const align4 = (x) => Math.ceil(x / 4) * 4;
  const idsAt = align4(headerSize + 9 * n);
  const pixelsAt = align4(idsAt + (wide ? 4 : 2) * n);
  const image = width * height;
  const buffer = new ArrayBuffer(pixelsAt + Math.ceil(image / 8));
  const v = new DataView(buffer);
  writeCommon(v, 'AFS2', { stream: 1, flags: flags | (wide ? 0 : 2) | (image ? 4 : 0), headerSize, run, iteration, scene, n, captured });
  v.setUint32(40, total, true);
  v.setUint32(44, width, true);
  v.setUint32(48, height, true);
  v.setUint32(52, stride, true);
  const lo = [0, 1, 2].map((a) => Math.min(...points.map((p) => p.xyz[a])));
  const hi = [0, 1, 2].map((a) => Math.max(...points.map((p) => p.xyz[a])));
  const origin = lo.map((x) => Math.fround(x));
  const scale = lo.map((x, a) => Math.fround((hi[a] - x) / 65535));
  origin.forEach((x, a) => v.setFloat32(56 + 4 * a, x, true));
  scale.forEach((x, a) => v.setFloat32(68 + 4 * a, x, true));
  points.forEach((p, i) => {
    p.xyz.forEach((x, a) => v.setUint16(headerSize + 6 * i + 2 * a, scale[a] > 0 ? Math.round((x - origin[a]) / scale[a]) : 0, true));
    p.rgb.forEach((x, c) => v.setUint8(headerSize + 6 * n + 3 * i + c, x));
    if (wide) v.setUint32(idsAt + 4 * i, p.segment, true);
    else v.setUint16(idsAt + 2 * i, p.segment === NO_SEGMENT ? 0xFFFF : p.segment, true);
    if (image) v.setUint8(pixelsAt + (p.pixel >> 3), v.getUint8(pixelsAt + (p.pixel >> 3)) | (1 << (p.pixel & 7)));
  });
  return buffer;
}

/** A value frame of `supervoxels` ({rgbw, value}). */
function makeValues(supervoxels, { stream = 2, flags = 0, headerSize = 64, run = 3, iteration = 12,
  scene = '18446744073709551557', targetSegment = 5, target = [0.1, -0.2, 0.9], max = 1, sequence = 7,
  captured = 4000000001 } = {}) {
  const n = supervoxels.length;
  const buffer = new ArrayBuffer(headerSize + 8 * n);
  const v = new DataView(buffer);
  writeCommon(v, 'AFV2', { stream, flags, headerSize, run, iteration, scene, n, captured });
  v.setInt32(40, targetSegment, true);
  (target || [NaN, NaN, NaN]).forEach((x, i) => v.setFloat32(44 + 4 * i, x, true));
  v.setFloat32(56, max, true);
  v.setUint32(60, sequence, true);
  supervoxels.forEach((s, i) => {
    s.rgbw.forEach((x, c) => v.setUint8(headerSize + 4 * i + c, x));
    v.setFloat32(headerSize + 4 * n + 4 * i, s.value, true);
  });
  return buffer;
}

const threePoints = [
  { xyz: [0.5, -0.25, 1.5], rgb: [90, 60, 30], segment: 1, pixel: 1 },
  { xyz: [-1, 2, 3], rgb: [0, 0, 255], segment: NO_SEGMENT, pixel: 2 },
  { xyz: [0, 0, 2], rgb: [30, 30, 30], segment: 0, pixel: 6 },
];
const twoSupervoxels = [{ rgbw: [0, 0, 255, 20], value: 0.08 }, { rgbw: [255, 0, 0, 200], value: 0.78 }];

test('a scene frame decodes to its header fields and point arrays', () => {
  const f = decodeFrame(makeScene(threePoints, { flags: 1, total: 9, stride: 3 }));
  assert.equal(f.kind, 'scene');
  assert.equal(f.stream, 'scene');
  assert.equal(f.decimated, true);
  assert.deepEqual([f.run, f.iteration, f.n, f.totalPoints, f.stride], [3, 12, 3, 9, 3]);
  assert.equal(f.scene, '18446744073709551557'); // all 64 bits
  assert.deepEqual([f.width, f.height], [4, 2]);
  assert.equal(f.capturedMs, 4000000000);
  threePoints.forEach((p, i) => p.xyz.forEach((x, a) => assert.ok(Math.abs(f.positions[3 * i + a] - x) < 1e-4, `${i}.${a}`)));
  assert.deepEqual([...f.rgbw], [90, 60, 30, 255, 0, 0, 255, 255, 30, 30, 30, 255]);
  assert.deepEqual([...f.segments], [1, NO_SEGMENT, 0]);
  assert.deepEqual([...f.pixels], [1, 2, 6]);
});

test('32-bit supervoxel ids; an unorganised cloud has no pixels', () => {
  const f = decodeFrame(makeScene(threePoints, { wide: true, width: 0, height: 0 }));
  assert.deepEqual([...f.segments], [1, NO_SEGMENT, 0]);
  assert.deepEqual([f.width, f.height], [0, 0]);
  assert.deepEqual([...f.pixels], [0, 1, 2]);
});

test('a value frame decodes; composed on its scene it colours every point by its supervoxel', () => {
  const scene = decodeFrame(makeScene(threePoints));
  const values = decodeFrame(makeValues(twoSupervoxels));
  assert.equal(values.kind, 'values');
  assert.deepEqual([values.stream, values.n, values.sequence, values.targetSegment], ['relevance', 2, 7, 5]);
  assert.deepEqual(values.target.map((x) => Math.round(x * 10) / 10), [0.1, -0.2, 0.9]);
  assert.deepEqual([...values.values].map((x) => Math.round(x * 100) / 100), [0.08, 0.78]);
  const map = composeMap(scene, values);
  assert.equal(map.stream, 'relevance');
  assert.equal(map.capturedMs, 4000000001);
  assert.equal(map.positions, scene.positions); // shared, not copied
  // Point 0 in supervoxel 1, point 1 in none (its colour at a third, weight 0), point 2 in 0.
  assert.deepEqual([...map.rgbw], [255, 0, 0, 200, 0, 0, 85, 0, 0, 0, 255, 20]);
  const onScene = composeMap(scene, decodeFrame(makeValues([], { stream: 1, targetSegment: -1, target: null })));
  assert.equal(onScene.stream, 'scene');
  assert.equal(onScene.target, null);
  assert.deepEqual([...onScene.rgbw.slice(0, 4)], [90, 60, 30, 255]);
});

test('a live map (a view scored between actions) says so; its target may lie in no supervoxel', () => {
  const scene = decodeFrame(makeScene(threePoints));
  assert.equal(decodeFrame(makeValues(twoSupervoxels)).live, false);
  const live = decodeFrame(makeValues(twoSupervoxels, { flags: 1, targetSegment: -1 }));
  assert.equal(live.live, true);
  const map = composeMap(scene, live);
  assert.equal(map.live, true);
  assert.equal(map.targetSegment, -1);
  assert.deepEqual(map.target.map((x) => Math.round(x * 10) / 10), [0.1, -0.2, 0.9]);
});

test('a point whose supervoxel has no value is drawn as in none', () => {
  const scene = decodeFrame(makeScene([{ xyz: [0, 0, 1], rgb: [99, 99, 99], segment: 4, pixel: 0 }], { width: 1, height: 1 }));
  const map = composeMap(scene, decodeFrame(makeValues(twoSupervoxels)));
  assert.deepEqual([...map.rgbw], [33, 33, 33, 0]);
});

test('values are not drawn on another scene', () => {
  const scene = decodeFrame(makeScene(threePoints));
  assert.throws(() => composeMap(scene, decodeFrame(makeValues(twoSupervoxels, { scene: '5' }))),
    { name: 'FrameError', message: 'map of scene 5 (run 3) drawn on scene 18446744073709551557 (run 3)' });
});

test('a larger header is skipped by its size; an empty scene decodes', () => {
  const f = decodeFrame(makeValues(twoSupervoxels, { headerSize: 72, stream: 4 }));
  assert.equal(f.stream, 'affordances');
  assert.deepEqual([...f.colours.slice(4)], [255, 0, 0, 200]);
  const empty = decodeFrame(makeScene([], { total: 0 }));
  assert.equal(empty.n, 0);
  assert.equal(empty.positions.length, 0);
});

test('frames off the layout are refused naming what is wrong', () => {
  const bad = (good, mutate) => { const b = good.slice(0); mutate(new DataView(b)); return b; };
  const scene = makeScene(threePoints);
  const values = makeValues(twoSupervoxels);
  assert.throws(() => decodeFrame(new ArrayBuffer(10)), new FrameError('map frame of 10 bytes is shorter than its header'));
  assert.throws(() => decodeFrame(bad(values, (v) => v.setUint8(0, 0x42))), { name: 'FrameError', message: 'map frame magic is "BFV2", expected "AFS2" or "AFV2"' });
  assert.throws(() => decodeFrame(bad(values, (v) => v.setUint8(4, 9))), { message: 'map frame stream 9 is unknown' });
  assert.throws(() => decodeFrame(bad(values, (v) => v.setUint16(6, 62, true))), { message: 'map frame header size 62 is not a multiple of 4 ≥ 64' });
  assert.throws(() => decodeFrame(bad(scene, (v) => v.setUint16(6, 64, true))), { message: 'map frame header size 64 is not a multiple of 4 ≥ 80' });
  assert.throws(() => decodeFrame(bad(values, (v) => v.setUint32(32, 3, true))), { message: 'value frame of 3 supervoxels has 80 bytes, expected 88' });
  assert.throws(() => decodeFrame(bad(scene, (v) => v.setUint32(32, 4, true))), { message: 'scene frame of 4 points has 117 bytes, expected 125' });
  assert.throws(() => decodeFrame(bad(scene, (v) => v.setUint8(116, 0x06))), { message: 'scene frame of 3 points marks 2 pixels' });
  assert.throws(() => decodeFrame('AFV2'), { message: 'map frame is not binary' });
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
  // Point 0 in supervoxel 5 (red, weight 200), point 1 in none (blue, drawn at a third).
  const scene = decodeFrame(makeScene(threePoints.slice(0, 2).map((p, i) => ({ ...p, segment: i ? NO_SEGMENT : 5 }))));
  const none = { rgbw: [0, 0, 0, 0], value: 0 };
  const f = composeMap(scene, decodeFrame(makeValues([none, none, none, none, none, { rgbw: [255, 0, 0, 200], value: 0.8 }])));
  const out = new Uint8Array(6);
  colourPoints(f, 'relevance', 0, null, out);
  assert.deepEqual([...out], [255, 0, 0, 0, 0, 85]);
  colourPoints(f, 'relevance', 0.5, null, out); // weight 0 < 128: grey
  assert.deepEqual([...out], [255, 0, 0, 60, 60, 60]);
  colourPoints(scene, 'rgb', 0.5, null, out); // no threshold on RGB
  assert.deepEqual([...out], [90, 60, 30, 0, 0, 255]);
  colourPoints(f, 'supervoxels', 0, null, out);
  assert.deepEqual([...out], [...segmentColour(5), 25, 25, 25]);
  colourPoints(f, 'relevance', 0, 5, out);
  assert.deepEqual([...out], [255, 0, 255, 0, 0, 85]);
});

// Decoding of the binary map frames (docs/api.md, "Map frames", protocol 2),
// little-endian: a scene frame (magic AFS2: the points of one observed cloud,
// positions quantised) once per cloud, and value frames (AFV2: a colour,
// weight and value per supervoxel of that scene). composeMap joins the two
// into what the views draw: one colour and weight per point.

export const STREAMS = { 1: 'scene', 2: 'relevance', 3: 'choice', 4: 'affordances' };
/** The map protocol this page reads (the server's `hello` says its own). */
export const MAP_PROTOCOL = 2;
/** Supervoxel id of points in no supervoxel. */
export const NO_SEGMENT = 0xFFFFFFFF;

/** A frame that does not follow the documented layout. */
export class FrameError extends Error {
  constructor(message) { super(message); this.name = 'FrameError'; }
}

function common(view, buffer, minHeader) {
  const headerSize = view.getUint16(6, true);
  if (headerSize < minHeader || headerSize % 4 !== 0) {
    throw new FrameError(`map frame header size ${headerSize} is not a multiple of 4 ≥ ${minHeader}`);
  }
  const streamCode = view.getUint8(4);
  const stream = STREAMS[streamCode];
  if (!stream) throw new FrameError(`map frame stream ${streamCode} is unknown`);
  return {
    stream,
    headerSize,
    run: Number(view.getBigInt64(8, true)),
    iteration: Number(view.getBigInt64(16, true)),
    /** The scene's id, as a decimal string (64 bits). */
    scene: view.getBigUint64(24, true).toString(),
    n: view.getUint32(32, true),
    /** Low 32 bits of the server's Unix time in ms when it was captured (0: not given). */
    capturedMs: view.getUint32(36, true),
    bytes: buffer.byteLength,
  };
}

/**
 * Decodes one frame: {kind: 'scene', …} or {kind: 'values', …}. The arrays
 * are views on `buffer` (no copy), except a scene's positions (decoded once).
 * @param {ArrayBuffer} buffer
 * @throws {FrameError} on a wrong magic, stream, header size or length
 */
export function decodeFrame(buffer) {
  if (!(buffer instanceof ArrayBuffer)) throw new FrameError('map frame is not binary');
  if (buffer.byteLength < 64) throw new FrameError(`map frame of ${buffer.byteLength} bytes is shorter than its header`);
  const view = new DataView(buffer);
  const magic = String.fromCharCode(view.getUint8(0), view.getUint8(1), view.getUint8(2), view.getUint8(3));
  if (magic === 'AFS2') return decodeScene(view, buffer);
  if (magic === 'AFV2') return decodeValues(view, buffer);
  throw new FrameError(`map frame magic is "${magic}", expected "AFS2" or "AFV2"`);
}

const SEGMENTS_16 = 2, PIXEL_BITMAP = 4;
/** Value frame flag (byte 5): a view scored between actions. */
const VALUES_LIVE = 1;

function decodeScene(view, buffer) {
  if (buffer.byteLength < 80) throw new FrameError(`scene frame of ${buffer.byteLength} bytes is shorter than its header`);
  const f = common(view, buffer, 80);
  const { n, headerSize } = f;
  const flags = view.getUint8(5);
  const width = view.getUint32(44, true), height = view.getUint32(48, true);
  const narrow = (flags & SEGMENTS_16) !== 0;
  const image = (flags & PIXEL_BITMAP) !== 0 ? width * height : 0;
  const align4 = (x) => Math.ceil(x / 4) * 4;
  const idsAt = align4(headerSize + 9 * n);
  const pixelsAt = align4(idsAt + (narrow ? 2 : 4) * n);
  const expected = pixelsAt + Math.ceil(image / 8);
  if (buffer.byteLength !== expected) {
    throw new FrameError(`scene frame of ${n} points has ${buffer.byteLength} bytes, expected ${expected}`);
  }
  const origin = [0, 1, 2].map((a) => view.getFloat32(56 + 4 * a, true));
  const scale = [0, 1, 2].map((a) => view.getFloat32(68 + 4 * a, true));
  const q = new Uint16Array(buffer, headerSize, 3 * n);
  const positions = new Float32Array(3 * n);
  for (let i = 0; i < 3 * n; i += 3) {
    positions[i] = origin[0] + q[i] * scale[0];
    positions[i + 1] = origin[1] + q[i + 1] * scale[1];
    positions[i + 2] = origin[2] + q[i + 2] * scale[2];
  }
  const rgb = new Uint8Array(buffer, headerSize + 6 * n, 3 * n);
  // The scene drawn as itself: the camera's colours, full weight.
  const rgbw = new Uint8Array(4 * n);
  for (let i = 0, j = 0; i < 3 * n; i += 3, j += 4) {
    rgbw[j] = rgb[i]; rgbw[j + 1] = rgb[i + 1]; rgbw[j + 2] = rgb[i + 2]; rgbw[j + 3] = 255;
  }
  let segments;
  if (narrow) {
    const ids = new Uint16Array(buffer, idsAt, n);
    segments = new Uint32Array(n);
    for (let i = 0; i < n; i += 1) segments[i] = ids[i] === 0xFFFF ? NO_SEGMENT : ids[i];
  } else {
    segments = new Uint32Array(buffer, idsAt, n);
  }
  // The points' pixels: the set bits of the image's bitmap, in order.
  const pixels = new Uint32Array(n);
  if (image) {
    const bits = new Uint8Array(buffer, pixelsAt, Math.ceil(image / 8));
    let k = 0;
    for (let b = 0; b < bits.length && k < n; b += 1) {
      const byte = bits[b];
      if (!byte) continue;
      for (let bit = 0; bit < 8; bit += 1) if (byte & (1 << bit)) pixels[k++] = 8 * b + bit;
    }
    if (k !== n) throw new FrameError(`scene frame of ${n} points marks ${k} pixels`);
  } else {
    for (let i = 0; i < n; i += 1) pixels[i] = i;
  }
  return {
    ...f,
    kind: 'scene',
    decimated: (flags & 1) === 1,
    totalPoints: view.getUint32(40, true),
    width: image ? width : 0,
    height: image ? height : 0,
    stride: view.getUint32(52, true),
    positions,
    rgb,
    rgbw,
    segments,
    pixels,
  };
}

function decodeValues(view, buffer) {
  const f = common(view, buffer, 64);
  const { n, headerSize } = f;
  const expected = headerSize + 8 * n;
  if (buffer.byteLength !== expected) {
    throw new FrameError(`value frame of ${n} supervoxels has ${buffer.byteLength} bytes, expected ${expected}`);
  }
  const targetX = view.getFloat32(44, true);
  return {
    ...f,
    kind: 'values',
    // A view scored between actions (the live relevance map), not the scene acted on.
    live: (view.getUint8(5) & VALUES_LIVE) !== 0,
    targetSegment: view.getInt32(40, true),
    target: Number.isNaN(targetX) ? null : [targetX, view.getFloat32(48, true), view.getFloat32(52, true)],
    maxValue: view.getFloat32(56, true),
    sequence: view.getUint32(60, true),
    colours: new Uint8Array(buffer, headerSize, 4 * n),
    values: new Float32Array(buffer, headerSize + 4 * n, n),
  };
}

/**
 * The map the views draw: the scene's points coloured by the value frame's
 * supervoxels (a point in none, or in a supervoxel the frame has no value
 * for, keeps its camera colour at a third, weight 0). The positions,
 * segments and pixels are the scene's own arrays, shared by every map of it.
 * @throws {FrameError} when the values refer to another scene
 */
export function composeMap(scene, values) {
  if (scene.scene !== values.scene || scene.run !== values.run) {
    throw new FrameError(`map of scene ${values.scene} (run ${values.run}) drawn on scene ${scene.scene} (run ${scene.run})`);
  }
  const { n, rgb, segments } = scene;
  let rgbw = scene.rgbw;
  if (values.stream !== 'scene') {
    rgbw = new Uint8Array(4 * n);
    const colours = values.colours;
    const count = values.n;
    for (let i = 0, j = 0, k = 0; i < n; i += 1, j += 4, k += 3) {
      const s = segments[i];
      if (s < count) {
        const c = 4 * s;
        rgbw[j] = colours[c]; rgbw[j + 1] = colours[c + 1]; rgbw[j + 2] = colours[c + 2]; rgbw[j + 3] = colours[c + 3];
      } else {
        rgbw[j] = (rgb[k] / 3) | 0; rgbw[j + 1] = (rgb[k + 1] / 3) | 0; rgbw[j + 2] = (rgb[k + 2] / 3) | 0; rgbw[j + 3] = 0;
      }
    }
  }
  return {
    stream: values.stream,
    run: values.run,
    iteration: values.iteration,
    scene: scene.scene,
    sequence: values.sequence,
    live: values.live,
    decimated: scene.decimated,
    n,
    totalPoints: scene.totalPoints,
    width: scene.width,
    height: scene.height,
    targetSegment: values.targetSegment,
    target: values.target,
    maxValue: values.maxValue,
    capturedMs: values.capturedMs,
    positions: scene.positions,
    rgbw,
    segments,
    pixels: scene.pixels,
    values: values.values,
    bytes: values.bytes,
  };
}

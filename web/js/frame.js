// Decoding of the binary map frames (docs/api.md, "Map frames"):
// little-endian, a 64-byte header then positions, colours+weights,
// supervoxel ids and pixel indices of n points.

export const STREAMS = { 1: 'scene', 2: 'relevance', 3: 'choice', 4: 'affordances' };
/** Supervoxel id of points in no supervoxel. */
export const NO_SEGMENT = 0xFFFFFFFF;

/** A frame that does not follow the documented layout. */
export class FrameError extends Error {
  constructor(message) { super(message); this.name = 'FrameError'; }
}

/**
 * Decodes one frame. The arrays are views on `buffer` (no copy).
 * @param {ArrayBuffer} buffer
 * @throws {FrameError} on a wrong magic, stream, header size or length
 */
export function decodeFrame(buffer) {
  if (!(buffer instanceof ArrayBuffer)) throw new FrameError('map frame is not binary');
  if (buffer.byteLength < 64) throw new FrameError(`map frame of ${buffer.byteLength} bytes is shorter than its header`);
  const view = new DataView(buffer);
  const magic = String.fromCharCode(view.getUint8(0), view.getUint8(1), view.getUint8(2), view.getUint8(3));
  if (magic !== 'AFM1') throw new FrameError(`map frame magic is "${magic}", expected "AFM1"`);
  const streamCode = view.getUint8(4);
  const stream = STREAMS[streamCode];
  if (!stream) throw new FrameError(`map frame stream ${streamCode} is unknown`);
  const headerSize = view.getUint16(6, true);
  if (headerSize < 64 || headerSize % 4 !== 0) throw new FrameError(`map frame header size ${headerSize} is not a multiple of 4 ≥ 64`);
  const n = view.getUint32(24, true);
  const expected = headerSize + 24 * n;
  if (buffer.byteLength !== expected) {
    throw new FrameError(`map frame of ${n} points has ${buffer.byteLength} bytes, expected ${expected}`);
  }
  const targetX = view.getFloat32(44, true);
  return {
    stream,
    decimated: (view.getUint8(5) & 1) === 1,
    run: Number(view.getBigInt64(8, true)),
    iteration: Number(view.getBigInt64(16, true)),
    n,
    totalPoints: view.getUint32(28, true),
    width: view.getUint32(32, true),
    height: view.getUint32(36, true),
    targetSegment: view.getInt32(40, true),
    target: Number.isNaN(targetX) ? null : [targetX, view.getFloat32(48, true), view.getFloat32(52, true)],
    maxValue: view.getFloat32(56, true),
    /** Low 32 bits of the server's Unix time in ms when the map was captured (0: not given). */
    capturedMs: view.getUint32(60, true),
    positions: new Float32Array(buffer, headerSize, 3 * n),
    rgbw: new Uint8Array(buffer, headerSize + 12 * n, 4 * n),
    segments: new Uint32Array(buffer, headerSize + 16 * n, n),
    pixels: new Uint32Array(buffer, headerSize + 20 * n, n),
    bytes: buffer.byteLength,
  };
}

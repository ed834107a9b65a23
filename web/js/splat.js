// Points projected into a depth-tested image, in plain JavaScript: the core
// of PointSplatter (point_splatter.js), apart from the DOM so that node can
// test it.

// Little-endian machines (all but a few) store an RGBA pixel as 0xAABBGGRR.
const LITTLE_ENDIAN = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;

/** An opaque pixel of 8-bit `r`, `g`, `b` as a Uint32Array over RGBA bytes holds it. */
export function packRgb(r, g, b) {
  return LITTLE_ENDIAN ? ((0xff << 24) | (b << 16) | (g << 8) | r) >>> 0
    : ((r << 24) | (g << 16) | (b << 8) | 0xff) >>> 0;
}

/**
 * Draws `n` points into `image` ({width, height, pixels: Uint32Array,
 * depth: Float32Array}, row-major, row 0 at the top), after filling it with
 * `clearPixel`: point i at `positions[3i..3i+2]` with the 8-bit colour
 * `colours[3i..3i+2]`, a square of `size` pixels centred where the
 * column-major 4 × 4 matrix `m` (projection × view, as WebGL's) puts it,
 * kept where it is nearer than what the pixel holds. Points whose clip w is
 * not within (near, far) are not drawn, as WebGL clips them. Returns how
 * many points were drawn (some pixel of theirs in the image).
 */
export function splatPoints({ positions, colours, n }, m, { near, far, size, clearPixel }, image) {
  const { width: W, height: H, pixels, depth } = image;
  pixels.fill(clearPixel);
  depth.fill(Infinity);
  const s = Math.max(1, Math.round(size));
  const half = s / 2, halfW = W / 2, halfH = H / 2;
  let drawn = 0;
  for (let i = 0, j = 0; i < n; i += 1, j += 3) {
    const x = positions[j], y = positions[j + 1], z = positions[j + 2];
    // A perspective camera's clip w is the depth along its axis.
    const w = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (!(w > near && w < far)) continue;
    const sx = halfW + (m[0] * x + m[4] * y + m[8] * z + m[12]) / w * halfW;
    const sy = halfH - (m[1] * x + m[5] * y + m[9] * z + m[13]) / w * halfH;
    let x0 = Math.round(sx - half), y0 = Math.round(sy - half);
    let x1 = x0 + s, y1 = y0 + s;
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > W) x1 = W;
    if (y1 > H) y1 = H;
    if (x0 >= x1 || y0 >= y1) continue;
    drawn += 1;
    const colour = packRgb(colours[j], colours[j + 1], colours[j + 2]);
    for (let py = y0; py < y1; py += 1) {
      for (let k = py * W + x0, end = py * W + x1; k < end; k += 1) {
        if (w < depth[k]) { depth[k] = w; pixels[k] = colour; }
      }
    }
  }
  return drawn;
}

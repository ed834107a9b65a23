// The dashboard's speed in headless chromium (software rendering), as the
// page measures it itself (window.affmapState):
//
//  1. live: a push run on the simulator, the run page subscribed with
//     ≤ 100k points; the maps the server sends while the run iterates.
//  2. 10 Hz: the run paused, a 100,000-point relevance map handed to the
//     page's WebSocket message handler every 100 ms for 10 s. The map is the
//     run's real one (GET /api/runs/{id}/map/relevance); the simulator's
//     scene has fewer points, so its points are repeated (shifted 1 cm) up to
//     100,000. Frames go through the page's whole path from the message
//     event: decoding, latest-only hand-over, colouring, upload, draw.
//
// Figures: animation frames per second (the page's own frame rate), maps
// drawn per second, frames skipped (newer map arrived before drawing), and
// the time from a frame's message event to its draw call being issued
// (median, p95); for the live maps also the time from the map's capture on
// the server (the frame's capture time, low 32 bits of Unix ms, same clock)
// to its draw call, leaving out the maps that answer a subscription (they
// may be old).
//
//   node tests/web/bench.mjs --affmap BUILD/affmap --web REPO/web --out FILE.json

import fs from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { Server, loadPlaywrightOrSkip, startBrowser, tempDir } from './harness.mjs';

const { values: args } = parseArgs({
  options: {
    affmap: { type: 'string' },
    web: { type: 'string' },
    out: { type: 'string' },
    seconds: { type: 'string', default: '10' },
    points: { type: 'string', default: '100000' },
    hz: { type: 'string', default: '10' },
  },
});
if (!args.affmap || !args.web) {
  console.error('usage: node tests/web/bench.mjs --affmap PATH/affmap --web PATH/web [--out FILE.json] [--seconds 10] [--points 100000] [--hz 10]');
  process.exit(2);
}
const seconds = Number(args.seconds), points = Number(args.points), hz = Number(args.hz);
const webDir = path.resolve(args.web);
const chromium = await loadPlaywrightOrSkip(webDir, args.affmap);
const tmp = tempDir('affmap-web-bench-');
const server = new Server({ affmap: args.affmap, web: webDir, dir: tmp, log: path.join(tmp, 'server.log') });

/** A frame of exactly `n` points from a real one (points repeated, shifted 1 cm in z). */
function tile(frame, n) {
  const header = frame.readUInt16LE(6);
  const m = frame.readUInt32LE(24);
  if (m === 0) throw new Error('the run\'s map has no point');
  const out = Buffer.alloc(header + 24 * n);
  frame.copy(out, 0, 0, header);
  out.writeUInt8(0, 5);
  out.writeUInt32LE(n, 24);
  out.writeUInt32LE(n, 28);
  const src = (offset, size, i) => header + offset * m + size * (i % m);
  for (let i = 0; i < n; i += 1) {
    const lap = Math.floor(i / m);
    for (let c = 0; c < 3; c += 1) {
      out.writeFloatLE(frame.readFloatLE(src(12, 12, i) + 4 * c) + (c === 2 ? 0.01 * lap : 0), header + 12 * i + 4 * c);
    }
    frame.copy(out, header + 12 * n + 4 * i, src(12, 4, i), src(12, 4, i) + 4);
    frame.copy(out, header + 16 * n + 4 * i, src(16, 4, i), src(16, 4, i) + 4);
    frame.copy(out, header + 20 * n + 4 * i, src(20, 4, i), src(20, 4, i) + 4);
  }
  return out;
}

/** Samples the page's state every 250 ms for `s` seconds. */
async function watch(page, s) {
  const samples = [];
  const end = Date.now() + s * 1000;
  while (Date.now() < end) {
    await page.waitForTimeout(250);
    samples.push(await page.evaluate(() => window.affmapState));
  }
  return samples;
}

function summarise(samples, first) {
  const last = samples[samples.length - 1];
  const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
  const steady = samples.slice(4); // after the first second (the rates are over one second)
  return {
    fps_median: median(steady.map((s) => s.fps)),
    fps_min: Math.min(...steady.map((s) => s.fps)),
    map_draws_per_s_median: median(steady.map((s) => s.mapDrawsPerSecond)),
    frames_received: last.framesReceived - first.framesReceived,
    frames_drawn: last.framesDrawn - first.framesDrawn,
    frames_skipped: last.framesSkipped - first.framesSkipped,
    points_drawn: last.pointsDrawn,
    receive_to_draw_ms: last.drawLatencyMs,
    capture_to_draw_ms: last.captureToDrawMs,
    capture_to_receive_ms: last.captureToReceiveMs,
  };
}

const result = { chromium_flags: 'headless, --disable-gpu (SwiftShader WebGL)', points, hz, seconds };
let context = null;
try {
  await server.start();
  ({ context } = await startBrowser(chromium, tmp));
  const page = context.pages()[0];
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.addInitScript(() => {
    // The benchmark's hand into the page's WebSocket (not part of the page).
    const Native = window.WebSocket;
    window.benchSockets = [];
    window.WebSocket = class extends Native {
      constructor(...a) { super(...a); window.benchSockets.push(this); }
    };
  });
  await page.addInitScript(() => sessionStorage.setItem('affmap.maxPoints', '100000'));

  const run = await server.api('POST', '/api/runs', { preset: 'push', config: { iterations: 1000 }, name: 'bench', start: true });
  await page.goto(`${server.base}/?token=${server.token}#/runs/${run.id}`);
  await page.waitForFunction(() => window.affmapState.framesDrawn >= 1, null, { timeout: 120000 });
  // Chosen by hand, the size stays (the page would otherwise ask for fewer
  // points when maps arrive late).
  await page.selectOption('#max-points', String(Math.min(points, 200000)));

  // 1. live maps from the server.
  const liveFirst = await page.evaluate(() => window.affmapState);
  result.live = summarise(await watch(page, 2 * seconds), liveFirst);
  result.live.scene_points = liveFirst.lastFrame.totalPoints;

  // 2. the run paused, a 100k-point map every 1/hz s.
  await server.api('POST', `/api/runs/${run.id}/pause`, {});
  const deadline = Date.now() + 120000;
  while ((await server.api('GET', `/api/runs/${run.id}`)).status !== 'paused') {
    if (Date.now() > deadline) throw new Error('the run did not pause in 120 s');
    await page.waitForTimeout(200);
  }
  const frame = tile(await server.mapFrame(run.id, 'relevance', 200000), points);
  await page.reload();
  await page.waitForFunction(() => window.affmapState.connection === 'open' && window.affmapState.framesDrawn >= 1, null, { timeout: 60000 });
  await page.selectOption('#max-points', String(Math.min(points, 200000)));
  await page.evaluate(({ b64, period }) => {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const ws = window.benchSockets[window.benchSockets.length - 1];
    let iteration = 1000000;
    window.benchTimer = setInterval(() => {
      const copy = bytes.slice().buffer;
      new DataView(copy).setBigInt64(16, BigInt(iteration += 1), true);
      ws.onmessage(new MessageEvent('message', { data: copy }));
    }, period);
  }, { b64: frame.toString('base64'), period: 1000 / hz });
  await page.waitForTimeout(1000);
  const loadFirst = await page.evaluate(() => window.affmapState);
  result.load = summarise(await watch(page, seconds), loadFirst);
  // The handed-over frames keep the real map's capture time.
  delete result.load.capture_to_draw_ms;
  delete result.load.capture_to_receive_ms;
  await page.evaluate(() => clearInterval(window.benchTimer));
  await page.screenshot({ path: path.join(tmp, 'bench.png') });
  result.page_errors = errors;
} catch (e) {
  console.error(`kept ${tmp} (the server's log and database)`);
  throw e;
} finally {
  if (context) await context.close().catch(() => {});
  await server.stop();
}

const f = (x) => (x === null || x === undefined ? '—' : Number(x).toFixed(1));
console.log(`live (simulator, ≤100k points, scene of ${result.live.scene_points} points): ` +
  `${result.live.frames_received} frames received (scene and relevance streams), ${result.live.frames_drawn} relevance maps drawn, ${result.live.frames_skipped} skipped in ${2 * seconds} s; ` +
  `page ${result.live.fps_median} fps (min ${result.live.fps_min}); receive→draw median ${f(result.live.receive_to_draw_ms.median)} ms, p95 ${f(result.live.receive_to_draw_ms.p95)} ms; ` +
  `capture on the server→draw median ${f(result.live.capture_to_draw_ms.median)} ms, p95 ${f(result.live.capture_to_draw_ms.p95)} ms (${result.live.capture_to_draw_ms.count} maps), of which capture→received median ${f(result.live.capture_to_receive_ms.median)} ms`);
console.log(`${points} points at ${hz} Hz for ${seconds} s: page ${result.load.fps_median} fps (min ${result.load.fps_min}), ` +
  `${result.load.map_draws_per_s_median} maps drawn/s, ${result.load.frames_received} received, ${result.load.frames_drawn} drawn, ` +
  `${result.load.frames_skipped} skipped; ${result.load.points_drawn} points drawn; receive→draw median ${f(result.load.receive_to_draw_ms.median)} ms, p95 ${f(result.load.receive_to_draw_ms.p95)} ms`);
if (result.page_errors.length) console.log(`page errors: ${result.page_errors.join('; ')}`);
if (args.out) fs.writeFileSync(args.out, JSON.stringify(result, null, 2));
fs.rmSync(tmp, { recursive: true, force: true });

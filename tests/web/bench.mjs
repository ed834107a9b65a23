// The dashboard's speed in headless chromium (software rendering), as the
// page measures it itself (window.affmapState), for each of the 3D view's
// renderers asked for (--renderer: the page's own choice, `auto`, which is
// the canvas one in this browser; `webgl`; `canvas`; or `both`, one after
// the other on the same run):
//
//  1. live: a push run on the simulator, the run page subscribed to every
//     point (no decimation); the scenes and maps the server sends while the
//     run iterates.
//  2. 10 Hz: the run paused, frames handed to the page's WebSocket message
//     handler every 100 ms for 10 s: (a) a relevance map of one 100,000-point
//     scene, (b) a new 100,000-point scene and its map each time. The frames
//     are the run's real ones (GET /api/runs/{id}/map/scene and
//     /map/relevance); the simulator's scene has fewer points, so its points
//     are repeated (shifted 1 cm) up to 100,000. Frames go through the page's
//     whole path from the message event: decoding, composing the map on its
//     scene, latest-only hand-over, colouring, upload, draw.
//
// Figures: animation frames per second (the page's own frame rate), maps
// drawn per second, frames skipped (newer map arrived before drawing), and
// the time from a frame's message event to its draw call being issued
// (median, p95); for the live maps also the time from the map's capture on
// the server (the frame's capture time, low 32 bits of Unix ms, same clock)
// to its draw call, leaving out the maps that answer a subscription (they
// may be old), also split into maps drawn with a new scene and maps on the
// scene already drawn (an iteration sends one of each).
//
//   node tests/web/bench.mjs --affmap BUILD/affmap --web REPO/web --out FILE.json [--renderer both]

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
    renderer: { type: 'string', default: 'both' },
    pacing: { type: 'string', default: '0' },
    supervoxels: { type: 'string', default: '' },
  },
});
const RENDERERS = { auto: ['auto'], webgl: ['webgl'], canvas: ['canvas'], both: ['canvas', 'webgl'] }[args.renderer];
if (!RENDERERS) {
  console.error(`--renderer: expected auto, webgl, canvas or both, got ${args.renderer}`);
  process.exit(2);
}
if (!args.affmap || !args.web) {
  console.error('usage: node tests/web/bench.mjs --affmap PATH/affmap --web PATH/web [--out FILE.json] [--seconds 10] [--points 100000] [--hz 10] [--renderer auto|webgl|canvas|both] [--pacing X] [--supervoxels pcl|organised]');
  process.exit(2);
}
const seconds = Number(args.seconds), points = Number(args.points), hz = Number(args.hz);
const pacing = Number(args.pacing);
if (!(pacing >= 0)) {
  console.error(`--pacing: expected a number >= 0, got ${args.pacing}`);
  process.exit(2);
}
/** The server's largest point budget: no decimation. */
const MAX_POINTS = 1000000;
const webDir = path.resolve(args.web);
const chromium = await loadPlaywrightOrSkip(webDir, args.affmap);
const tmp = tempDir('affmap-web-bench-');
const server = new Server({ affmap: args.affmap, web: webDir, dir: tmp, log: path.join(tmp, 'server.log') });

/**
 * A scene frame of exactly `n` points from a real one (docs/api.md; 16-bit
 * supervoxel ids, pixels as a bitmap): its points repeated, each lap shifted
 * 1 cm in z and placed one image further down, so the camera view shows the
 * laps stacked.
 */
function tileScene(frame, n) {
  const header = frame.readUInt16LE(6);
  const flags = frame.readUInt8(5);
  if ((flags & 6) !== 6) throw new Error(`the run's scene frame has flags ${flags}, expected 16-bit ids and a pixel bitmap`);
  const m = frame.readUInt32LE(32);
  if (m === 0) throw new Error('the run\'s scene has no point');
  const width = frame.readUInt32LE(44), height = frame.readUInt32LE(48);
  const align4 = (x) => Math.ceil(x / 4) * 4;
  const idsIn = align4(header + 9 * m), pixelsIn = align4(idsIn + 2 * m);
  const pixels = [];
  for (let b = pixelsIn; b < frame.length; b += 1) {
    const byte = frame[b];
    for (let k = 0; k < 8; k += 1) if (byte & (1 << k)) pixels.push(8 * (b - pixelsIn) + k);
  }
  const origin = [0, 1, 2].map((a) => frame.readFloatLE(56 + 4 * a));
  const scale = [0, 1, 2].map((a) => frame.readFloatLE(68 + 4 * a));
  const laps = Math.ceil(n / m);
  const xyz = (i, a) => origin[a] + frame.readUInt16LE(header + 6 * (i % m) + 2 * a) * scale[a] + (a === 2 ? 0.01 * Math.floor(i / m) : 0);
  const outScale = scale.map((x, a) => (65535 * x + (a === 2 ? 0.01 * (laps - 1) : 0)) / 65535);
  const outHeight = height * laps;
  const ids = align4(header + 9 * n), pixelsAt = align4(ids + 2 * n);
  const out = Buffer.alloc(pixelsAt + Math.ceil((width * outHeight) / 8));
  frame.copy(out, 0, 0, header);
  out.writeUInt8(flags & ~1, 5);
  out.writeUInt32LE(n, 32);
  out.writeUInt32LE(n, 40);
  out.writeUInt32LE(outHeight, 48);
  out.writeUInt32LE(1, 52);
  outScale.forEach((x, a) => out.writeFloatLE(x, 68 + 4 * a));
  for (let i = 0; i < n; i += 1) {
    const j = i % m;
    for (let a = 0; a < 3; a += 1) {
      const q = outScale[a] > 0 ? Math.round((xyz(i, a) - origin[a]) / outScale[a]) : 0;
      out.writeUInt16LE(Math.min(65535, Math.max(0, q)), header + 6 * i + 2 * a);
    }
    frame.copy(out, header + 6 * n + 3 * i, header + 6 * m + 3 * j, header + 6 * m + 3 * j + 3);
    frame.copy(out, ids + 2 * i, idsIn + 2 * j, idsIn + 2 * j + 2);
    const p = pixels[j] + Math.floor(i / m) * width * height;
    out[pixelsAt + (p >> 3)] |= 1 << (p & 7);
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
    scenes_received: last.scenesReceived - first.scenesReceived,
    points_drawn: last.pointsDrawn,
    renderer: last.renderer,
    receive_to_draw_ms: last.drawLatencyMs,
    capture_to_draw_ms: last.captureToDrawMs,
    capture_to_draw_new_scene_ms: last.captureToDrawNewSceneMs,
    capture_to_draw_same_scene_ms: last.captureToDrawSameSceneMs,
    capture_to_receive_ms: last.captureToReceiveMs,
  };
}

const result = { chromium_flags: 'headless, --disable-gpu (SwiftShader WebGL)', points, hz, seconds, pacing,
  supervoxels: args.supervoxels || 'the preset\'s', renderers: {} };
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
  await page.addInitScript((all) => sessionStorage.setItem('affmap.maxPoints', String(all)), MAX_POINTS);

  // With --pacing the simulator moves in (a multiple of) real time and its
  // camera streams the motions: the live map scores them between actions.
  const config = { iterations: 1000 };
  if (pacing > 0) config.robot = { sim: { options: { pacing } } };
  if (args.supervoxels) config.perception = { supervoxels: { method: args.supervoxels } };
  const run = await server.api('POST', '/api/runs', { preset: 'push', config, name: 'bench', start: true });
  /** Opens the run's page with `renderer` and every point chosen. */
  const open = async (renderer) => {
    const query = renderer === 'auto' ? '' : `&renderer=${renderer}`;
    await page.goto(`${server.base}/?token=${server.token}${query}#/runs/${run.id}`);
    await page.waitForFunction(() => window.affmapState.connection === 'open' && window.affmapState.framesDrawn >= 1,
      null, { timeout: 120000 });
    // Chosen by hand, the size stays (the page would otherwise ask for fewer
    // points when maps arrive late).
    await page.selectOption('#max-points', String(MAX_POINTS));
    await page.waitForTimeout(1000);
  };

  // 1. live maps from the server, every point (no decimation).
  for (const renderer of RENDERERS) {
    await open(renderer);
    const liveFirst = await page.evaluate(() => window.affmapState);
    const live = summarise(await watch(page, 2 * seconds), liveFirst);
    live.scene_points = liveFirst.lastFrame.totalPoints;
    result.renderers[renderer] = { live };
  }

  // 2. the run paused, a 100k-point map every 1/hz s.
  await server.api('POST', `/api/runs/${run.id}/pause`, {});
  const deadline = Date.now() + 120000;
  while ((await server.api('GET', `/api/runs/${run.id}`)).status !== 'paused') {
    if (Date.now() > deadline) throw new Error('the run did not pause in 120 s');
    await page.waitForTimeout(200);
  }
  const scene = tileScene(await server.mapFrame(run.id, 'scene', MAX_POINTS), points);
  const values = await server.mapFrame(run.id, 'relevance', MAX_POINTS);
  for (const renderer of RENDERERS) {
    await open(renderer);
    // 2a. the same scene, its values anew every 1/hz s (what a live map between
    //     actions sends while nothing moves); 2b. a new scene and its values
    //     every 1/hz s (a new cloud each time).
    for (const [key, newScenes] of [['load', false], ['load_scenes', true]]) {
      await page.evaluate(({ sceneB64, valuesB64, period, newScenes }) => {
        const decode = (b64) => Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        const sceneBytes = decode(sceneB64), valueBytes = decode(valuesB64);
        const ws = window.benchSockets[window.benchSockets.length - 1];
        let iteration = 1000000;
        const hand = (bytes, scene) => {
          const copy = bytes.slice().buffer;
          const v = new DataView(copy);
          v.setBigInt64(16, BigInt(iteration), true);
          v.setBigUint64(24, BigInt(scene), true);
          ws.onmessage(new MessageEvent('message', { data: copy }));
        };
        hand(sceneBytes, iteration);
        const first = iteration;
        window.benchTimer = setInterval(() => {
          iteration += 1;
          if (newScenes) hand(sceneBytes, iteration);
          hand(valueBytes, newScenes ? iteration : first);
        }, period);
      }, { sceneB64: scene.toString('base64'), valuesB64: values.toString('base64'), period: 1000 / hz, newScenes });
      await page.waitForTimeout(1000);
      const loadFirst = await page.evaluate(() => window.affmapState);
      const r = summarise(await watch(page, seconds), loadFirst);
      // The handed-over frames keep the real map's capture time.
      delete r.capture_to_draw_ms;
      delete r.capture_to_draw_new_scene_ms;
      delete r.capture_to_draw_same_scene_ms;
      delete r.capture_to_receive_ms;
      result.renderers[renderer][key] = r;
      await page.evaluate(() => clearInterval(window.benchTimer));
    }
    await page.screenshot({ path: path.join(tmp, `bench-${renderer}.png`) });
  }
  result.scene_frame_bytes = scene.length;
  result.value_frame_bytes = values.length;
  result.page_errors = errors;
} catch (e) {
  console.error(`kept ${tmp} (the server's log and database)`);
  throw e;
} finally {
  if (context) await context.close().catch(() => {});
  await server.stop();
}

const f = (x) => (x === null || x === undefined ? '—' : Number(x).toFixed(1));
for (const [asked, { live, ...loads }] of Object.entries(result.renderers)) {
  console.log(`renderer ${asked === 'auto' ? `the page's choice (${live.renderer})` : live.renderer}:`);
  console.log(`live (simulator, every point: scenes of ${live.scene_points} points): ` +
    `${live.frames_received} frames received (${live.scenes_received} scenes, the rest values), ${live.frames_drawn} relevance maps drawn, ${live.frames_skipped} skipped in ${2 * seconds} s; ` +
    `page ${live.fps_median} fps (min ${live.fps_min}); receive→draw median ${f(live.receive_to_draw_ms.median)} ms, p95 ${f(live.receive_to_draw_ms.p95)} ms; ` +
    `capture on the server→draw median ${f(live.capture_to_draw_ms.median)} ms, p95 ${f(live.capture_to_draw_ms.p95)} ms (target ≤ 150; ${live.capture_to_draw_ms.count} maps), of which capture→received median ${f(live.capture_to_receive_ms.median)} ms`);
  const per = (n) => (n / (2 * seconds)).toFixed(1);
  console.log(`  per second: ${per(live.frames_received)} frames received, ${per(live.scenes_received)} of them scenes (new clouds), ` +
    `${per(live.frames_drawn)} maps drawn${pacing > 0 ? ` (pacing ${pacing}, ${result.supervoxels} supervoxels: the live map between actions)` : ''}`);
  const a = live.capture_to_draw_new_scene_ms, b = live.capture_to_draw_same_scene_ms;
  console.log(`  capture→draw of maps with a new scene median ${f(a.median)} ms, p95 ${f(a.p95)} ms (${a.count}); ` +
    `of maps on the scene already drawn median ${f(b.median)} ms, p95 ${f(b.p95)} ms (${b.count})`);
  for (const [key, what] of [['load', 'the same scene, new values'], ['load_scenes', 'a new scene and its values']]) {
    const r = loads[key];
    console.log(`${points} points, ${what} at ${hz} Hz for ${seconds} s: page ${r.fps_median} fps (min ${r.fps_min}), ` +
      `${r.map_draws_per_s_median} maps drawn/s, ${r.frames_received} frames received, ${r.frames_drawn} drawn, ` +
      `${r.frames_skipped} skipped; ${r.points_drawn} points drawn; receive→draw median ${f(r.receive_to_draw_ms.median)} ms, p95 ${f(r.receive_to_draw_ms.p95)} ms`);
  }
}
console.log(`frames of that scene: ${(result.scene_frame_bytes / 1e6).toFixed(2)} MB the scene (${points} points), ${(result.value_frame_bytes / 1e3).toFixed(1)} kB a map`);
if (result.page_errors.length) console.log(`page errors: ${result.page_errors.join('; ')}`);
if (args.out) fs.writeFileSync(args.out, JSON.stringify(result, null, 2));
fs.rmSync(tmp, { recursive: true, force: true });

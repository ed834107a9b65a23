// What the page has really done, for people and tests to read:
// window.affmapState returns a frozen copy on every read. Only the page's
// own modules write `status` (through the functions below).

const status = {
  route: '',
  runId: null,
  connection: 'connecting',
  reconnects: 0,
  session: null,
  lastError: null,
  errors: 0,
  framesReceived: 0,
  framesDrawn: 0,
  framesSkipped: 0,
  framesInvalid: 0,
  scenesReceived: 0,
  lastFrame: null,
  pointsDrawn: 0,
  layer: null,
  webgl: null,
  renderer: null,  // what draws the 3D view: 'webgl' or 'canvas' (PointSplatter)
  cameraPixelsDrawn: 0,
  qualityPoints: 0,
  countsPoints: 0,
  comparedRuns: 0,
  comparePoints: 0,
  samplesShown: 0,
  eventsShown: 0,
  runsShown: 0,
  awaitingLabel: null,
  fps: 0,
  mapDrawsPerSecond: 0,
  drawLatencyMs: { last: null, median: null, p95: null, count: 0 },
  captureToDrawMs: { last: null, median: null, p95: null, count: 0 },
  // The same, split: maps drawn with a scene new to the view (its positions
  // uploaded), and maps on the scene already drawn (their values only).
  captureToDrawNewSceneMs: { last: null, median: null, p95: null, count: 0 },
  captureToDrawSameSceneMs: { last: null, median: null, p95: null, count: 0 },
  captureToReceiveMs: { last: null, median: null, p95: null, count: 0 },
  mapBacklogMs: null,
  maxPointsReduced: 0,
};

/** Mutable record of the page's status (modules update its fields). */
export const pageStatus = status;

/** The last 500 values of a latency, with their median and 95th percentile. */
function stats(list, ms) {
  list.push(ms);
  if (list.length > 500) list.shift();
  const sorted = [...list].sort((a, b) => a - b);
  return {
    last: ms,
    median: sorted[Math.floor(sorted.length / 2)],
    p95: sorted[Math.min(sorted.length - 1, Math.floor(sorted.length * 0.95))],
    count: list.length,
  };
}

const latencies = [];
const deliveries = [];
const newSceneDeliveries = [];
const sameSceneDeliveries = [];

/** Records the time from a map frame's arrival to its draw call being issued. */
export function recordDrawLatency(ms) { status.drawLatencyMs = stats(latencies, ms); }

/**
 * Records the time from a map's capture on the server (the frame's
 * capturedMs, low 32 bits of Unix ms) to its draw call, on this machine's
 * clock: meaningful when the server runs on the same clock.
 */
export function recordCaptureToDraw(capturedMs, newScene) {
  const ms = sinceCapture(capturedMs);
  if (ms === null) return;
  status.captureToDrawMs = stats(deliveries, ms);
  if (newScene) status.captureToDrawNewSceneMs = stats(newSceneDeliveries, ms);
  else status.captureToDrawSameSceneMs = stats(sameSceneDeliveries, ms);
}

const arrivals = [];
/** Records the time from a map's capture on the server to its arrival in the page. */
export function recordCaptureToReceive(capturedMs) {
  const ms = sinceCapture(capturedMs);
  if (ms !== null) status.captureToReceiveMs = stats(arrivals, ms);
}

function sinceCapture(capturedMs) {
  if (!capturedMs) return null;
  const ms = (Date.now() % 2 ** 32 - capturedMs + 2 ** 32) % 2 ** 32;
  return ms < 10 * 60 * 1000 ? ms : null;
}

/** Records an error the page showed (its message becomes `lastError`). */
export function recordError(message) {
  status.lastError = String(message);
  status.errors += 1;
}

// The page's own frame rate: animation frames per second, and map draws per
// second, each over the last second.
const ticks = [];
const draws = [];
/** Counts one map draw (the 3D view calls it after rendering a new map). */
export function countMapDraw(now) { draws.push(now); }
function measure(now) {
  ticks.push(now);
  while (ticks.length && now - ticks[0] > 1000) ticks.shift();
  while (draws.length && now - draws[0] > 1000) draws.shift();
  status.fps = ticks.length;
  status.mapDrawsPerSecond = draws.length;
  requestAnimationFrame(measure);
}
requestAnimationFrame(measure);

Object.defineProperty(window, 'affmapState', {
  get() { return Object.freeze(structuredClone(status)); },
  configurable: false,
});

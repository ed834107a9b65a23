// The browser half of scripts/screenshots: creates and starts a push run on
// the server at --base, waits for --iterations, and saves dashboard.png and
// affordances.png in --out.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

const { values: args } = parseArgs({
  options: {
    base: { type: 'string' }, token: { type: 'string' }, iterations: { type: 'string', default: '40' },
    profile: { type: 'string' }, out: { type: 'string' },
  },
});
const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const { chromium } = await import(path.join(root, 'web', 'node_modules', 'playwright-core', 'index.mjs'));
const wantIteration = Number(args.iterations);
const WAIT = 600000; // ms

async function api(method, p, body) {
  const res = await fetch(args.base + p, {
    method,
    headers: { Authorization: `Bearer ${args.token}`, ...(body ? { 'Content-Type': 'application/json' } : {}) },
    body: body ? JSON.stringify(body) : undefined,
  });
  const json = await res.json();
  if (!res.ok) throw new Error(`${method} ${p}: ${res.status} ${JSON.stringify(json)}`);
  return json;
}

const run = await api('POST', '/api/runs', {
  preset: 'push', name: 'push, kitchen', config: { iterations: wantIteration + 20, seed: 1 }, start: true,
});
console.log(`screenshots: run ${run.id} started; waiting for iteration ${wantIteration}`);
const t0 = Date.now();
for (;;) {
  const s = await api('GET', `/api/runs/${run.id}`);
  if (s.iteration >= wantIteration) break;
  if (!s.live) throw new Error(`run ${run.id} is ${s.status} (${s.status_reason}) at iteration ${s.iteration}`);
  if (Date.now() - t0 > WAIT) throw new Error(`run ${run.id} is at iteration ${s.iteration} after ${WAIT / 1000} s`);
  await new Promise((r) => setTimeout(r, 1000));
}
// Hold the maps still while they are photographed.
await api('POST', `/api/runs/${run.id}/pause`);
for (;;) {
  const s = await api('GET', `/api/runs/${run.id}`);
  if (s.status === 'paused') { console.log(`screenshots: paused at iteration ${s.iteration}`); break; }
  await new Promise((r) => setTimeout(r, 500));
}

const context = await chromium.launchPersistentContext(fs.mkdtempSync(path.join(args.profile, 'chromium-')), {
  executablePath: '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1400, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--no-first-run'],
});
try {
  const page = context.pages()[0] || await context.newPage();
  page.setDefaultTimeout(120000);
  const until = (fn, arg) => page.waitForFunction(fn, arg, { timeout: 120000, polling: 100 });
  // The run page (#/runs/ID) is how the dashboard selects a run.
  await page.goto(`${args.base}/?token=${args.token}#/runs/${run.id}`);
  await until(() => window.affmapState && window.affmapState.connection === 'open');
  await page.selectOption('#layer', 'relevance');
  await until(() => window.affmapState.lastFrame && window.affmapState.lastFrame.stream === 'relevance'
    && window.affmapState.pointsDrawn > 0 && window.affmapState.qualityPoints >= 2);
  await page.waitForTimeout(1500); // plots and the camera view settle
  fs.mkdirSync(args.out, { recursive: true });
  await page.screenshot({ path: path.join(args.out, 'dashboard.png') });

  await page.selectOption('#layer', 'affordances');
  await until(() => window.affmapState.lastFrame && window.affmapState.lastFrame.stream === 'affordances'
    && window.affmapState.pointsDrawn > 0);
  await page.waitForFunction(() => /affordances/.test(document.querySelector('#legend').textContent));
  await page.waitForTimeout(1500);
  // The map panel with the camera view and the legend below it.
  const boxes = [await page.locator('section[aria-label="Map"]').boundingBox(),
    await page.locator('.camera-row').boundingBox()];
  const x = Math.min(...boxes.map((b) => b.x));
  const y = Math.min(...boxes.map((b) => b.y));
  const clip = { x, y, width: Math.max(...boxes.map((b) => b.x + b.width)) - x,
    height: Math.max(...boxes.map((b) => b.y + b.height)) - y };
  await page.screenshot({ path: path.join(args.out, 'affordances.png'), clip, fullPage: true });
} finally {
  await context.close();
}

// End-to-end tests of the dashboard (web/) in Debian's chromium driven by
// playwright-core, against a real `affmap serve` on the simulator.
//
//   node tests/web/e2e.mjs --affmap BUILD/affmap --web REPO/web --out DIR
//
// Screenshots go to DIR. Exits 77 (skipped) with the reason when chromium or
// web/node_modules are missing.

import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, afterEach, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { parseArgs } from 'node:util';
import { Server, loadPlaywrightOrSkip, startBrowser, tempDir } from './harness.mjs';

const { values: args } = parseArgs({
  options: {
    affmap: { type: 'string' },
    web: { type: 'string' },
    out: { type: 'string', default: process.env.AFFMAP_WEB_ARTIFACTS || path.join(os.tmpdir(), 'affmap-web-artifacts') },
  },
});
if (!args.affmap || !args.web) {
  console.error('usage: node tests/web/e2e.mjs --affmap PATH/affmap --web PATH/web [--out DIR]');
  process.exit(2);
}
const webDir = path.resolve(args.web);
const chromium = await loadPlaywrightOrSkip(webDir, args.affmap);
fs.mkdirSync(args.out, { recursive: true });

const WAIT = 120000; // ms, the bound of any one wait on the simulator
const tmp = tempDir('affmap-web-'); // the database and chromium's profile, kept when a test fails
const server = new Server({ affmap: args.affmap, web: webDir, dir: tmp, log: path.join(args.out, 'server.log') });
let base = null;
let browser = null;
let page = null;
const problems = []; // console errors and page errors not expected by a test
let expectedStatuses = new Set();
// Once the reconnection test has stopped the server, refused connections are
// expected (chromium reports them late, so they are not counted from then on).
let refusalsExpected = false;
let failed = false;
let pushRunId = null;  // the push run of the live-run test, stopped at its end
const api = (...a) => server.api(...a);

async function openBrowser() {
  ({ context: browser, page } = await startBrowser(chromium, tmp));
  page.setDefaultTimeout(WAIT);
  page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
  page.on('console', (msg) => {
    if (msg.type() !== 'error') return;
    const m = msg.text().match(/status of (\d{3})/);
    if (m && expectedStatuses.has(Number(m[1]))) return;
    if (refusalsExpected && /ERR_CONNECTION_REFUSED/.test(msg.text())) return;
    problems.push(`console error: ${msg.text()} (${msg.location().url})`);
  });
}

const state = () => page.evaluate(() => window.affmapState);
const until = (fn, arg) => page.waitForFunction(fn, arg, { timeout: WAIT, polling: 100 });
const shot = (name) => page.screenshot({ path: path.join(args.out, `${name}.png`) });

/** Opens the page with the token, waits for the WebSocket's hello. */
async function openWithToken(hash = '') {
  await page.goto(`${base}/?token=${server.token}${hash}`);
  await until(() => window.affmapState && window.affmapState.connection === 'open');
}

/**
 * The 3D view as a screenshot of its canvas (what the page really shows):
 * `share`, the share of its pixels that differ from the clear colour, and
 * `cells`, a grid of 8 × 8-pixel cells, each lit when a quarter of its
 * pixels do.
 */
async function litPixels() {
  const png = await page.locator('#view3d canvas').screenshot();
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const probe = document.createElement('canvas');
    probe.width = img.width;
    probe.height = img.height;
    const ctx = probe.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, probe.width, probe.height).data;
    const cw = Math.floor(img.width / 8), ch = Math.floor(img.height / 8);
    const cells = new Array(cw * ch).fill(0);
    let lit = 0;
    for (let y = 0; y < img.height; y += 1) {
      for (let x = 0; x < img.width; x += 1) {
        const i = 4 * (y * img.width + x);
        if (Math.abs(d[i] - 0x11) + Math.abs(d[i + 1] - 0x14) + Math.abs(d[i + 2] - 0x18) <= 24) continue;
        lit += 1;
        if (x < cw * 8 && y < ch * 8) cells[Math.floor(y / 8) * cw + Math.floor(x / 8)] += 1;
      }
    }
    return { cells: cells.map((c) => c >= 16), share: lit / (img.width * img.height) };
  }, png.toString('base64'));
}

/** Creates a push run from the page's form; resolves with its id. */
async function createPushRun({ name, iterations, detector = null }) {
  await page.goto(`${base}/#/runs`);
  await page.click('#new-run-button');
  await page.waitForSelector('#create-run');
  await page.selectOption('#new-preset', 'push');
  await page.fill('#new-name', name);
  await page.fill('#new-tags', 'e2e');
  await page.fill('#f-config-iterations', String(iterations));
  if (detector) await page.fill('#f-config-affordance-detector', detector);
  await page.click('#create-run');
  await until(() => /^#\/runs\/\d+$/.test(location.hash));
  return Number(await page.evaluate(() => location.hash.split('/').pop()));
}

/**
 * Presses Tab from the start of the page's content (main, focusable by
 * script) until `selector` has the focus (at most `max` times). Starting
 * there, not from wherever the focus was, keeps the count independent of
 * how many sample rows (each with its buttons) a run has shown by then.
 */
async function tabTo(selector, max = 40) {
  await page.focus('#page');
  for (let i = 0; i < max; i += 1) {
    await page.keyboard.press('Tab');
    if (await page.evaluate((s) => Boolean(document.activeElement && document.activeElement.matches(s)), selector)) return;
  }
  throw new Error(`${selector} is not reached with Tab in ${max} presses`);
}

const statusIs = (s) => until((want) => document.querySelector('.run-head .status')?.dataset.status === want, s);

before(async () => {
  base = await server.start();
  await openBrowser();
});

// t.passed is undefined before Node 20.12: then the folder is removed.
afterEach((t) => { if (t.passed === false) failed = true; });

after(async () => {
  if (browser) await browser.close().catch(() => {});
  await server.stop();
  if (failed) console.error(`kept ${tmp} (the database; the server's log is ${path.join(args.out, 'server.log')})`);
  else fs.rmSync(tmp, { recursive: true, force: true });
});

// --- tests -------------------------------------------------------------------

test('a missing or wrong token is refused with a clear message', async () => {
  expectedStatuses = new Set([401]);
  await page.goto(`${base}/`);
  await page.waitForSelector('#auth:not([hidden])');
  assert.match(await page.textContent('#auth'), /token is missing or wrong/);
  assert.equal((await state()).connection, 'unauthorized');
  await page.goto(`${base}/?token=not-the-token`);
  await page.waitForSelector('#auth:not([hidden])');
  assert.match(await page.textContent('#auth'), /401/);
  assert.equal((await state()).connection, 'unauthorized');
  await shot('01-bad-token');
  expectedStatuses = new Set();
});

test('a push run from the preset: maps, plots, pause, relabel, resume, stop', { timeout: 10 * WAIT }, async () => {
  await openWithToken();
  await page.click('#new-run-button');
  await page.waitForSelector('#create-run');
  await page.selectOption('#new-preset', 'push');
  // A config error comes back from the server next to its field.
  expectedStatuses = new Set([400]);
  await page.fill('#f-config-classifier-alpha', '2');
  await page.click('#create-run');
  await page.waitForFunction(() => /alpha/.test(document.querySelector('.create-run .form-message').textContent));
  assert.match(await page.textContent('.create-run .form-message'), /^config[.\w]*: .*alpha.*\(0, 1\), got 2/);
  // The message names the key: its input is marked and has the focus.
  assert.equal(await page.getAttribute('#f-config-classifier-alpha', 'aria-invalid'), 'true');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'f-config-classifier-alpha');
  await shot('02-form-error');
  expectedStatuses = new Set();

  // Long enough to be still live when it is paused (it is stopped below).
  const id = await createPushRun({ name: 'e2e push', iterations: 300 });
  pushRunId = id;
  assert.equal((await state()).runId, id);
  // The 3D view receives maps and draws their points.
  await until(() => window.affmapState.framesDrawn >= 1 && window.affmapState.pointsDrawn > 0);
  const first = await state();
  assert.equal(first.lastFrame.run, id);
  // This browser's WebGL is SwiftShader (--disable-gpu): the page draws without it.
  assert.equal(first.renderer, 'canvas');
  assert.ok((await litPixels()).share > 0.02, 'the 3D view is blank');
  assert.ok(first.cameraPixelsDrawn > 0, 'the camera view drew nothing');
  // More maps come, and the accuracy plot gains points.
  await until((n) => window.affmapState.framesDrawn > n && window.affmapState.qualityPoints >= 2, first.framesDrawn);
  const later = await state();
  assert.ok(later.pointsDrawn > 0);
  assert.ok(later.lastFrame.iteration >= first.lastFrame.iteration);
  // Every point, the scene once per observed cloud: fewer scenes than maps.
  assert.equal(later.lastFrame.decimated, false);
  assert.equal(later.pointsDrawn, later.lastFrame.totalPoints);
  assert.ok(later.scenesReceived >= 1 && later.scenesReceived < later.framesReceived - later.scenesReceived,
    `${later.scenesReceived} scenes of ${later.framesReceived} frames`);
  assert.equal(later.framesInvalid, 0);
  await shot('03-run-live');

  // Layers: supervoxels and the affordances map, with their legends.
  await page.selectOption('#layer', 'supervoxels');
  await until(() => window.affmapState.layer === 'supervoxels');
  await page.waitForFunction(() => /supervoxel/.test(document.querySelector('#legend').textContent));
  await page.selectOption('#layer', 'affordances');
  await until(() => window.affmapState.lastFrame && window.affmapState.lastFrame.stream === 'affordances');
  assert.match(await page.textContent('#legend'), /push/);
  const detail = await api('GET', `/api/runs/${id}`);
  assert.ok(detail.affordances.length >= 1);
  for (const a of detail.affordances) assert.match(await page.textContent('#legend'), new RegExp(a.name));
  await shot('04-affordances');
  await page.selectOption('#layer', 'choice');
  await until(() => window.affmapState.lastFrame.stream === 'choice');
  await page.waitForFunction(() => /choice probability/.test(document.querySelector('#legend').textContent));
  // The threshold from the keyboard: weights under it turn grey.
  await page.focus('#threshold');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.textContent('.threshold output'), '0.10');
  await page.selectOption('#layer', 'relevance');
  await until(() => window.affmapState.lastFrame.stream === 'relevance');

  // Pause from the keyboard (the live updates of the run's head keep the
  // focus); it takes effect at the end of the current iteration.
  await tabTo('.run-head button[data-cmd="pause"]');
  await page.keyboard.press('Enter');
  await statusIs('paused');
  const paused = await api('GET', `/api/runs/${id}`);
  assert.equal(paused.status, 'paused');

  // Relabel a sample with one click and a confirmation.
  await until(() => window.affmapState.samplesShown >= 1);
  const row = page.locator('#samples-table tbody tr').first();
  const iteration = Number(await row.getAttribute('data-iteration'));
  const before = await row.getAttribute('data-label');
  await row.click();
  await page.waitForSelector(`#samples-table tr[data-iteration="${iteration}"].selected`);
  assert.match(await page.textContent('#view-info'), new RegExp(`^Sample of iteration ${iteration} `));
  await row.locator('button.relabel').click();
  await page.waitForSelector('#relabel-dialog[open]');
  await page.fill('#relabel-reason', 'e2e correction');
  await shot('05-relabel-confirm');
  await page.click('#relabel-confirm');
  await page.waitForSelector(`#samples-table tr[data-iteration="${iteration}"].corrected`);
  const corrected = (await api('GET', `/api/runs/${id}/samples?from=${iteration}&limit=1`)).samples[0];
  assert.equal(corrected.iteration, iteration);
  assert.equal(corrected.corrected, true);
  assert.notEqual(corrected.label, before);
  assert.equal(await page.getAttribute(`#samples-table tr[data-iteration="${iteration}"]`, 'data-label'), corrected.label);
  await page.waitForSelector('#event-log li[data-kind="relabel"]');
  assert.match(await page.textContent('#event-log li[data-kind="relabel"]'), new RegExp(`iteration ${iteration}: ${before.replace('_', ' ')} → ${corrected.label.replace('_', ' ')}`));

  // Resume, see one more iteration, then stop.
  await page.click('.run-head button[data-cmd="resume"]');
  await statusIs('running');
  const resumedAt = paused.iteration;
  await until((n) => Number(document.querySelector('#run-iteration').textContent.match(/iteration (\d+)/)[1]) > n, resumedAt);
  await page.click('.run-head button[data-cmd="stop"]');
  await statusIs('stopped');
  const stopped = await api('GET', `/api/runs/${id}`);
  assert.equal(stopped.status, 'stopped');
  assert.ok(stopped.iteration > resumedAt);
  // The event log shows the operator's commands.
  await until(() => document.querySelectorAll('#event-log li').length >= 3);
  await shot('06-run-stopped');

  // Tags and notes.
  await page.fill('#run-tags', 'e2e, rep1');
  await page.fill('#run-notes', 'checked from the browser');
  await page.click('#save-details');
  await page.waitForFunction(() => document.querySelector('.details-panel .form-message').textContent === 'saved');
  const patched = await api('GET', `/api/runs/${id}`);
  assert.deepEqual(patched.tags, ['e2e', 'rep1']);
  assert.equal(patched.notes, 'checked from the browser');
});

test('the canvas renderer draws a stored map as WebGL does', { timeout: 4 * WAIT }, async () => {
  assert.ok(pushRunId, 'the push run test made no run');
  const seen = {};
  for (const renderer of ['webgl', 'canvas']) {
    // The cookie holds the token: the address keeps the renderer's choice.
    await page.goto(`${base}/?renderer=${renderer}#/runs/${pushRunId}`);
    await until((r) => window.affmapState.renderer === r && window.affmapState.framesDrawn >= 1
      && window.affmapState.pointsDrawn > 0, renderer);
    await page.waitForTimeout(500);  // the stored maps of the run: drawn, and nothing after
    const s = await state();
    seen[renderer] = { ...(await litPixels()), frame: s.lastFrame, points: s.pointsDrawn };
    await shot(`09-renderer-${renderer}`);
  }
  const { webgl, canvas } = seen;
  assert.deepEqual([canvas.frame.iteration, canvas.frame.stream], [webgl.frame.iteration, webgl.frame.stream]);
  assert.equal(canvas.points, webgl.points);
  assert.ok(webgl.share > 0.02, `the WebGL view is blank (${webgl.share})`);
  assert.ok(Math.abs(canvas.share - webgl.share) < 0.15 * webgl.share,
    `lit pixels: canvas ${canvas.share.toFixed(4)}, WebGL ${webgl.share.toFixed(4)}`);
  let agree = 0;
  for (let i = 0; i < webgl.cells.length; i += 1) if (webgl.cells[i] === canvas.cells[i]) agree += 1;
  assert.ok(agree / webgl.cells.length > 0.95, `${agree} of ${webgl.cells.length} cells alike`);
});

test('an operator-labelled run is answered from the page', { timeout: 10 * WAIT }, async () => {
  await openWithToken();
  const id = await createPushRun({ name: 'e2e operator', iterations: 2, detector: 'operator' });
  // First answer with the keyboard shortcut, the second with the button.
  await page.waitForSelector('#label-prompt:not([hidden])');
  const waiting = await api('GET', `/api/runs/${id}`);
  assert.equal(waiting.status, 'awaiting_label');
  assert.match(await page.textContent('#label-prompt h2'), new RegExp(`^Iteration ${waiting.awaiting.iteration} awaits`));
  await shot('07-operator-prompt');
  await page.keyboard.press('e');
  await until(() => window.affmapState.samplesShown >= 1);
  await page.waitForSelector('#label-prompt:not([hidden])');
  await page.click('#label-no-effect');
  await until(() => window.affmapState.samplesShown >= 2);
  const { samples } = await api('GET', `/api/runs/${id}/samples`);
  assert.deepEqual(samples.map((s) => [s.iteration, s.label, s.source]),
    [[1, 'effect', 'operator'], [2, 'no_effect', 'operator']]);
  await statusIs('finished');
  await shot('08-operator-done');
});

test('the runs page lists, filters and sorts; compare overlays the curves', async () => {
  await openWithToken('#/runs');
  await until(() => window.affmapState.runsShown >= 2);
  await page.fill('#runs-filter', 'operator');
  await until(() => window.affmapState.runsShown === 1);
  await page.fill('#runs-filter', '');
  await page.selectOption('#runs-status', 'stopped');
  await until(() => window.affmapState.runsShown === 1);
  await page.selectOption('#runs-status', '');
  await page.click('button.sort[data-sort="name"]');
  const names = await page.$$eval('#runs-table tbody tr a.run-link', (as) => as.map((a) => a.textContent));
  assert.deepEqual(names, [...names].sort());
  await shot('09-runs');
  await page.fill('#runs-filter', 'e2e');
  await page.click('#select-shown');
  await until(() => document.querySelectorAll('#runs-table tbody input[type="checkbox"]:checked').length === 2);
  await page.click('#compare-runs');
  await until(() => window.affmapState.comparedRuns === 2 && window.affmapState.comparePoints > 0);
  await shot('10-compare');
});

test('the page reconnects and catches up after the server restarts', { timeout: 4 * WAIT }, async () => {
  const { runs } = await api('GET', '/api/runs');
  const push = runs.find((r) => r.name === 'e2e push');
  await openWithToken(`#/runs/${push.id}`);
  await until(() => window.affmapState.qualityPoints > 0 && window.affmapState.eventsShown > 0);
  const before = await state();
  const port = new URL(base).port;
  refusalsExpected = true;
  await server.stop();
  await until(() => window.affmapState.connection === 'reconnecting');
  await shot('11-reconnecting');
  await server.start(port);
  await until(() => window.affmapState.connection === 'open');
  assert.ok((await state()).reconnects > before.reconnects);
  // Subscribed again from where it was: what the run does now comes in, and
  // nothing it had comes twice.
  await api('POST', `/api/runs/${push.id}/resume`, { who: 'e2e' });
  await statusIs('running');
  await until((n) => window.affmapState.qualityPoints > n, before.qualityPoints);
  await api('POST', `/api/runs/${push.id}/stop`, { who: 'e2e' });
  await statusIs('stopped');
  const ids = await page.$$eval('#event-log li', (lis) => lis.map((li) => li.dataset.id));
  assert.equal(new Set(ids).size, ids.length, 'an event is shown twice');
  assert.ok(ids.length > before.eventsShown);
  const { rows } = await api('GET', `/api/runs/${push.id}/metrics`);
  await until((n) => window.affmapState.qualityPoints === n, rows.length);
});

test('a run that is not live is deleted after a confirmation', async () => {
  await openWithToken('#/runs');
  await until(() => window.affmapState.runsShown >= 2);
  const { runs } = await api('GET', '/api/runs');
  const victim = runs.find((r) => r.name === 'e2e operator');
  const button = `#runs-table tr[data-run="${victim.id}"] button[data-cmd="delete"]`;
  await page.click(button);
  await page.click('#delete-dialog-cancel');
  await page.waitForSelector('#delete-dialog', { state: 'detached' });
  assert.equal((await api('GET', `/api/runs/${victim.id}`)).id, victim.id);
  await page.click(button);
  await page.click('#delete-dialog-ok');
  await page.waitForSelector(`#runs-table tr[data-run="${victim.id}"]`, { state: 'detached' });
  const res = await fetch(`${base}/api/runs/${victim.id}`, { headers: { Authorization: `Bearer ${server.token}` } });
  assert.equal(res.status, 404);
});

test('a lift run takes its required push model from a run chosen in the form', async () => {
  await openWithToken('#/runs');
  const { runs } = await api('GET', '/api/runs');
  const push = runs.find((r) => r.name === 'e2e push');
  await page.click('#new-run-button');
  await page.waitForSelector('#create-run');
  await page.selectOption('#new-preset', 'lift');
  await page.selectOption('#req-push', String(push.id));
  await page.fill('#new-name', 'e2e lift');
  await page.uncheck('#new-start');
  await page.click('#create-run');
  await until(() => /^#\/runs\/\d+$/.test(location.hash));
  const id = Number(await page.evaluate(() => location.hash.split('/').pop()));
  const lift = await api('GET', `/api/runs/${id}`);
  assert.equal(lift.affordance, 'lift');
  assert.equal(lift.status, 'created');
  assert.deepEqual(lift.config.requirements.push, { run: push.id });
  await statusIs('created');
  await page.waitForSelector('.run-head button[data-cmd="start"]');
});

test('no console or page errors', () => {
  assert.deepEqual(problems, []);
});

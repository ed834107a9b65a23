// What the browser tests and the browser benchmark share: a real
// `affmap serve` on a free loopback port, and Debian's chromium driven by
// playwright-core (web/node_modules), headless with software rendering.

import { spawn } from 'node:child_process';
import crypto from 'node:crypto';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const SKIP = 77;
export const CHROMIUM = '/usr/bin/chromium';
export const CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run'];

/**
 * Loads playwright-core from `webDir`/node_modules, or exits 77 naming what
 * is missing (chromium, the npm packages, the affmap binary).
 */
export async function loadPlaywrightOrSkip(webDir, affmap) {
  const entry = path.join(webDir, 'node_modules', 'playwright-core', 'index.mjs');
  for (const [ok, reason] of [
    [fs.existsSync(CHROMIUM), `${CHROMIUM} is missing (apt-get install chromium, or scripts/setup)`],
    [fs.existsSync(entry), `${entry} is missing (npm ci in web/, or scripts/setup)`],
    [fs.existsSync(affmap), `${affmap} is missing (build the affmap target)`],
  ]) {
    if (!ok) { console.log(`skipped: ${reason}`); process.exit(SKIP); }
  }
  return (await import(entry)).chromium;
}

/** A real `affmap serve` with its own database and a random token. */
export class Server {
  /**
   * @param {{affmap: string, web: string, dir: string, log: string}} o
   *   dir: where the database goes; log: the file the server's output is appended to
   */
  constructor(o) {
    this.o = o;
    this.token = crypto.randomBytes(16).toString('hex');
    this.db = path.join(o.dir, 'affmap.db');
    this.child = null;
    this.base = null;
  }

  /** Starts it (on `port`, default any free one); resolves with http://127.0.0.1:PORT. */
  start(port = 0) {
    return new Promise((resolve, reject) => {
      const child = spawn(this.o.affmap, ['serve', '--bind', '127.0.0.1', '--port', String(port),
        '--db', this.db, '--token', this.token, '--web', this.o.web, '--robot', 'sim'],
      { stdio: ['ignore', 'pipe', 'pipe'] });
      this.child = child;
      const log = fs.createWriteStream(this.o.log, { flags: 'a' });
      let out = '';
      let started = null;
      const timer = setTimeout(() => reject(new Error(`affmap serve printed no address in 30 s:\n${out}`)), 30000);
      child.stdout.on('data', (chunk) => {
        log.write(chunk);
        out += chunk;
        const m = started ? null : out.match(/serving (http:\/\/[^/\s]+)\//);
        if (m) { clearTimeout(timer); started = m[1]; this.base = m[1]; resolve(m[1]); }
      });
      child.stderr.on('data', (chunk) => log.write(chunk));
      child.on('exit', (code, signal) => {
        clearTimeout(timer);
        if (this.child !== child) return; // stopped on purpose
        this.child = null;
        if (!started) {
          reject(new Error(`affmap serve exited (${code ?? signal}) before serving:\n${out}`));
          return;
        }
        // A server that dies under a test would only show as waits running
        // out, one after the other: stop at once, saying so.
        console.error(`affmap serve exited unexpectedly (${code ?? signal}); its output is in ${this.o.log}, ` +
          `its database is ${this.db}`);
        process.exit(1);
      });
    });
  }

  /** Stops it: SIGTERM, then SIGKILL after 15 s. */
  async stop() {
    const child = this.child;
    if (!child) return;
    this.child = null;
    const exited = new Promise((resolve) => child.once('exit', resolve));
    child.kill('SIGTERM');
    const killer = setTimeout(() => child.kill('SIGKILL'), 15000);
    await exited;
    clearTimeout(killer);
  }

  /** Calls the API with the token as a Bearer header; resolves with the JSON body. */
  async api(method, p, body) {
    const res = await fetch(this.base + p, {
      method,
      headers: { Authorization: `Bearer ${this.token}`, ...(body ? { 'Content-Type': 'application/json' } : {}) },
      body: body ? JSON.stringify(body) : undefined,
    });
    const json = await res.json();
    if (!res.ok) throw new Error(`${method} ${p}: ${res.status} ${JSON.stringify(json)}`);
    return json;
  }

  /** The latest map of a run as the binary frame, at most `maxPoints` points. */
  async mapFrame(runId, stream, maxPoints) {
    const res = await fetch(`${this.base}/api/runs/${runId}/map/${stream}?max_points=${maxPoints}&format=binary`,
      { headers: { Authorization: `Bearer ${this.token}` } });
    if (!res.ok) throw new Error(`map of run ${runId}: ${res.status} ${await res.text()}`);
    return Buffer.from(await res.arrayBuffer());
  }
}

/** Chromium with a fresh profile under `dir`, a 1280×800 page. */
export async function startBrowser(chromium, dir) {
  const profile = fs.mkdtempSync(path.join(dir, 'chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: CHROMIUM_FLAGS,
  });
  const page = context.pages()[0] || await context.newPage();
  return { context, page };
}

/** A fresh temporary folder. */
export function tempDir(prefix) {
  return fs.mkdtempSync(path.join(os.tmpdir(), prefix));
}

// The WebSocket of `affmap serve` (docs/api.md, "WebSocket /ws"): one
// connection for the page, reconnected with exponential backoff; on every
// (re)connection the subscriptions are sent again with metrics_from /
// events_after so that the page catches up without reloading.

import { api, ApiError, getToken } from './api.js';
import { composeMap, decodeFrame, FrameError, MAP_PROTOCOL } from './frame.js';
import { pageStatus, recordCaptureToReceive, recordError } from './state.js';

const PING_EVERY_MS = 15000;
const PONG_WITHIN_MS = 20000;
const BACKOFF_FIRST_MS = 500;
const BACKOFF_MAX_MS = 15000;
const MAP_WINDOW = 3;  // maps on their way at most: a scene and two maps (see onMessage)
/** The server's largest point budget (docs/api.md): every point, no decimation. */
export const ALL_POINTS = 1000000;

/**
 * Events: 'state' (detail: {state, text}), 'hello', 'message' (detail: the
 * JSON message), 'map' (detail: a value frame drawn on its scene —
 * composeMap — with `receivedAt`).
 */
export class Connection extends EventTarget {
  constructor() {
    super();
    this.ws = null;
    this.state = 'idle';
    this.attempt = 0;
    this.retryTimer = null;
    this.pingTimer = null;
    this.pingId = 0;
    this.lastPong = 0;
    this.hello = null;
    /** run id → {streams, maxPoints, from(): {metrics_from, events_after}} */
    this.subscriptions = new Map();
    /** run id → map streams whose next frame answers a subscription */
    this.replays = new Map();
    /** run id → the last scene frame received (the values refer to it) */
    this.scenes = new Map();
  }

  /** Opens the connection (again). */
  connect() {
    clearTimeout(this.retryTimer);
    this.retryTimer = null;
    if (this.ws) { this.ws.onclose = null; this.ws.close(); }
    this.setState(this.attempt ? 'reconnecting' : 'connecting',
      this.attempt ? `reconnecting (attempt ${this.attempt + 1})…` : 'connecting…');
    const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
    const protocols = ['affmap.v1'];
    if (getToken()) protocols.push(`affmap.token.${getToken()}`);
    let ws;
    try {
      ws = new WebSocket(url, protocols);
    } catch (err) {
      this.fail(`cannot open ${url}: ${err.message}`);
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onmessage = (e) => this.onMessage(e);
    ws.onclose = (e) => this.onClose(e);
  }

  setState(state, text) {
    this.state = state;
    pageStatus.connection = state;
    this.dispatchEvent(new CustomEvent('state', { detail: { state, text } }));
  }

  onMessage(event) {
    if (event.data instanceof ArrayBuffer) {
      const receivedAt = performance.now();
      // Flow control (docs/api.md, map_window): each map that arrives frees
      // its place, so at most MAP_WINDOW maps are ever on their way and the
      // server sends the newest next instead of a backlog.
      this.send({ op: 'ack' });
      pageStatus.framesReceived += 1;
      let frame;
      try {
        const decoded = decodeFrame(event.data);
        if (decoded.kind === 'scene') {
          // The geometry of the values that follow (docs/api.md: a run's
          // scene comes before the values that refer to it).
          this.scenes.set(decoded.run, decoded);
          pageStatus.scenesReceived += 1;
          return;
        }
        const scene = this.scenes.get(decoded.run);
        if (!scene || scene.scene !== decoded.scene) {
          throw new FrameError(`a ${decoded.stream} map of run ${decoded.run} refers to scene ${decoded.scene}, which has not arrived`);
        }
        frame = composeMap(scene, decoded);
      } catch (err) {
        if (!(err instanceof FrameError)) throw err;
        pageStatus.framesInvalid += 1;
        recordError(err.message);
        return;
      }
      frame.receivedAt = receivedAt;
      // The first map of each stream after `subscribed` is the latest one the
      // server holds, possibly old: not a live delivery.
      const replays = this.replays.get(frame.run);
      frame.replay = Boolean(replays && replays.delete(frame.stream));
      if (!frame.replay) recordCaptureToReceive(frame.capturedMs);
      this.dispatchEvent(new CustomEvent('map', { detail: frame }));
      return;
    }
    let msg;
    try {
      msg = JSON.parse(event.data);
    } catch {
      recordError('the server sent a text frame that is not JSON');
      return;
    }
    if (msg.op === 'hello') {
      this.hello = msg;
      this.scenes.clear();
      if (msg.map_protocol !== MAP_PROTOCOL) {
        recordError(`the server sends map protocol ${msg.map_protocol ?? 1}; this page reads ${MAP_PROTOCOL}: reload it`);
      }
      this.attempt = 0;
      pageStatus.session = msg.session;
      this.setState('open', 'connected');
      this.startPings();
      for (const runId of this.subscriptions.keys()) this.sendSubscribe(runId);
      this.dispatchEvent(new CustomEvent('hello', { detail: msg }));
    } else if (msg.op === 'subscribed') {
      const maps = (msg.streams || []).filter((st) => ['scene', 'relevance', 'choice', 'affordances'].includes(st));
      this.replays.set(msg.run, new Set(maps));
    } else if (msg.op === 'pong') {
      this.lastPong = performance.now();
    } else if (msg.op === 'error') {
      const detail = typeof msg.detail === 'string' ? msg.detail : JSON.stringify(msg.detail ?? '');
      recordError(`server: ${msg.error}${detail ? ': ' + detail : ''}`);
    }
    this.dispatchEvent(new CustomEvent('message', { detail: msg }));
  }

  async onClose(event) {
    this.stopPings();
    this.ws = null;
    if (this.state === 'closed') return;
    // A refused upgrade (401) looks like any failed connection to a page:
    // ask the API whether the token is the reason.
    try {
      await api('GET', '/api/health');
    } catch (err) {
      if (err instanceof ApiError && err.status === 401) {
        this.setState('unauthorized', 'token missing or wrong');
        return;
      }
    }
    const reason = event.code === 4000 ? `closed by the server: ${event.reason}` :
      event.code === 1006 ? 'connection lost' : `closed (${event.code}${event.reason ? ' ' + event.reason : ''})`;
    this.scheduleRetry(reason);
  }

  scheduleRetry(reason) {
    const delay = Math.min(BACKOFF_MAX_MS, BACKOFF_FIRST_MS * 2 ** this.attempt) * (0.8 + 0.4 * Math.random());
    this.attempt += 1;
    pageStatus.reconnects += 1;
    const until = Date.now() + delay;
    const tick = () => {
      const left = Math.max(0, Math.ceil((until - Date.now()) / 1000));
      this.setState('reconnecting', `${reason}; reconnecting in ${left} s`);
    };
    tick();
    const countdown = setInterval(tick, 1000);
    this.retryTimer = setTimeout(() => { clearInterval(countdown); this.connect(); }, delay);
  }

  fail(message) {
    recordError(message);
    this.scheduleRetry(message);
  }

  /** Reconnects now (after the operator gave a token, or asked to). */
  retryNow() {
    this.attempt = 0;
    this.connect();
  }

  startPings() {
    this.stopPings();
    this.lastPong = performance.now();
    this.pingTimer = setInterval(() => {
      if (performance.now() - this.lastPong > PONG_WITHIN_MS + PING_EVERY_MS) {
        recordError('the server stopped answering pings');
        if (this.ws) this.ws.close(4001, 'no pong');
        return;
      }
      this.send({ op: 'ping', id: ++this.pingId });
    }, PING_EVERY_MS);
  }

  stopPings() { clearInterval(this.pingTimer); this.pingTimer = null; }

  send(message) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN && this.state === 'open') {
      this.ws.send(JSON.stringify(message));
      return true;
    }
    return false;
  }

  /**
   * Subscribes to streams of a run (replacing that run's streams). `from`
   * is called at each (re)subscription and returns {metrics_from,
   * events_after} so that only what the page lacks is sent again.
   */
  subscribe(runId, streams, { maxPoints = ALL_POINTS, from = () => ({}) } = {}) {
    this.subscriptions.set(runId, { streams: [...streams], maxPoints, from });
    this.sendSubscribe(runId);
  }

  sendSubscribe(runId) {
    const sub = this.subscriptions.get(runId);
    if (!sub) return;
    this.send({ op: 'subscribe', run: runId, streams: sub.streams, max_points: sub.maxPoints,
      map_window: MAP_WINDOW, ...sub.from() });
  }

  unsubscribe(runId) {
    if (!this.subscriptions.delete(runId)) return;
    this.scenes.delete(runId);
    this.send({ op: 'unsubscribe', run: runId });
  }

  /** Drops every subscription (when a page is left). */
  unsubscribeAll() {
    for (const runId of [...this.subscriptions.keys()]) this.unsubscribe(runId);
  }
}

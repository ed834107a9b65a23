// One run: its state and commands, the operator's label prompt, the 3D and
// camera views of its latest map, live plots, samples, events, tags and notes.

import { api, ApiError } from './api.js';
import { fmt, h, keepFocus, replaceChildren, typingIn } from './dom.js';
import { CameraView } from './camera_view.js';
import { ALL_POINTS } from './connection.js';
import { rampGradient } from './colours.js';
import { EventLog } from './event_log.js';
import { countsPlot, columnsOf, qualityPlot } from './plots.js';
import { PointView } from './point_view.js';
import { commandButtons, statusBadge } from './run_commands.js';
import { SamplesTable } from './samples_table.js';
import { pageStatus } from './state.js';

const LAYERS = {
  rgb: { stream: 'scene', label: 'RGB' },
  supervoxels: { stream: 'scene', label: 'Supervoxels' },
  relevance: { stream: 'relevance', label: 'Relevance map' },
  choice: { stream: 'choice', label: 'Choice distribution' },
  affordances: { stream: 'affordances', label: 'Affordances map' },
};

export class RunPage {
  constructor(app, root, runId) {
    this.app = app;
    this.root = root;
    this.runId = runId;
    this.summary = null;
    this.config = null;
    this.metrics = new Map(); // iteration → row
    this.layer = sessionStorage.getItem('affmap.layer') || 'relevance';
    if (!LAYERS[this.layer]) this.layer = 'relevance';
    this.threshold = 0;
    this.maxPoints = Number(sessionStorage.getItem('affmap.maxPoints') || ALL_POINTS);
    // Maps that queue up on their way (the browser's WebSocket slower than the
    // maps) are noticed from their capture times, and the page asks for fewer
    // points, until the operator picks a size.
    this.autoPoints = true;
    this.offsets = [];
    this.late = 0;
    this.reducedAt = 0;
    this.awaiting = null;
    this.destroyed = false;
    this.onMessage = (e) => this.message(e.detail);
    this.onMap = (e) => this.map(e.detail);
    this.onKey = (e) => this.key(e);
    this.load();
  }

  destroy() {
    this.destroyed = true;
    this.app.conn.removeEventListener('message', this.onMessage);
    this.app.conn.removeEventListener('map', this.onMap);
    document.removeEventListener('keydown', this.onKey);
    this.pointView?.destroy();
    this.quality?.destroy();
    this.counts?.destroy();
    pageStatus.awaitingLabel = null;
  }

  async load() {
    let detail;
    try {
      detail = await api('GET', `/api/runs/${this.runId}`);
    } catch (err) {
      if (this.destroyed) return;
      replaceChildren(this.root, h('div', { class: 'panel' },
        h('h1', {}, `Run ${this.runId}`),
        h('p', { class: 'error' }, err instanceof ApiError && err.status === 404 ? 'This run does not exist.' : err.message),
        h('a', { href: '#/runs' }, 'All runs')));
      if (!(err instanceof ApiError && err.status === 404)) this.app.fail(err);
      return;
    }
    if (this.destroyed) return;
    this.config = detail.config;
    this.affordances = detail.affordances || null;
    this.build();
    this.setSummary(detail);
    this.pointView.setLastAction(detail.last_action);
    this.app.conn.addEventListener('message', this.onMessage);
    this.app.conn.addEventListener('map', this.onMap);
    document.addEventListener('keydown', this.onKey);
    this.ready = true;
    this.subscribe();
    this.samples.refresh(true);
    this.showLegend();
  }

  subscribe() {
    const streams = new Set(['state', 'metrics', 'events', 'scene', LAYERS[this.layer].stream]);
    this.app.conn.subscribe(this.runId, [...streams], {
      maxPoints: this.maxPoints,
      from: () => ({
        metrics_from: this.metrics.size ? Math.max(...this.metrics.keys()) + 1 : 1,
        events_after: this.events.lastId(),
      }),
    });
  }

  // --- layout ----------------------------------------------------------------

  build() {
    this.head = h('div', { class: 'run-head' });
    this.prompt = h('section', { class: 'label-prompt', id: 'label-prompt', hidden: true, 'aria-live': 'assertive' });
    this.layerSelect = h('select', { id: 'layer', 'aria-label': 'Layer', onchange: () => this.setLayer(this.layerSelect.value) },
      Object.entries(LAYERS).map(([k, v]) => h('option', { value: k }, v.label)));
    this.layerSelect.value = this.layer;
    this.thresholdValue = h('output', { for: 'threshold' }, '0.00');
    this.thresholdInput = h('input', { type: 'range', id: 'threshold', min: 0, max: 1, step: 0.05, value: 0,
      oninput: () => this.setThreshold(Number(this.thresholdInput.value)) });
    this.thresholdBox = h('label', { class: 'threshold' }, 'weight ≥ ', this.thresholdInput, this.thresholdValue);
    this.pointsSelect = h('select', { id: 'max-points', 'aria-label': 'Points at most', onchange: () => {
      this.autoPoints = false;
      this.maxPoints = Number(this.pointsSelect.value);
      sessionStorage.setItem('affmap.maxPoints', String(this.maxPoints));
      this.subscribe();
    } }, [10000, 20000, 50000, 100000, ALL_POINTS].map((n) => h('option', { value: n }, n === ALL_POINTS ? 'every point' : `≤ ${n / 1000}k points`)));
    this.pointsSelect.value = String(this.maxPoints);
    this.view3d = h('div', { class: 'view3d', id: 'view3d' });
    this.legend = h('div', { class: 'legend', id: 'legend' });
    this.viewInfo = h('p', { class: 'muted view-info', id: 'view-info' }, 'Waiting for a map…');
    this.cameraBox = h('div', { class: 'camera-box', id: 'camera-view' });
    this.plotsBox = h('section', { class: 'panel plots', 'aria-label': 'Plots' });
    this.samplesBox = h('section', { class: 'panel samples-panel', id: 'samples' });
    this.eventsBox = h('section', { class: 'panel events-panel' });
    this.detailsBox = h('section', { class: 'panel details-panel' });
    replaceChildren(this.root,
      this.head, this.prompt,
      h('div', { class: 'run-grid' },
        h('div', { class: 'views' },
          h('section', { class: 'panel', 'aria-label': 'Map' },
            h('div', { class: 'view-toolbar' }, this.layerSelect, this.thresholdBox, this.pointsSelect,
              h('button', { type: 'button', id: 'reset-view', onclick: () => this.pointView.resetView() }, 'Reset view')),
            this.view3d, this.viewInfo),
          h('div', { class: 'camera-row' },
            h('section', { class: 'panel camera-panel', 'aria-label': 'Camera view' }, this.cameraBox),
            h('section', { class: 'panel legend-panel', 'aria-label': 'Legend' }, this.legend)),
          this.samplesBox),
        h('div', { class: 'side' }, this.plotsBox, this.eventsBox, this.detailsBox)));
    this.pointView = new PointView(this.view3d);
    this.cameraView = new CameraView(this.cameraBox);
    this.quality = qualityPlot(this.plotsBox);
    this.counts = countsPlot(this.plotsBox);
    this.samples = new SamplesTable(this.app, this.runId, this.samplesBox,
      (s) => this.highlight(s), (summary) => this.setSummary(summary));
    this.events = new EventLog(this.eventsBox);
    this.buildDetails();
    this.setLayer(this.layer);
  }

  buildDetails() {
    this.nameInput = h('input', { type: 'text', id: 'run-name', maxlength: 200 });
    this.tagsInput = h('input', { type: 'text', id: 'run-tags', placeholder: 'comma-separated' });
    this.notesInput = h('textarea', { id: 'run-notes', rows: 4 });
    this.detailsMessage = h('p', { class: 'form-message', role: 'status' });
    for (const el of [this.nameInput, this.tagsInput, this.notesInput]) {
      el.addEventListener('input', () => { this.detailsDirty = true; });
    }
    replaceChildren(this.detailsBox,
      h('h2', {}, 'Name, tags and notes'),
      h('form', { class: 'details', onsubmit: (e) => { e.preventDefault(); this.saveDetails(); } },
        h('label', { for: 'run-name' }, 'Name'), this.nameInput,
        h('label', { for: 'run-tags' }, 'Tags'), this.tagsInput,
        h('label', { for: 'run-notes' }, 'Notes'), this.notesInput,
        this.detailsMessage,
        h('div', { class: 'form-actions' }, h('button', { type: 'submit', id: 'save-details' }, 'Save'))));
  }

  fillDetails(summary) {
    // Fields being edited keep what the operator typed.
    if (this.detailsDirty) return;
    this.nameInput.value = summary.name;
    this.tagsInput.value = summary.tags.join(', ');
    this.notesInput.value = summary.notes;
  }

  async saveDetails() {
    const body = {
      name: this.nameInput.value.trim(),
      tags: this.tagsInput.value.split(',').map((t) => t.trim()).filter(Boolean),
      notes: this.notesInput.value,
    };
    this.detailsMessage.textContent = 'saving…';
    for (const el of [this.nameInput, this.tagsInput, this.notesInput]) el.removeAttribute('aria-invalid');
    try {
      const summary = await api('PATCH', `/api/runs/${this.runId}`, body);
      this.detailsMessage.textContent = 'saved';
      this.detailsDirty = false;
      this.setSummary(summary);
    } catch (err) {
      this.detailsMessage.textContent = err.message;
      const field = err instanceof ApiError ? err.field || '' : '';
      const input = field.startsWith('tags') ? this.tagsInput : field === 'name' ? this.nameInput : field === 'notes' ? this.notesInput : null;
      if (input) { input.setAttribute('aria-invalid', 'true'); input.focus(); }
      else this.app.fail(err);
    }
  }

  // --- state -----------------------------------------------------------------

  setSummary(summary) {
    const before = this.summary;
    // A command's answer can arrive after a newer state over the WebSocket
    // (a labelled run that finished meanwhile): the older one is dropped.
    if (before && before.id === summary.id && olderSummary(summary, before)) return;
    this.summary = summary;
    const q = summary.quality || {};
    keepFocus(this.head, () => replaceChildren(this.head,
      h('a', { href: '#/runs', class: 'back', 'aria-label': 'All runs', dataset: { focusKey: 'back' } }, '←'),
      h('h1', {}, `#${summary.id} ${summary.name}`),
      statusBadge(summary),
      h('span', { class: 'meta', id: 'run-iteration' }, `iteration ${summary.iteration} / ${summary.iterations}`,
        summary.bootstrapping ? ' (bootstrap)' : ''),
      h('span', { class: 'meta' }, `${summary.affordance} · ${summary.primitive} · ${summary.detector} · ${summary.robot}`),
      h('span', { class: 'meta' }, `samples ${summary.samples.effect} / ${summary.samples.no_effect}`,
        ` · P ${fmt(q.precision)} R ${fmt(q.recall)} BA ${fmt(q.balanced_accuracy)}`),
      h('span', { class: 'commands' }, commandButtons(this.app, summary, (s) => this.setSummary(s)),
        h('a', { href: `#/compare/${summary.id}`, class: 'button-link', dataset: { focusKey: 'compare' } }, 'Compare…'))));
    this.fillDetails(summary);
    // A run paused in its wait keeps `awaiting` but takes no label until resumed.
    if (summary.status === 'awaiting_label') {
      this.showPrompt(summary.awaiting || this.awaiting || { iteration: summary.iteration + 1 });
    } else {
      this.hidePrompt();
    }
    if (before && before.iteration !== summary.iteration) this.iterationChanged();
  }

  async iterationChanged() {
    this.samples.refresh();
    try {
      const detail = await api('GET', `/api/runs/${this.runId}`);
      if (!this.destroyed) this.pointView.setLastAction(detail.last_action);
    } catch (err) {
      this.app.fail(err);
    }
  }

  message(msg) {
    if (msg.op === 'hello') {
      const s = msg.runs.find((r) => r.id === this.runId);
      if (s) this.setSummary(s);
      return;
    }
    if (msg.run !== this.runId) return;
    if (msg.op === 'state') this.setSummary(msg.state);
    else if (msg.op === 'metrics') this.addMetrics(msg.rows);
    else if (msg.op === 'events') {
      this.events.add(msg.events);
      // A correction (from any client) changes a past sample.
      if (msg.events.some((e) => e.kind === 'relabel')) this.samples.refresh(true);
    } else if (msg.op === 'awaiting_label') {
      this.awaiting = msg;
      this.showPrompt(msg);
    } else if (msg.op === 'deleted') {
      this.app.notify(`run ${this.runId} was deleted`, 'error');
      location.hash = '#/runs';
    }
  }

  addMetrics(rows) {
    for (const r of rows) this.metrics.set(r.iteration, r);
    const sorted = [...this.metrics.values()].sort((a, b) => a.iteration - b.iteration);
    const [xq, cq] = columnsOf(this.quality, sorted);
    this.quality.setData(xq, cq);
    const [xc, cc] = columnsOf(this.counts, sorted);
    this.counts.setData(xc, cc);
    requestAnimationFrame(() => {
      pageStatus.qualityPoints = this.quality.points();
      pageStatus.countsPoints = this.counts.points();
    });
  }

  // --- maps ------------------------------------------------------------------

  map(frame) {
    if (frame.run !== this.runId) return;
    this.trackDelivery(frame);
    const stream = LAYERS[this.layer].stream;
    if (frame.stream === 'scene') {
      this.cameraView.setScene(frame);
      this.scene = frame;
    } else if (frame.stream === stream) {
      this.cameraView.setOverlay(frame);
    }
    if (frame.stream !== stream) return;
    this.pointView.submit(frame);
    this.lastShown = frame;
    if (!this.infoScheduled) {
      this.infoScheduled = true;
      requestAnimationFrame(() => { this.infoScheduled = false; this.showInfo(); });
    }
  }

  /**
   * The delay of a live map beyond the smallest seen lately (so that the
   * server's and the browser's clocks need not agree); three maps over 0.75 s
   * late in a row halve the points asked for (at most every 10 s, down to 10k).
   */
  trackDelivery(frame) {
    if (frame.replay || !frame.capturedMs) return;
    let offset = (Date.now() % 2 ** 32) - frame.capturedMs;
    if (offset > 2 ** 31) offset -= 2 ** 32;
    if (offset < -(2 ** 31)) offset += 2 ** 32;
    this.offsets.push(offset);
    if (this.offsets.length > 60) this.offsets.shift();
    const backlog = offset - Math.min(...this.offsets);
    pageStatus.mapBacklogMs = backlog;
    this.late = backlog > 750 ? this.late + 1 : 0;
    const now = performance.now();
    if (!this.autoPoints || this.late < 3 || this.maxPoints <= 10000 || now - this.reducedAt < 10000) return;
    this.reducedAt = now;
    this.late = 0;
    this.offsets = [];
    this.maxPoints = Math.max(10000, [10000, 20000, 50000, 100000].filter((n) => n < this.maxPoints).pop() || 10000);
    this.pointsSelect.value = String(this.maxPoints);
    pageStatus.maxPointsReduced += 1;
    this.app.notify(`Maps arrive ${(backlog / 1000).toFixed(1)} s late: asking for ≤ ${this.maxPoints / 1000}k points (choose a size to keep one).`);
    this.subscribe();
  }

  showInfo() {
    const f = this.lastShown;
    if (!f) return;
    // A live map is the camera's newest view scored between actions; the
    // others are the scene the robot acts on in that iteration.
    const what = f.live ? `live view before iteration ${f.iteration}` : `iteration ${f.iteration}`;
    const target = f.targetSegment >= 0 ? ` · target supervoxel ${f.targetSegment}`
      : f.target ? ' · the robot acts at the marked target' : ' · no target';
    this.viewInfo.textContent = `${LAYERS[this.layer].label} of ${what}: ${f.n.toLocaleString()} points` +
      (f.decimated ? ` of ${f.totalPoints.toLocaleString()}` : '') + target;
    if (this.layer === 'choice' || this.layer === 'supervoxels') this.showLegend();
  }

  setLayer(layer) {
    this.layer = layer;
    sessionStorage.setItem('affmap.layer', layer);
    pageStatus.layer = layer;
    const weighted = ['relevance', 'choice', 'affordances'].includes(layer);
    this.thresholdBox.hidden = !weighted;
    this.pointView.setLayer(layer);
    this.cameraView.setLayer(layer);
    this.showLegend();
    if (this.ready) {
      // A layer of another stream: the subscription's answer brings its latest map.
      if (LAYERS[layer].stream === 'scene' && this.scene) this.pointView.submit(this.scene);
      this.subscribe();
    }
  }

  setThreshold(t) {
    this.threshold = t;
    this.thresholdValue.textContent = t.toFixed(2);
    this.pointView.setThreshold(t);
    this.cameraView.setThreshold(t);
  }

  highlight(sample) {
    const sameScene = sample && this.lastShown && this.lastShown.iteration === sample.iteration;
    const segment = sample && sameScene && sample.segment !== null ? sample.segment : null;
    this.pointView.setHighlight(segment, sample ? sample.target : null);
    this.cameraView.setHighlight(segment);
    if (sample) {
      this.viewInfo.textContent = `Sample of iteration ${sample.iteration} (${sample.label.replace('_', ' ')}) ` +
        (segment !== null ? `— supervoxel ${segment} in magenta` : '— its target ringed in magenta (the map shown is of another scene)');
    }
  }

  async showLegend() {
    const markers = h('ul', { class: 'markers' },
      h('li', {}, h('span', { class: 'swatch ring-target' }), 'chosen target'),
      h('li', {}, h('span', { class: 'swatch arrow' }), 'last action'),
      h('li', {}, h('span', { class: 'swatch', style: 'background:#f0f' }), 'selected sample'));
    let body;
    if (this.layer === 'relevance' || this.layer === 'choice') {
      const max = this.layer === 'choice' && this.lastShown && this.lastShown.stream === 'choice' ? this.lastShown.maxValue : 1;
      body = [h('div', { class: 'legend-title' }, this.layer === 'relevance' ? 'P(effect | x)' : 'choice probability'),
        h('div', { class: 'ramp', style: `background:${rampGradient()}` }),
        h('div', { class: 'ramp-labels' }, h('span', {}, '0'), h('span', {}, fmt(max / 2, 3)), h('span', {}, fmt(max, 3)))];
    } else if (this.layer === 'affordances') {
      body = [h('div', { class: 'legend-title' }, 'affordances (weight ≥ 0.5)'), h('ul', { class: 'swatches' }, await this.affordanceSwatches())];
    } else if (this.layer === 'supervoxels') {
      const f = this.scene;
      const count = f ? new Set(f.segments).size : 0;
      body = [h('div', { class: 'legend-title' }, 'one colour per supervoxel'), h('p', { class: 'muted' }, f ? `${count} in view (dark: in none)` : '')];
    } else {
      body = [h('div', { class: 'legend-title' }, 'camera colours')];
    }
    replaceChildren(this.legend, h('h2', {}, LAYERS[this.layer].label), body, markers);
  }

  async affordanceSwatches() {
    const none = h('li', {}, h('span', { class: 'swatch', style: 'background:#808080' }), 'none');
    if (this.affordances) {
      return [...this.affordances.map((a) => h('li', {}, h('span', { class: 'swatch', style: `background:${a.colour}` }), a.name)), none];
    }
    // A server that does not list them: the run's config and the presets' colours.
    const own = this.config && this.config.affordance ? this.config.affordance : { name: this.summary.affordance };
    let presets = [];
    try { presets = await this.app.presets(); } catch { presets = []; }
    const colourOf = (name) => {
      if (name === own.name && own.colour) return own.colour;
      const p = presets.find((x) => x.affordance === name && x.config && x.config.affordance);
      return p ? p.config.affordance.colour : '#888';
    };
    const names = [own.name, ...(own.requires || [])];
    return [...names.map((n) => h('li', {}, h('span', { class: 'swatch', style: `background:${colourOf(n)}` }), n)), none];
  }

  // --- operator label --------------------------------------------------------

  showPrompt(info) {
    pageStatus.awaitingLabel = info.iteration ?? null;
    const a = info.action || {};
    replaceChildren(this.prompt,
      h('h2', {}, `Iteration ${info.iteration ?? '?'} awaits your label`),
      h('p', {}, 'Did the action have an effect?',
        a.primitive ? ` (${a.primitive}${a.arm ? ' with the ' + a.arm + ' arm' : ''}${a.segment !== undefined ? ' on supervoxel ' + a.segment : ''})` : ''),
      h('div', { class: 'form-actions' },
        h('button', { type: 'button', class: 'primary', id: 'label-effect', onclick: () => this.label('effect') },
          'Effect ', h('kbd', {}, 'E')),
        h('button', { type: 'button', id: 'label-no-effect', onclick: () => this.label('no_effect') },
          'No effect ', h('kbd', {}, 'N'))));
    const wasHidden = this.prompt.hidden;
    this.prompt.hidden = false;
    if (wasHidden && !typingIn({ target: document.activeElement })) this.prompt.querySelector('#label-effect').focus();
  }

  hidePrompt() {
    this.prompt.hidden = true;
    this.awaiting = null;
    pageStatus.awaitingLabel = null;
  }

  async label(label) {
    if (this.prompt.hidden || this.labelling) return;
    this.labelling = true;
    try {
      const summary = await api('POST', `/api/runs/${this.runId}/label`, { label, who: this.app.who() });
      this.app.notify(`labelled “${label.replace('_', ' ')}”`);
      this.hidePrompt();
      this.setSummary(summary);
    } catch (err) {
      this.app.fail(err);
    } finally {
      this.labelling = false;
    }
  }

  key(e) {
    if (this.prompt.hidden || typingIn(e) || e.ctrlKey || e.metaKey || e.altKey) return;
    if (document.querySelector('dialog[open]')) return;
    if (e.key === 'e' || e.key === 'E') { e.preventDefault(); this.label('effect'); }
    else if (e.key === 'n' || e.key === 'N') { e.preventDefault(); this.label('no_effect'); }
  }
}

/** Whether summary a of a run is older than b: by update time, then iteration; at one moment the end comes after the run. */
export function olderSummary(a, b) {
  if (a.updated_at !== b.updated_at) return a.updated_at < b.updated_at;
  if (a.iteration !== b.iteration) return a.iteration < b.iteration;
  return Boolean(a.live) && !b.live;
}

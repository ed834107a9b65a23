// Compare runs: one metric of the selected runs overlaid against
// interactions (e.g. the 4 replications of an affordance), with their mean.

import { api } from './api.js';
import { fmt, h, replaceChildren } from './dom.js';
import { MetricPlot, PALETTE } from './plots.js';
import { pageStatus } from './state.js';

const METRICS = { balanced_accuracy: 'balanced accuracy', precision: 'precision', recall: 'recall' };

export class ComparePage {
  constructor(app, root, ids) {
    this.app = app;
    this.root = root;
    this.ids = [...new Set(ids)];
    this.runs = new Map();    // id → summary
    this.rows = new Map();    // id → Map(iteration → row)
    this.metric = sessionStorage.getItem('affmap.compareMetric') || 'balanced_accuracy';
    this.onMessage = (e) => this.message(e.detail);
    app.conn.addEventListener('message', this.onMessage);
    this.load();
  }

  destroy() {
    this.app.conn.removeEventListener('message', this.onMessage);
    this.plot?.destroy();
  }

  async load() {
    const picker = h('select', { id: 'compare-metric', 'aria-label': 'Metric', onchange: () => {
      this.metric = picker.value;
      sessionStorage.setItem('affmap.compareMetric', this.metric);
      this.rebuildPlot();
    } }, Object.entries(METRICS).map(([k, v]) => h('option', { value: k }, v)));
    picker.value = this.metric;
    this.table = h('tbody');
    this.plotBox = h('div', { class: 'compare-plot', id: 'compare-plot' });
    replaceChildren(this.root,
      h('div', { class: 'toolbar' }, h('a', { href: '#/runs', class: 'back', 'aria-label': 'All runs' }, '←'),
        h('h1', {}, 'Compare runs'), picker),
      h('section', { class: 'panel' }, this.plotBox),
      h('section', { class: 'panel' }, h('table', { class: 'runs', id: 'compare-table' },
        h('thead', {}, h('tr', {}, ['Run', 'Name', 'Status', 'Affordance', 'Iteration', 'Last value', 'Tags'].map((t) => h('th', { scope: 'col' }, t)))),
        this.table)));
    if (!this.ids.length) {
      replaceChildren(this.plotBox, h('p', {}, 'No run selected: tick runs on the runs page, then “Compare”.'));
      return;
    }
    await Promise.all(this.ids.map(async (id) => {
      try {
        const [summary, metrics] = await Promise.all([api('GET', `/api/runs/${id}`), api('GET', `/api/runs/${id}/metrics`)]);
        this.runs.set(id, summary);
        this.rows.set(id, new Map(metrics.rows.map((r) => [r.iteration, r])));
        if (summary.live) {
          this.app.conn.subscribe(id, ['state', 'metrics'], { from: () => ({ metrics_from: this.lastIteration(id) + 1 }) });
        }
      } catch (err) {
        this.app.fail(err);
      }
    }));
    this.rebuildPlot();
  }

  lastIteration(id) {
    const rows = this.rows.get(id);
    return rows && rows.size ? Math.max(...rows.keys()) : 0;
  }

  message(msg) {
    if (!this.runs.has(msg.run)) return;
    if (msg.op === 'state') { this.runs.set(msg.run, msg.state); this.renderTable(); }
    if (msg.op === 'metrics') {
      const rows = this.rows.get(msg.run);
      for (const r of msg.rows) rows.set(r.iteration, r);
      this.update();
    }
  }

  knownIds() { return this.ids.filter((id) => this.runs.has(id)); }

  rebuildPlot() {
    this.plot?.destroy();
    replaceChildren(this.plotBox);
    const ids = this.knownIds();
    const series = ids.map((id, i) => ({ key: String(id), label: `#${id} ${this.runs.get(id).name}`, colour: PALETTE[i % PALETTE.length] }));
    if (ids.length > 1) series.push({ key: 'mean', label: 'mean', colour: '#ffffff', dash: [4, 4] });
    this.plot = new MetricPlot(this.plotBox, { title: `${METRICS[this.metric]} against interactions`, unitRange: true, height: 320, series });
    this.update();
  }

  update() {
    const ids = this.knownIds();
    const iterations = new Set();
    for (const id of ids) for (const it of this.rows.get(id).keys()) iterations.add(it);
    const xs = [...iterations].sort((a, b) => a - b);
    const cols = ids.map((id) => xs.map((x) => { const r = this.rows.get(id).get(x); return r ? r[this.metric] ?? null : null; }));
    if (ids.length > 1) {
      // The mean where every run has a value.
      cols.push(xs.map((_, i) => (cols.every((c) => c[i] !== null) ? cols.reduce((s, c) => s + c[i], 0) / cols.length : null)));
    }
    this.plot.setData(xs, cols);
    pageStatus.comparedRuns = ids.length;
    requestAnimationFrame(() => { pageStatus.comparePoints = this.plot.points(); });
    this.renderTable();
  }

  renderTable() {
    replaceChildren(this.table, this.knownIds().map((id) => {
      const r = this.runs.get(id);
      const rows = this.rows.get(id);
      const last = rows.size ? rows.get(Math.max(...rows.keys())) : null;
      return h('tr', {}, h('td', {}, `#${id}`), h('td', {}, h('a', { href: `#/runs/${id}` }, r.name)),
        h('td', {}, r.status), h('td', {}, r.affordance), h('td', { class: 'num' }, `${r.iteration} / ${r.iterations}`),
        h('td', { class: 'num' }, fmt(last ? last[this.metric] : null, 3)), h('td', {}, r.tags.join(', ')));
    }));
  }
}

// The runs page: every run with its status and figures, filter and sort,
// commands, a new-run form, and the choice of runs to compare.

import { api } from './api.js';
import { confirmDialog, fmt, fmtTime, h, keepFocus, replaceChildren } from './dom.js';
import { CreateRunForm } from './preset_form.js';
import { STATUSES, commandButtons, statusBadge } from './run_commands.js';
import { pageStatus } from './state.js';

const COLUMNS = [
  { key: 'id', label: 'Run', value: (r) => r.id },
  { key: 'name', label: 'Name', value: (r) => r.name.toLowerCase() },
  { key: 'status', label: 'Status', value: (r) => STATUSES.indexOf(r.status) },
  { key: 'affordance', label: 'Affordance', value: (r) => r.affordance },
  { key: 'iteration', label: 'Iteration', value: (r) => r.iteration },
  { key: 'samples', label: 'Samples (effect / none)', value: (r) => r.samples.effect + r.samples.no_effect },
  { key: 'accuracy', label: 'Balanced accuracy', value: (r) => r.quality.balanced_accuracy ?? -1 },
  { key: 'tags', label: 'Tags', value: (r) => r.tags.join(',') },
  { key: 'updated', label: 'Updated', value: (r) => r.updated_at || '' },
];

export class RunsPage {
  constructor(app, root) {
    this.app = app;
    this.root = root;
    this.runs = new Map();
    this.selected = new Set(JSON.parse(sessionStorage.getItem('affmap.compare') || '[]'));
    const saved = JSON.parse(sessionStorage.getItem('affmap.runsView') || '{}');
    this.sort = saved.sort || { key: 'id', descending: true };
    this.filterText = saved.text || '';
    this.filterStatus = saved.status || '';
    this.onMessage = (e) => this.message(e.detail);
    app.conn.addEventListener('message', this.onMessage);
    this.build();
    this.load();
  }

  destroy() { this.app.conn.removeEventListener('message', this.onMessage); }

  build() {
    this.text = h('input', { type: 'search', id: 'runs-filter', value: this.filterText, placeholder: 'name, tag, affordance, id',
      'aria-label': 'Filter runs', oninput: () => this.changeView() });
    this.status = h('select', { id: 'runs-status', 'aria-label': 'Status filter', onchange: () => this.changeView() },
      h('option', { value: '' }, 'any status'),
      STATUSES.map((s) => h('option', { value: s }, s.replace('_', ' '))),
      h('option', { value: 'live' }, 'live (held by this server)'));
    this.status.value = this.filterStatus;
    this.selectShown = h('button', { type: 'button', id: 'select-shown', title: 'Tick (or untick) every run the filter shows', onclick: () => {
      const shown = this.visible().map((r) => r.id);
      const all = shown.every((id) => this.selected.has(id));
      for (const id of shown) if (all) this.selected.delete(id); else this.selected.add(id);
      this.updateCompare();
      this.renderRows();
    } }, 'Tick shown');
    this.compareButton = h('button', { type: 'button', id: 'compare-runs', onclick: () => {
      location.hash = `#/compare/${[...this.selected].join(',')}`;
    } }, 'Compare');
    this.formBox = h('section', { class: 'panel new-run', id: 'new-run', hidden: true, 'aria-label': 'New run' });
    this.newButton = h('button', { type: 'button', class: 'primary', id: 'new-run-button', 'aria-expanded': 'false',
      'aria-controls': 'new-run', onclick: () => this.toggleForm() }, 'New run…');
    this.tbody = h('tbody');
    this.thead = h('thead');
    this.count = h('span', { class: 'muted', id: 'runs-count' });
    replaceChildren(this.root,
      h('div', { class: 'toolbar' },
        h('h1', {}, 'Runs'), this.count, this.text, this.status, this.selectShown, this.compareButton, this.newButton),
      this.formBox,
      h('div', { class: 'table-wrap' }, h('table', { class: 'runs', id: 'runs-table' }, this.thead, this.tbody)));
    this.renderHead();
    this.updateCompare();
  }

  toggleForm(show = this.formBox.hidden) {
    this.formBox.hidden = !show;
    this.newButton.setAttribute('aria-expanded', String(show));
    if (show && !this.form) {
      this.form = new CreateRunForm(this.app, this.formBox, (summary) => {
        this.upsert(summary);
        this.toggleForm(false);
        this.form = null;
        replaceChildren(this.formBox);
        location.hash = `#/runs/${summary.id}`;
      }, () => [...this.runs.values()]);
    }
  }

  changeView() {
    this.filterText = this.text.value;
    this.filterStatus = this.status.value;
    sessionStorage.setItem('affmap.runsView', JSON.stringify({ sort: this.sort, text: this.filterText, status: this.filterStatus }));
    this.renderRows();
  }

  async load() {
    try {
      const { runs } = await api('GET', '/api/runs');
      this.runs.clear();
      for (const r of runs) this.runs.set(r.id, r);
      this.subscribeLive();
      this.renderRows();
    } catch (err) {
      this.app.fail(err);
    }
  }

  message(msg) {
    if (msg.op === 'hello') {
      this.runs.clear();
      for (const r of msg.runs) this.runs.set(r.id, r);
      this.subscribeLive();
      this.renderRows();
    } else if (msg.op === 'state') {
      this.upsert(msg.state);
    } else if (msg.op === 'deleted') {
      this.runs.delete(msg.run);
      this.app.conn.unsubscribe(msg.run);
      this.renderRows();
    } else if (msg.op === 'awaiting_label') {
      const r = this.runs.get(msg.run);
      if (r) this.app.notify(`run ${r.id} "${r.name}" awaits a label (iteration ${msg.iteration})`);
    }
  }

  upsert(summary) {
    const known = this.runs.get(summary.id);
    this.runs.set(summary.id, summary);
    if (!known || known.live !== summary.live) this.subscribeLive();
    this.renderRows();
  }

  /** Per-iteration states come to subscribers of `state` only: follow live runs. */
  subscribeLive() {
    for (const r of this.runs.values()) {
      const held = this.app.conn.subscriptions.has(r.id);
      if (r.live && !held) this.app.conn.subscribe(r.id, ['state']);
      if (!r.live && held) this.app.conn.unsubscribe(r.id);
    }
  }

  renderHead() {
    const cells = [h('th', { scope: 'col' }, h('span', { class: 'sr-only' }, 'Compare'))];
    for (const c of COLUMNS) {
      const active = this.sort.key === c.key;
      cells.push(h('th', { scope: 'col', 'aria-sort': active ? (this.sort.descending ? 'descending' : 'ascending') : 'none' },
        h('button', { type: 'button', class: 'sort', dataset: { sort: c.key }, onclick: () => {
          this.sort = { key: c.key, descending: active ? !this.sort.descending : false };
          this.renderHead();
          this.changeView();
        } }, c.label, active ? (this.sort.descending ? ' ▼' : ' ▲') : '')));
    }
    cells.push(h('th', { scope: 'col' }, 'Commands'));
    replaceChildren(this.thead, h('tr', {}, cells));
  }

  visible() {
    const text = this.filterText.trim().toLowerCase();
    const column = COLUMNS.find((c) => c.key === this.sort.key) || COLUMNS[0];
    return [...this.runs.values()]
      .filter((r) => !this.filterStatus || (this.filterStatus === 'live' ? r.live : r.status === this.filterStatus))
      .filter((r) => !text || [String(r.id), r.name, r.affordance, r.status, ...r.tags].some((s) => s.toLowerCase().includes(text)))
      .sort((a, b) => {
        const va = column.value(a), vb = column.value(b);
        const c = va < vb ? -1 : va > vb ? 1 : b.id - a.id;
        return this.sort.descending ? -c : c;
      });
  }

  renderRows() {
    const runs = this.visible();
    pageStatus.runsShown = runs.length;
    this.count.textContent = `${runs.length} of ${this.runs.size}`;
    if (!runs.length) {
      replaceChildren(this.tbody, h('tr', {}, h('td', { colspan: COLUMNS.length + 2, class: 'empty' },
        this.runs.size ? 'No run matches the filter.' : 'No run yet: create one with “New run…”.')));
      return;
    }
    keepFocus(this.tbody, () => replaceChildren(this.tbody, runs.map((r) => this.row(r))));
  }

  row(r) {
    const check = h('input', { type: 'checkbox', 'aria-label': `compare run ${r.id}`, checked: this.selected.has(r.id),
      dataset: { focusKey: `check-${r.id}` },
      onchange: (e) => {
        if (e.target.checked) this.selected.add(r.id); else this.selected.delete(r.id);
        this.updateCompare();
      } });
    const q = r.quality || {};
    return h('tr', { dataset: { run: r.id, status: r.status } },
      h('td', {}, check),
      h('td', {}, `#${r.id}`),
      h('td', {}, h('a', { href: `#/runs/${r.id}`, class: 'run-link', dataset: { focusKey: `link-${r.id}` } }, r.name)),
      h('td', {}, statusBadge(r)),
      h('td', {}, r.affordance, r.detector === 'operator' ? h('span', { class: 'muted' }, ' (operator)') : null),
      h('td', { class: 'num' }, `${r.iteration} / ${r.iterations}`, r.bootstrapping ? h('span', { class: 'muted' }, ' bootstrap') : null),
      h('td', { class: 'num' }, `${r.samples.effect} / ${r.samples.no_effect}`),
      h('td', { class: 'num', title: `precision ${fmt(q.precision)}, recall ${fmt(q.recall)}` }, fmt(q.balanced_accuracy, 3)),
      h('td', {}, r.tags.map((t) => h('span', { class: 'tag' }, t))),
      h('td', { title: fmtTime(r.updated_at) }, fmtTime(r.updated_at)),
      h('td', { class: 'commands' }, commandButtons(this.app, r, (s) => this.upsert(s)),
        r.live ? null : h('button', { type: 'button', class: 'cmd cmd-delete', dataset: { cmd: 'delete', run: r.id, focusKey: `cmd-delete-${r.id}` },
          'aria-label': `delete run ${r.id}`, onclick: () => this.remove(r) }, 'delete')));
  }

  async remove(r) {
    const sure = await confirmDialog({
      title: `Delete run ${r.id}?`,
      text: `“${r.name}” and everything of it (samples, metrics, events, models) leave the store for good.`,
      ok: 'Delete', id: 'delete-dialog',
    });
    if (!sure) return;
    try {
      await api('DELETE', `/api/runs/${r.id}`);
      this.runs.delete(r.id);
      this.selected.delete(r.id);
      this.updateCompare();
      this.renderRows();
      this.app.notify(`run ${r.id} deleted`);
    } catch (err) {
      this.app.fail(err);
    }
  }

  updateCompare() {
    sessionStorage.setItem('affmap.compare', JSON.stringify([...this.selected]));
    this.compareButton.textContent = `Compare (${this.selected.size})`;
    this.compareButton.disabled = this.selected.size < 1;
  }
}

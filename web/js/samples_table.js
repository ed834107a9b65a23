// The samples of a run: iteration, label, source, correction, ground truth
// (diagnosis only), target; a row selects its sample (highlighted in the
// views); one click relabels it, after a confirmation.

import { allSamples, api } from './api.js';
import { fmt, h, keepFocus, replaceChildren } from './dom.js';
import { pageStatus } from './state.js';

const OTHER = { effect: 'no_effect', no_effect: 'effect' };
const SHOWN = { effect: 'effect', no_effect: 'no effect' };

export class SamplesTable {
  /**
   * @param app the page's context
   * @param {number} runId
   * @param {HTMLElement} root
   * @param {(sample|null) => void} onSelect
   * @param {(summary) => void} onRun called with the run's summary after a relabel
   */
  constructor(app, runId, root, onSelect, onRun) {
    this.app = app;
    this.runId = runId;
    this.onSelect = onSelect;
    this.onRun = onRun;
    this.samples = new Map(); // iteration → sample
    this.selected = null;
    this.loading = null;
    this.tbody = h('tbody');
    this.count = h('span', { class: 'muted' });
    this.dialog = this.buildDialog();
    replaceChildren(root,
      h('div', { class: 'panel-head' }, h('h2', {}, 'Samples'), this.count),
      h('div', { class: 'table-wrap samples-wrap' },
        h('table', { class: 'samples', id: 'samples-table' },
          h('thead', {}, h('tr', {}, ['It.', 'Label', 'Source', 'Truth', 'Target x, y, z (m)', 'Supervoxel', 'Outcome', 'Relabel'].map((t) => h('th', { scope: 'col' }, t)))),
          this.tbody)),
      this.dialog);
  }

  /** Loads the samples after the last one shown (all of them with `all`). */
  refresh(all = false) {
    if (this.loading) { this.again = this.again || (all ? 'all' : 'new'); return this.loading; }
    const from = all || !this.samples.size ? 1 : Math.max(...this.samples.keys()) + 1;
    this.loading = allSamples(this.runId, from).then((list) => {
      if (all) this.samples.clear();
      for (const s of list) this.samples.set(s.iteration, s);
      this.render();
    }).catch((err) => this.app.fail(err)).finally(() => {
      this.loading = null;
      if (this.again) { const a = this.again; this.again = null; this.refresh(a === 'all'); }
    });
    return this.loading;
  }

  render() {
    const rows = [...this.samples.values()].sort((a, b) => b.iteration - a.iteration);
    const corrected = rows.filter((s) => s.corrected).length;
    this.count.textContent = `${rows.length}${corrected ? `, ${corrected} corrected` : ''}`;
    pageStatus.samplesShown = rows.length;
    keepFocus(this.tbody, () => replaceChildren(this.tbody, rows.length ? rows.map((s) => this.row(s)) :
      h('tr', {}, h('td', { colspan: 8, class: 'empty' }, 'No sample yet.'))));
  }

  row(s) {
    const selected = this.selected === s.iteration;
    const select = () => {
      this.selected = selected ? null : s.iteration;
      this.render();
      this.onSelect(this.selected === null ? null : s);
    };
    const relabel = h('button', {
      type: 'button', class: 'relabel', dataset: { iteration: s.iteration, focusKey: `relabel-${s.iteration}` },
      'aria-label': `relabel the sample of iteration ${s.iteration} as ${SHOWN[OTHER[s.label]]}`,
      onclick: (e) => { e.stopPropagation(); this.confirm(s); },
    }, `→ ${SHOWN[OTHER[s.label]]}`);
    return h('tr', {
      class: `${selected ? 'selected' : ''} ${s.corrected ? 'corrected' : ''}`.trim(),
      dataset: { iteration: s.iteration, label: s.label, focusKey: `row-${s.iteration}` },
      tabindex: 0, 'aria-selected': String(selected),
      onclick: select,
      onkeydown: (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); select(); } },
    },
    h('td', { class: 'num' }, s.iteration),
    h('td', {}, h('span', { class: `label label-${s.label}` }, SHOWN[s.label] || s.label),
      s.corrected ? h('span', { class: 'corrected-mark', title: 'corrected by an operator' }, ' ✎ corrected') : null),
    h('td', {}, s.bootstrap ? `${s.source} (bootstrap)` : s.source),
    h('td', {}, s.truth === null || s.truth === undefined ? '—' : s.truth ? 'effect' : 'no effect'),
    h('td', { class: 'num' }, s.target ? s.target.map((v) => fmt(v, 2)).join(', ') : '—'),
    h('td', { class: 'num' }, s.segment ?? '—'),
    h('td', {}, s.outcome || ''),
    h('td', {}, relabel));
  }

  buildDialog() {
    this.dialogText = h('p');
    this.reason = h('input', { type: 'text', id: 'relabel-reason', placeholder: 'why (recorded with the correction)' });
    this.confirmButton = h('button', { type: 'submit', class: 'primary', id: 'relabel-confirm', value: 'confirm' }, 'Relabel');
    return h('dialog', { class: 'confirm', id: 'relabel-dialog', 'aria-labelledby': 'relabel-title' },
      h('form', { method: 'dialog' },
        h('h2', { id: 'relabel-title' }, 'Correct a label'),
        this.dialogText,
        h('label', { for: 'relabel-reason' }, 'Reason'), this.reason,
        h('div', { class: 'form-actions' },
          this.confirmButton,
          h('button', { type: 'submit', value: 'cancel', id: 'relabel-cancel' }, 'Cancel'))));
  }

  confirm(sample) {
    const to = OTHER[sample.label];
    this.dialogText.textContent = `Relabel the sample of iteration ${sample.iteration} from “${SHOWN[sample.label]}” to “${SHOWN[to]}”? The classifier is rebuilt from the corrected samples.`;
    this.reason.value = '';
    this.dialog.returnValue = '';
    this.dialog.onclose = () => {
      if (this.dialog.returnValue === 'confirm') this.relabel(sample, to, this.reason.value.trim());
    };
    this.dialog.showModal();
    this.confirmButton.focus();
  }

  async relabel(sample, label, reason) {
    try {
      const body = { label, who: this.app.who() };
      if (reason) body.reason = reason;
      const answer = await api('POST', `/api/runs/${this.runId}/samples/${sample.iteration}/label`, body);
      // The sample as the store now holds it (corrected, source operator).
      this.samples.set(sample.iteration, { ...sample, ...answer.sample });
      this.render();
      this.app.notify(`iteration ${sample.iteration} relabelled “${SHOWN[label]}”`);
      if (answer.run) this.onRun(answer.run);
    } catch (err) {
      this.app.fail(err);
    }
  }
}

// The event log of a run: who did what when, newest first.

import { fmtTime, h, replaceChildren } from './dom.js';
import { pageStatus } from './state.js';

export class EventLog {
  constructor(root) {
    this.events = new Map(); // id → event
    this.list = h('ol', { class: 'events', id: 'event-log', reversed: true });
    this.count = h('span', { class: 'muted' });
    replaceChildren(root, h('div', { class: 'panel-head' }, h('h2', {}, 'Events'), this.count),
      h('div', { class: 'events-wrap' }, this.list));
  }

  /** The id of the last event held (events_after on a resubscription). */
  lastId() { return this.events.size ? Math.max(...this.events.keys()) : 0; }

  add(events) {
    let added = 0;
    for (const e of events) {
      if (!this.events.has(e.id)) added += 1;
      this.events.set(e.id, e);
    }
    if (added) this.render();
  }

  render() {
    const events = [...this.events.values()].sort((a, b) => b.id - a.id).slice(0, 500);
    pageStatus.eventsShown = this.events.size;
    this.count.textContent = String(this.events.size);
    replaceChildren(this.list, events.map((e) => h('li', { dataset: { kind: e.kind, id: e.id } },
      h('time', { datetime: e.at }, fmtTime(e.at)),
      h('span', { class: 'origin' }, e.origin),
      h('span', { class: 'kind' }, e.kind),
      e.iteration !== null && e.iteration !== undefined ? h('span', { class: 'muted' }, `it. ${e.iteration}`) : null,
      h('span', { class: 'detail' }, describe(e)))));
  }
}

function describe(e) {
  const d = e.detail;
  if (d === null || d === undefined) return '';
  if (typeof d !== 'object') return String(d);
  if (e.kind === 'relabel') {
    return `sample of iteration ${d.sample_iteration}: ${labelName(d.old)} → ${labelName(d.new)}${d.reason ? ` (${d.reason})` : ''}`;
  }
  if (e.kind === 'not_learnt') {
    return `${d.outcome || 'not learnt'}${d.reason ? `: ${d.reason}` : ''}${d.segment !== undefined ? ` (supervoxel ${d.segment})` : ''}`;
  }
  if (d.from !== undefined && d.to !== undefined) return `${d.from} → ${d.to}${d.reason ? ` (${d.reason})` : ''}`;
  return Object.entries(d).map(([k, v]) => `${k}: ${typeof v === 'object' ? JSON.stringify(v) : v}`).join(', ');
}

/** A label as recorded in an event: "effect" / "no_effect", or 1 / 0. */
function labelName(v) {
  if (v === 1 || v === true || v === 'effect') return 'effect';
  if (v === 0 || v === false || v === 'no_effect') return 'no effect';
  return String(v);
}

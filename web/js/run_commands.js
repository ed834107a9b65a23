// Run statuses and the commands each takes (docs/api.md, "Runs").

import { api } from './api.js';
import { h } from './dom.js';

export const STATUSES = ['created', 'running', 'awaiting_label', 'paused', 'interrupted', 'stopped', 'failed', 'finished'];

const LABELS = {
  created: 'created', running: 'running', awaiting_label: 'awaiting label', paused: 'paused',
  interrupted: 'interrupted', stopped: 'stopped', failed: 'failed', finished: 'finished',
};

/** The commands a run in `summary`'s state takes now. */
export function commandsFor(summary) {
  const s = summary.status;
  const out = [];
  if (s === 'created') out.push('start');
  if (s === 'running' || s === 'awaiting_label') out.push('pause', 'stop');
  if (s === 'paused') out.push('resume', 'stop');
  if (['interrupted', 'stopped', 'failed'].includes(s) && summary.resumable !== false) out.push('resume');
  return out;
}

/** A status badge: "running", "running · pausing…", "failed: reason". */
export function statusBadge(summary) {
  const text = [LABELS[summary.status] || summary.status];
  if (summary.pending) text.push(`${summary.pending === 'stop' ? 'stopping' : 'pausing'}…`);
  return h('span', {
    class: `status status-${summary.status}`,
    title: summary.status_reason || null,
    dataset: { status: summary.status },
  }, text.join(' · '), summary.status === 'failed' && summary.status_reason ? `: ${summary.status_reason}` : null);
}

/** Buttons for the commands of a run; `onDone(summary)` gets the new summary. */
export function commandButtons(app, summary, onDone) {
  const pending = Boolean(summary.pending);
  return commandsFor(summary).map((cmd) => h('button', {
    class: `cmd cmd-${cmd}`,
    type: 'button',
    disabled: pending && (cmd === 'pause' || cmd === 'stop'),
    dataset: { cmd, run: summary.id, focusKey: `cmd-${cmd}-${summary.id}` },
    'aria-label': `${cmd} run ${summary.id}`,
    onclick: async (e) => {
      const button = e.currentTarget;
      button.disabled = true;
      try {
        const next = await api('POST', `/api/runs/${summary.id}/${cmd}`, { who: app.who() });
        app.notify(`run ${summary.id}: ${cmd} ${next && next.pending ? 'pending (after this iteration)' : 'done'}`);
        if (next && next.id !== undefined) onDone(next);
      } catch (err) {
        app.fail(err);
        button.disabled = false;
      }
    },
  }, cmd));
}

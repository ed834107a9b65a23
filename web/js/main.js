// Boot: token, connection, header, routes (#/runs, #/runs/ID, #/compare/ID,ID…).

import { api, ApiError, setToken } from './api.js';
import { Connection } from './connection.js';
import { h, replaceChildren } from './dom.js';
import { pageStatus, recordError } from './state.js';
import { RunsPage } from './runs_page.js';
import { RunPage } from './run_page.js';
import { ComparePage } from './compare_page.js';

const conn = new Connection();
let presets = null;

/** What every page gets: the connection, notices, the operator's name, presets. */
const app = {
  conn,
  notify,
  who: () => document.getElementById('operator').value.trim() || 'dashboard',
  async presets() {
    if (!presets) presets = (await api('GET', '/api/presets')).presets;
    return presets;
  },
  /** Shows an error of an API call (or any error) as a notice. */
  fail(err) { notify(err instanceof Error ? err.message : String(err), 'error'); },
  authFailed() { showAuth(); },
};

function notify(message, kind = 'info') {
  if (kind === 'error') recordError(message);
  const box = document.getElementById('notices');
  const close = h('button', { class: 'close', 'aria-label': 'Dismiss', onclick: () => note.remove() }, '×');
  const note = h('div', { class: `notice ${kind}`, role: kind === 'error' ? 'alert' : 'status' },
    h('span', {}, message), close);
  box.append(note);
  while (box.children.length > 4) box.firstElementChild.remove();
  if (kind !== 'error') setTimeout(() => note.remove(), 5000);
}

// --- token -----------------------------------------------------------------

function takeTokenFromAddress() {
  const params = new URLSearchParams(location.search);
  const t = params.get('token');
  if (t === null) return;
  // The server normally takes the token, sets its cookie and redirects; a page
  // still holding it in its address keeps it in memory only.
  setToken(t);
  params.delete('token');
  const rest = params.toString();
  history.replaceState(null, '', location.pathname + (rest ? '?' + rest : '') + location.hash);
}

function showAuth() {
  const box = document.getElementById('auth');
  const input = h('input', { type: 'password', id: 'token-input', autocomplete: 'off', 'aria-label': 'Access token' });
  const form = h('form', {
    class: 'token-form',
    onsubmit: (e) => {
      e.preventDefault();
      if (!input.value.trim()) return;
      location.href = `/?token=${encodeURIComponent(input.value.trim())}${location.hash}`;
    },
  }, input, h('button', { type: 'submit' }, 'Use this token'));
  replaceChildren(box,
    h('h2', { id: 'auth-title' }, 'The access token is missing or wrong'),
    h('p', {}, 'The server refused this page (401). Open the address that ',
      h('code', {}, 'affmap serve'), ' printed (it ends in ', h('code', {}, '?token=…'),
      '), or paste the token here:'),
    form);
  box.hidden = false;
  recordError('401: the access token is missing or wrong');
  pageStatus.connection = 'unauthorized';
  input.focus();
}

// --- header ----------------------------------------------------------------

function showConnection({ state, text }) {
  const el = document.getElementById('connection');
  el.dataset.state = state;
  el.querySelector('.text').textContent = text;
  if (state === 'unauthorized') showAuth();
}

function setUpOperator() {
  const input = document.getElementById('operator');
  input.value = localStorage.getItem('affmap.operator') || '';
  input.addEventListener('change', () => localStorage.setItem('affmap.operator', input.value.trim()));
}

// --- routes ----------------------------------------------------------------

let current = null;

function route() {
  if (current) current.destroy();
  conn.unsubscribeAll();
  const root = document.getElementById('page');
  root.replaceChildren();
  const hash = location.hash || '#/runs';
  pageStatus.route = hash;
  let m;
  if ((m = hash.match(/^#\/runs\/(\d+)$/))) {
    pageStatus.runId = Number(m[1]);
    current = new RunPage(app, root, Number(m[1]));
  } else if ((m = hash.match(/^#\/compare\/([\d,]+)$/))) {
    pageStatus.runId = null;
    current = new ComparePage(app, root, m[1].split(',').filter(Boolean).map(Number));
  } else {
    pageStatus.runId = null;
    current = new RunsPage(app, root);
  }
  document.querySelectorAll('.topbar nav a').forEach((a) =>
    a.setAttribute('aria-current', hash.startsWith(a.getAttribute('href')) ? 'page' : 'false'));
}

async function boot() {
  takeTokenFromAddress();
  let rejected = false;
  if (location.hash === '#token-rejected') {
    // The server's answer to a wrong ?token=: it set no cookie.
    rejected = true;
    history.replaceState(null, '', `${location.pathname}#/runs`);
  }
  setUpOperator();
  conn.addEventListener('state', (e) => showConnection(e.detail));
  window.addEventListener('hashchange', route);
  window.addEventListener('unhandledrejection', (e) => recordError(`unhandled: ${e.reason && e.reason.message || e.reason}`));
  try {
    await api('GET', '/api/health');
  } catch (err) {
    if (err instanceof ApiError && err.status === 401) {
      showConnection({ state: 'unauthorized', text: 'token missing or wrong' });
      return;
    }
    notify(err.message, 'error');
  }
  if (rejected) notify('The token in the address was rejected; the page uses the one it already had.', 'info');
  conn.connect();
  route();
}

boot();

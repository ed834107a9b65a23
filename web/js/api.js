// The HTTP/JSON API of `affmap serve` (docs/api.md). The token reaches the
// server as the cookie it set when the page was opened with ?token=, or, when
// the page itself was handed the token, as a Bearer header.

let token = null;

/** Sets the token the page presents itself (null: rely on the cookie). */
export function setToken(value) { token = value || null; }
/** The token the page holds, or null when the cookie carries it. */
export function getToken() { return token; }

/** An answer of the API other than 2xx, with its status and JSON body. */
export class ApiError extends Error {
  constructor(status, body, method, path) {
    super(describe(status, body, method, path));
    this.name = 'ApiError';
    this.status = status;
    this.body = body;
    /** `detail.field` of a 400, e.g. "config.classifier.alpha", or null. */
    this.field = body && body.detail && typeof body.detail === 'object' ? body.detail.field || null : null;
    this.fieldMessage = this.field ? body.detail.message || '' : '';
  }
}

function describe(status, body, method, path) {
  if (status === 0) return `${method} ${path}: the server cannot be reached`;
  let text = `${method} ${path}: ${status}`;
  if (body && body.error) text += ` ${body.error}`;
  const d = body && body.detail;
  if (typeof d === 'string' && d) text += `: ${d}`;
  else if (d && typeof d === 'object') {
    text += d.field ? `: ${d.field}: ${d.message || ''}` : `: ${JSON.stringify(d)}`;
  }
  return text;
}

/**
 * Calls the API; resolves with the parsed JSON body (or null for none),
 * rejects with an ApiError (status 0 when the server cannot be reached).
 */
export async function api(method, path, body) {
  const headers = { Accept: 'application/json' };
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  if (token) headers.Authorization = `Bearer ${token}`;
  let response;
  try {
    response = await fetch(path, {
      method, headers, credentials: 'same-origin', cache: 'no-store',
      body: body === undefined ? undefined : JSON.stringify(body),
    });
  } catch (err) {
    throw new ApiError(0, { error: 'network', detail: String(err.message || err) }, method, path);
  }
  const type = response.headers.get('Content-Type') || '';
  let parsed = null;
  if (type.includes('json')) {
    try { parsed = await response.json(); } catch { parsed = null; }
  } else if (!response.ok) {
    parsed = { error: response.statusText, detail: (await response.text()).slice(0, 300) };
  }
  if (!response.ok) throw new ApiError(response.status, parsed, method, path);
  return parsed;
}

/** Every sample of a run, following `next` page by page from `from`. */
export async function allSamples(runId, from = 1) {
  const samples = [];
  let next = from;
  while (next !== null && next !== undefined) {
    const page = await api('GET', `/api/runs/${runId}/samples?from=${next}&limit=1000`);
    samples.push(...page.samples);
    next = page.next;
  }
  return samples;
}

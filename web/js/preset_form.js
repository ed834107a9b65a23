// The "new run" form: generated from a preset's full config (GET
// /api/presets), it sends only what the operator changed, merged into the
// preset by the server (POST /api/runs), and shows the server's validation
// message next to the field it names.

import { api, ApiError } from './api.js';
import { h, replaceChildren } from './dom.js';

/** "config.a.b[2]" for a key path. */
function pathName(parts) {
  return parts.reduce((acc, p) => (typeof p === 'number' ? `${acc}[${p}]` : acc ? `${acc}.${p}` : p), '');
}

/** A stored single-precision value as typed (0.05, not 0.05000000074505806). */
function shown(v) { return Number.isInteger(v) ? v : Number(v.toPrecision(7)); }

function humanKey(key) { return String(key).replace(/_/g, ' '); }

export class CreateRunForm {
  /**
   * @param app the page's context
   * @param {HTMLElement} root where the form goes
   * @param {(summary) => void} onCreated called with the new run's summary
   * @param {() => Array} runs the runs known to the page (for requirements)
   */
  constructor(app, root, onCreated, runs) {
    this.app = app;
    this.root = root;
    this.onCreated = onCreated;
    this.runs = runs;
    this.inputs = new Map(); // path → {input, original, kind}
    this.render();
  }

  async render() {
    let presets;
    try {
      presets = await this.app.presets();
    } catch (err) {
      replaceChildren(this.root, h('p', { class: 'error' }, `Presets cannot be loaded: ${err.message}`));
      return;
    }
    if (!presets.length) {
      replaceChildren(this.root, h('p', {}, 'The server has no experiment presets.'));
      return;
    }
    this.presets = presets;
    this.presetSelect = h('select', { id: 'new-preset', name: 'preset', onchange: () => this.showPreset() },
      presets.map((p) => h('option', { value: p.name }, `${p.name} (${p.affordance})`)));
    this.nameInput = h('input', { id: 'new-name', name: 'name', type: 'text', placeholder: 'the config\'s name', maxlength: 200 });
    this.tagsInput = h('input', { id: 'new-tags', name: 'tags', type: 'text', placeholder: 'rep1, kitchen' });
    this.notesInput = h('textarea', { id: 'new-notes', name: 'notes', rows: 2 });
    this.startInput = h('input', { id: 'new-start', name: 'start', type: 'checkbox', checked: true });
    this.fields = h('div', { class: 'config-fields' });
    this.message = h('p', { class: 'form-message', role: 'alert' });
    this.form = h('form', { class: 'create-run', novalidate: true, onsubmit: (e) => { e.preventDefault(); this.submit(); } },
      h('div', { class: 'form-row' },
        h('label', { for: 'new-preset' }, 'Preset'), this.presetSelect,
        h('label', { for: 'new-name' }, 'Name'), this.nameInput),
      h('div', { class: 'form-row' },
        h('label', { for: 'new-tags' }, 'Tags'), this.tagsInput,
        h('label', { class: 'inline' }, this.startInput, ' start at once')),
      h('div', { class: 'form-row' }, h('label', { for: 'new-notes' }, 'Notes'), this.notesInput),
      this.fields, this.message,
      h('div', { class: 'form-actions' },
        h('button', { type: 'submit', class: 'primary', id: 'create-run' }, 'Create run'),
        h('button', { type: 'button', onclick: () => this.showPreset() }, 'Reset to preset')));
    replaceChildren(this.root, this.form);
    if (presets.some((p) => p.name === 'push')) this.presetSelect.value = 'push';
    this.showPreset();
  }

  preset() { return this.presets.find((p) => p.name === this.presetSelect.value); }

  showPreset() {
    const preset = this.preset();
    this.inputs.clear();
    this.message.textContent = '';
    const requirements = (preset.requires || []).map((name) => this.requirementField(name));
    replaceChildren(this.fields,
      requirements.length ? h('fieldset', {}, h('legend', {}, 'Required models'), requirements) : null,
      this.objectFields(preset.config, ['config'], 0));
  }

  requirementField(affordance) {
    const candidates = this.runs().filter((r) => r.affordance === affordance && r.iteration > 0);
    const path = `config.requirements.${affordance}.run`;
    const select = h('select', { id: `req-${affordance}`, dataset: { path } },
      h('option', { value: '' }, `— a run of ${affordance} —`),
      candidates.map((r) => h('option', { value: r.id }, `#${r.id} ${r.name} (${r.iteration} it.)`)));
    const error = h('span', { class: 'field-error' });
    this.inputs.set(path, { input: select, original: '', kind: 'requirement', error, affordance });
    return h('div', { class: 'field' }, h('label', { for: select.id }, `${affordance} model from`), select, error);
  }

  objectFields(obj, parts, depth) {
    const groups = [];
    const leaves = [];
    for (const [key, value] of Object.entries(obj)) {
      const sub = [...parts, key];
      if (value && typeof value === 'object' && !Array.isArray(value)) {
        groups.push(h('fieldset', { class: `depth-${depth}` },
          h('legend', {}, humanKey(key)), this.objectFields(value, sub, depth + 1)));
      } else {
        leaves.push(this.leafField(key, value, sub));
      }
    }
    // The top level's own values (name, iterations, seed) come first, together.
    if (depth === 0 && leaves.length) return [h('fieldset', { class: 'depth-0' }, h('legend', {}, 'run'), leaves), ...groups];
    return [...leaves, ...groups];
  }

  leafField(key, value, parts) {
    const path = pathName(parts);
    const id = `f-${path.replace(/[^a-zA-Z0-9]+/g, '-')}`;
    const error = h('span', { class: 'field-error', id: `${id}-error` });
    let control;
    if (Array.isArray(value) && value.length <= 4 && value.every((v) => typeof v === 'number')) {
      control = h('span', { class: 'vector' }, value.map(shown).map((v, i) => {
        const input = h('input', { type: 'number', step: 'any', value: String(v), id: i ? null : id,
          'aria-label': `${path}[${i}]`, dataset: { path: `${path}[${i}]` } });
        this.inputs.set(`${path}[${i}]`, { input, original: v, kind: 'number', error, parent: path });
        return input;
      }));
    } else {
      let input;
      let kind;
      if (typeof value === 'boolean') {
        input = h('input', { type: 'checkbox', id, checked: value }); kind = 'boolean';
      } else if (typeof value === 'number') {
        value = shown(value);
        input = h('input', { type: 'number', step: 'any', id, value: String(value) }); kind = 'number';
      } else if (typeof value === 'string') {
        input = h('input', { type: 'text', id, value }); kind = 'string';
      } else {
        input = h('input', { type: 'text', id, class: 'json', value: JSON.stringify(value) }); kind = 'json';
      }
      input.dataset.path = path;
      input.setAttribute('aria-describedby', error.id);
      this.inputs.set(path, { input, original: value, kind, error });
      control = input;
    }
    return h('div', { class: 'field' }, h('label', { for: id }, humanKey(key)), control, error);
  }

  /** The changed values as a config object to merge, or throws naming the field. */
  changes() {
    const config = {};
    const set = (parts, v) => {
      let o = config;
      for (const p of parts.slice(0, -1)) o = o[p] ??= {};
      o[parts[parts.length - 1]] = v;
    };
    const vectors = new Map();
    for (const [path, f] of this.inputs) {
      let value;
      if (f.kind === 'requirement') {
        if (!f.input.value) continue;
        set(['requirements', f.affordance, 'run'], Number(f.input.value));
        continue;
      }
      if (f.kind === 'boolean') value = f.input.checked;
      else if (f.kind === 'number') {
        if (f.input.value.trim() === '' || !Number.isFinite(Number(f.input.value))) {
          throw new FieldError(path, 'expected a number');
        }
        value = Number(f.input.value);
      } else if (f.kind === 'string') value = f.input.value;
      else {
        try { value = JSON.parse(f.input.value); } catch { throw new FieldError(path, 'expected JSON'); }
      }
      if (f.parent) {
        const v = vectors.get(f.parent) || { changed: false, values: [] };
        v.values.push(value);
        v.changed ||= value !== f.original;
        vectors.set(f.parent, v);
        continue;
      }
      if (JSON.stringify(value) !== JSON.stringify(f.original)) set(path.split('.').slice(1), value);
    }
    for (const [path, v] of vectors) if (v.changed) set(path.split('.').slice(1), v.values);
    return config;
  }

  clearErrors() {
    this.message.textContent = '';
    for (const f of this.inputs.values()) {
      f.error.textContent = '';
      f.input.removeAttribute('aria-invalid');
    }
  }

  /**
   * The input a config message is about: the server names the field
   * "config" and the key path in its message ("classifier: cmm option alpha
   * must be …"): the leading "key:" parts name the group, then the first
   * key of that group the message mentions.
   */
  configInput(message) {
    let group = 'config';
    const parts = message.split(': ');
    for (const part of parts.slice(0, -1)) {
      if (!/^[a-z_][a-z0-9_]*$/i.test(part)) break;
      group = `${group}.${part}`;
    }
    const words = new Set(parts[parts.length - 1].split(/[^a-z0-9_]+/i));
    for (const path of this.inputs.keys()) {
      if (!path.startsWith(`${group}.`)) continue;
      const key = path.slice(group.length + 1).split(/[.[]/)[0];
      if (words.has(key) && !path.slice(group.length + 1 + key.length).includes('.')) return path;
    }
    return null;
  }

  showFieldError(field, message) {
    // A full path ("tags[1]", "config.requirements.push.run") names its
    // input; "config" alone is narrowed by its message; otherwise the longest
    // known prefix, then the form's message.
    let path = field === 'config' ? this.configInput(message) || field : field;
    while (path && !this.inputs.has(path) && !this.inputs.has(`${path}[0]`)) {
      const shorter = path.replace(/(\.[^.[\]]*|\[\d+\])$/, '');
      path = shorter === path ? '' : shorter;
    }
    const f = path ? this.inputs.get(path) || this.inputs.get(`${path}[0]`) : null;
    const text = `${field}: ${message}`;
    this.message.textContent = text;
    if (f) {
      f.error.textContent = message;
      f.input.setAttribute('aria-invalid', 'true');
      f.input.focus();
    } else {
      const fixed = { name: this.nameInput, tags: this.tagsInput, notes: this.notesInput };
      const key = Object.keys(fixed).find((k) => field === k || field.startsWith(`${k}[`));
      if (key) { fixed[key].setAttribute('aria-invalid', 'true'); fixed[key].focus(); }
    }
  }

  async submit() {
    this.clearErrors();
    let config;
    try {
      config = this.changes();
    } catch (err) {
      if (err instanceof FieldError) { this.showFieldError(err.field, err.message); return; }
      throw err;
    }
    const body = {
      preset: this.preset().name,
      config,
      tags: this.tagsInput.value.split(',').map((t) => t.trim()).filter(Boolean),
      notes: this.notesInput.value,
      start: this.startInput.checked,
    };
    if (this.nameInput.value.trim()) body.name = this.nameInput.value.trim();
    const button = this.form.querySelector('#create-run');
    button.disabled = true;
    try {
      const summary = await api('POST', '/api/runs', body);
      this.app.notify(`run ${summary.id} "${summary.name}" created${body.start ? ' and started' : ''}`);
      this.onCreated(summary);
    } catch (err) {
      if (err instanceof ApiError && err.status === 400 && err.field) {
        this.showFieldError(err.field, err.fieldMessage);
      } else {
        this.message.textContent = err.message;
        this.app.fail(err);
      }
    } finally {
      button.disabled = false;
    }
  }
}

class FieldError extends Error {
  constructor(field, message) { super(message); this.field = field; }
}

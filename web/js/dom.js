// Small DOM helpers shared by the pages.

/**
 * Creates an element: h('button', {class: 'x', onclick: f}, 'text', child).
 * Attributes starting with "on" become listeners; `false`/null/undefined
 * attributes are left out; children may be strings, nodes, arrays or null.
 */
export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === false || value === null || value === undefined) continue;
    if (key.startsWith('on') && typeof value === 'function') {
      el.addEventListener(key.slice(2), value);
    } else if (key === 'dataset') {
      Object.assign(el.dataset, value);
    } else if (key === 'value' || key === 'checked') {
      el[key] = value;
    } else {
      el.setAttribute(key, value === true ? '' : String(value));
    }
  }
  append(el, children);
  return el;
}

function append(el, children) {
  for (const child of children) {
    if (child === null || child === undefined || child === false) continue;
    if (Array.isArray(child)) append(el, child);
    else el.append(child instanceof Node ? child : String(child));
  }
}

/** Replaces every child of `el`. */
export function replaceChildren(el, ...children) {
  el.replaceChildren();
  append(el, children);
}

/** A number shown with `digits` decimals, or "—" when it is null/undefined. */
export function fmt(value, digits = 2) {
  return value === null || value === undefined || Number.isNaN(value) ? '—' : Number(value).toFixed(digits);
}

/** An ISO time shown in local time ("—" when absent). */
export function fmtTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString();
}

/** True when a key press lands in a text field (shortcuts then stay out). */
export function typingIn(event) {
  const t = event.target;
  return t instanceof HTMLElement &&
    (t.isContentEditable || /^(INPUT|TEXTAREA|SELECT)$/.test(t.tagName));
}

/**
 * Runs `render` (which rebuilds `container`) and gives the focus back to the
 * element with the same data-focus-key, so that keyboard users keep their
 * place when live updates redraw a table or a toolbar.
 */
export function keepFocus(container, render) {
  const active = document.activeElement;
  const key = active && container.contains(active) ? active.dataset.focusKey : null;
  render();
  if (key) container.querySelector(`[data-focus-key="${CSS.escape(key)}"]`)?.focus();
}

/**
 * Asks for a confirmation in a modal dialog (Escape or Cancel: no).
 * @returns {Promise<boolean>}
 */
export function confirmDialog({ title, text, ok = 'OK', id = 'confirm-dialog' }) {
  return new Promise((resolve) => {
    const okButton = h('button', { type: 'submit', class: 'primary', value: 'ok', id: `${id}-ok` }, ok);
    const dialog = h('dialog', { class: 'confirm', id, 'aria-labelledby': `${id}-title` },
      h('form', { method: 'dialog' },
        h('h2', { id: `${id}-title` }, title),
        h('p', {}, text),
        h('div', { class: 'form-actions' }, okButton,
          h('button', { type: 'submit', value: 'cancel', id: `${id}-cancel` }, 'Cancel'))));
    dialog.addEventListener('close', () => {
      dialog.remove();
      resolve(dialog.returnValue === 'ok');
    });
    document.body.append(dialog);
    dialog.showModal();
    okButton.focus();
  });
}

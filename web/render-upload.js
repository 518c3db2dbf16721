/*
 * render-upload.js: the upload form: its printer and mesh choices (printers.list, the mesh
 * profiles), its button and its progress and outcome (state.upload).
 */
import { el, setText, show, setClass, setAttr } from './dom-helpers.js';
import { dom } from './page-dom.js';

// A <select>'s options, replaced only when they change, keeping the choice where it can.
function syncOptions(select, options) {
  const sig = JSON.stringify(options);
  if (select.dataset.sig === sig) return;
  const previous = select.value;
  select.dataset.sig = sig;
  select.replaceChildren(...options.map((o) => el('option', { value: o.value, title: o.title || null }, o.label)));
  if (options.some((o) => o.value === previous)) select.value = previous;
}

function meshLabel(p) {
  return p.description && p.description !== p.name ? p.description + ' (' + p.name + ')' : p.name;
}

export function renderUpload(s) {
  const printers = s.printers.map((n) => ({ value: n, label: n }));
  syncOptions(dom.uploadPrinter, printers.length ? printers : [{ value: '', label: 'no printers' }]);
  const meshes = [{ value: '', label: 'printer’s default' }].concat(
    (s.profiles.mesh || []).map((p) => ({ value: p.name, label: meshLabel(p), title: p.name }))
  );
  syncOptions(dom.uploadMesh, meshes);
  const u = s.upload;
  dom.uploadSubmit.disabled = u.busy || !printers.length;
  setText(dom.uploadSubmit, u.busy ? 'Uploading…' : 'Upload');
  show(dom.uploadProgress, u.busy);
  if (u.busy) {
    if (u.progress === null) dom.uploadProgress.removeAttribute('value');
    else setAttr(dom.uploadProgress, 'value', String(Math.round(u.progress * 100)));
  }
  let text = u.message || '';
  if (u.busy) text = u.progress === null ? 'Uploading…' : 'Uploading… ' + Math.round(u.progress * 100) + ' %';
  setText(dom.uploadStatus, text);
  setClass(dom.uploadStatus, 'is-error', !u.busy && u.error);
}

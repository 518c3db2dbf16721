/*
 * upload.js: the upload form's file to POST /api/files/local (OctoPrint's upload, with the
 * session's CSRF token), with its progress and outcome in state.upload.
 */
import { state, update } from './state.js';
import { refreshJobs } from './sync.js';
import { toLogin } from './session.js';
import { dom } from './page-dom.js';

const UPLOAD_EXTENSIONS = ['.yaml', '.yml', '.stl', '.3mf', '.obj', '.gcode'];

function uploadFailed(message) {
  return { busy: false, progress: null, error: true, message: message };
}

// Why the file cannot be uploaded, or null.
function refusal(file) {
  if (!file) return 'Choose a file first.';
  const lower = file.name.toLowerCase();
  if (!UPLOAD_EXTENSIONS.some((x) => lower.endsWith(x))) return file.name + ': not a ' + UPLOAD_EXTENSIONS.join(', ') + ' file';
  return null;
}

function uploadForm(file) {
  const form = new FormData();
  form.append('file', file, file.name);
  form.append('print', dom.uploadPrint.checked ? 'true' : 'false');
  form.append('printer', dom.uploadPrinter.value);
  if (dom.uploadMesh.value) form.append('mesh', dom.uploadMesh.value);
  return form;
}

// zipfabd's answer to the upload, into state.upload.
function uploadAnswered(xhr, file) {
  let data = null;
  try {
    data = JSON.parse(xhr.responseText);
  } catch (_) {
    data = null;
  }
  if (xhr.status === 201 || (xhr.status >= 200 && xhr.status < 300)) {
    const job = data && data.zipfab && data.zipfab.job;
    const stored = data && data.files && data.files.local && data.files.local.name;
    state.upload = {
      busy: false,
      progress: null,
      error: false,
      message: 'Uploaded ' + (stored || file.name) + (job ? ': job #' + job.id + ' ' + (job.name || '') + ' (' + job.status + ')' : ''),
    };
    dom.uploadFile.value = '';
    refreshJobs();
  } else if (xhr.status === 401) {
    state.upload = uploadFailed('the session ended: log in again');
    toLogin('The session ended: log in again.');
  } else {
    const why = data && typeof data.error === 'string' ? data.error : 'HTTP ' + xhr.status;
    state.upload = uploadFailed('Upload failed: ' + why);
  }
  update();
}

export function upload() {
  const file = dom.uploadFile.files && dom.uploadFile.files[0];
  const refused = refusal(file);
  if (refused) {
    state.upload = { busy: false, progress: null, message: refused, error: true };
    update();
    return;
  }
  const form = uploadForm(file);
  const xhr = new XMLHttpRequest();
  xhr.open('POST', 'api/files/local');
  xhr.setRequestHeader('X-CSRF-Token', state.session.csrf || '');
  xhr.responseType = 'text';
  xhr.upload.addEventListener('progress', (ev) => {
    state.upload.progress = ev.lengthComputable && ev.total > 0 ? ev.loaded / ev.total : null;
    update();
  });
  xhr.addEventListener('load', () => uploadAnswered(xhr, file));
  const failed = (why) => () => {
    state.upload = uploadFailed('Upload failed: ' + why);
    update();
  };
  xhr.addEventListener('error', failed('network error'));
  xhr.addEventListener('abort', failed('aborted'));
  state.upload = { busy: true, progress: 0, message: null, error: false };
  update();
  xhr.send(form);
}

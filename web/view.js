/*
 * view.js: the page's view model: what a printer's card, its pause banner and its layer
 * preview show, worked out from the state alone. Pure functions, no DOM (previewOf reads the
 * parsed G-code through window.GcodeLayers, gcode-layers.js).
 */
import { num, fileUrl, durationText, temperatureText } from './format.js';
import { eventDetails } from './journal-text.js';

const DEFAULT_BED = { width: 250, depth: 210 };
export const ENDED = new Set(['done', 'cancelled', 'failed', 'interrupted']);
export const CONFIRM_LABELS = {
  'mesh-placed': 'Mesh placed',
  'bed-cleared': 'Bed cleared',
  resume: 'Resume',
};

export function confirmationOf(job) {
  if (!job) return null;
  if (Object.prototype.hasOwnProperty.call(job, 'confirm')) return job.confirm || null;
  if (job.status === 'awaiting-bed-clear') return 'bed-cleared';
  if (job.status !== 'paused') return null;
  return job.pause_reason === 'mesh' ? 'mesh-placed' : 'resume';
}

export function bedOf(status) {
  const b = status && (status.bed_size_mm || status.bed_mm);
  if (Array.isArray(b) && b.length >= 2 && b[0] > 0 && b[1] > 0) return { width: b[0], depth: b[1] };
  if (b && typeof b === 'object') {
    const w = num(b.x) || num(b.width) || num(b.width_mm);
    const d = num(b.y) || num(b.depth) || num(b.depth_mm);
    if (w > 0 && d > 0) return { width: w, depth: d };
  }
  return DEFAULT_BED;
}

// The layout artifact for a plate: one naming the plate if there are several, else the first.
export function layoutOf(detail, plate) {
  const layouts = ((detail && detail.artifacts) || []).filter((a) => a && a.role === 'layout' && a.file);
  if (!layouts.length) return null;
  const re = new RegExp('plate[-_ ]?0*' + plate + '(?!\\d)', 'i');
  return layouts.find((a) => re.test(a.file)) || layouts[0];
}

// The banner's kicker, title and what to do, for a confirmation of a job at a plate.
function bannerWords(job, confirm, plate, plates) {
  if (confirm === 'mesh-placed') {
    return {
      kicker: 'Mesh pause · plate ' + plate + (plates > 1 ? ' of ' + plates : ''),
      title: 'Lay the mesh',
      todo: 'Lay the ' + (job.mesh || 'mesh') + ' over plate ' + plate + ' and pull it taut. Keep it clear of the nozzle’s path to the part.',
    };
  }
  if (confirm === 'bed-cleared') {
    return {
      kicker: plate > 1 ? 'Plate ' + (plate - 1) + ' done' : 'Before plate 1',
      title: 'Clear the bed',
      todo: plate > 1
        ? 'Take the print off and check the bed is clean for plate ' + plate + ' of ' + plates + '.'
        : 'Take any print off and check the bed is clean before plate 1' + (plates > 1 ? ' of ' + plates : '') + '.',
    };
  }
  const reason = job.pause_reason;
  const kicker = 'Paused' + (reason ? ' · ' + reason : '');
  if (reason === 'printer-not-responding') {
    return { kicker, title: 'Printer not responding', todo: 'No reply from the printer. Check its cable and power; nothing was lost. Resume once it answers.' };
  }
  if (reason === 'stray-command') {
    return { kicker, title: 'Look at the part', todo: 'The printer ran a line zipfab did not number: a move may have run out of order. A blob you can pick off: resume. A shifted or torn layer: cancel.' };
  }
  return { kicker, title: 'Paused', todo: 'Paused by an operator or the firmware. Resume when ready.' };
}

// What a printer's pause banner shows, or null when the printer waits for no confirmation.
export function bannerOf(s, name) {
  const st = s.status[name];
  const job = st && st.job;
  if (!job) return null;
  const confirm = confirmationOf(job);
  const waiting = job.status === 'paused' || job.status === 'awaiting-bed-clear' || st.state === 'awaiting-bed-clear';
  if (!confirm || !waiting) return null;
  const plate = Math.max(1, job.plate || 1);
  const plates = Math.max(1, job.plates || 1);
  const words = bannerWords(job, confirm, plate, plates);
  const b = {
    job: job.id,
    confirm: confirm,
    kicker: words.kicker,
    title: words.title,
    todo: words.todo,
    message: job.pause_message || job.message || '',
    attention: job.attention || null,
    recover: null,
    layout: null,
    label: CONFIRM_LABELS[confirm] || confirm,
  };
  if (b.message === b.todo) b.message = '';
  if (b.attention) {
    // Heaters off: reheat or rehome; a lost position: rehome only (the "paused" event says
    // which; without it both are offered and zipfabd refuses the wrong one).
    const info = s.attention[job.id] || {};
    b.recover = info.position_lost ? ['rehome'] : ['reheat', 'rehome'];
    b.title = 'Needs attention';
  }
  // The layout shows where the mesh (or the next plate's parts) go; not for other pauses.
  const detail = s.jobDetails[job.id];
  const layout = confirm !== 'resume' ? layoutOf(detail, plate) : null;
  if (layout) {
    const url = fileUrl(job.id, layout.file);
    if (!s.brokenImages[url]) b.layout = { url: url, description: layout.description || 'Layout', file: layout.file };
  }
  return b;
}

export function gcodeKey(jobId, plate) {
  return jobId + '/' + plate;
}

// A printer's preview options (the layer shown, null: follow live; the toggles), with defaults.
export function previewOptionsOf(s, name) {
  return Object.assign({ layer: null, travels: false, features: false, zoom: true }, s.preview[name]);
}

// What the layer preview of a printer needs, or null when it shows none.
export function previewOf(s, name) {
  const st = s.status[name];
  const job = st && st.job;
  if (!job || (job.status !== 'printing' && job.status !== 'paused')) return null;
  const plate = Math.max(1, job.plate || 1);
  const detail = s.jobDetails[job.id];
  const plateInfo = detail && Array.isArray(detail.plates) ? detail.plates[plate - 1] || detail.plates.find((p) => p.number === plate) : null;
  const p = previewOptionsOf(s, name);
  const out = {
    key: null,
    status: 'waiting',
    error: null,
    model: null,
    layers: 0,
    current: -1,
    index: -1,
    follow: p.layer === null,
    travels: p.travels,
    features: p.features,
    zoom: p.zoom,
    bed: bedOf(st),
    jobLayers: job.layers || 0,
  };
  if (!detail) return out;
  if (!plateInfo || !plateInfo.gcode) {
    out.status = 'none';
    return out;
  }
  out.key = gcodeKey(job.id, plate);
  const g = s.gcode[out.key];
  if (!g || g.status === 'loading') {
    out.status = 'loading';
    return out;
  }
  if (g.status === 'error') {
    out.status = 'error';
    out.error = g.error;
    return out;
  }
  const model = g.model;
  out.status = 'ready';
  out.model = model;
  out.layers = model.layers.length;
  const G = window.GcodeLayers;
  out.current = Math.max(model.layers.length ? 0 : -1, G.layerIndexOfNumber(model, num(job.layer) === null ? -1 : job.layer));
  out.index = p.layer === null ? out.current : Math.max(0, Math.min(out.layers - 1, p.layer));
  if (out.index === out.current) out.follow = true;
  return out;
}

export function printerStateText(st) {
  if (!st) return 'unknown';
  const job = st.job;
  let text = st.state || 'unknown';
  if (job && job.status === 'paused' && job.pause_reason) text += ' · ' + job.pause_reason;
  return text;
}

export function connectionText(s) {
  switch (s.connection.status) {
    case 'open':
      return 'live';
    case 'connecting':
      return 'connecting…';
    case 'reconnecting':
      return 'reconnecting…';
    default:
      return 'offline';
  }
}

// window.zipfab.view: the view model's functions, for tests and harnesses.
export const view = { bannerOf, previewOf, confirmationOf, layoutOf, bedOf, fileUrl, durationText, eventDetails, temperatureText };

/*
 * sync.js: the state kept in step with zipfabd: what it tells (notify.status, notify.event),
 * what the page loads on a (re)connect (printers, their status, jobs, mesh profiles), and
 * what effects() fetches when the state needs it (a printer's job with its plates and
 * artifacts, the G-code of the plate it prints, a job's journal).
 */
import { num, fileUrl } from './format.js';
import { state, update, pushError } from './state.js';
import { disarmPrinter } from './confirm.js';
import { net, rpc, call, settleReply } from './net.js';
import { ENDED, confirmationOf, previewOf } from './view.js';

// What the page does after the socket opened: subscribe, then load what it shows.
export async function initialLoad() {
  await call('events.subscribe', {});
  const list = await call('printers.list', {});
  const printers = (list && list.printers) || [];
  state.printers = printers.map((p) => p.name);
  state.printerInfo = {};
  for (const p of printers) state.printerInfo[p.name] = p;
  for (const n of Object.keys(state.status)) if (!state.printers.includes(n)) delete state.status[n];
  update();
  await Promise.all(printers.map((p) => call('printer.status', { printer: p.name }).then(setStatus, () => {})));
  refreshJobs();
  rpc('profiles.list', { kind: 'mesh' }).then(
    (r) => {
      state.profiles.mesh = (r && r.profiles) || [];
      update();
    },
    (err) => {
      if (err.code !== -32601) pushError('mesh profiles: ' + err.message);
    }
  );
  // What was shown before the socket dropped may be out of date: fetch it again, and keep
  // showing the old copy until the new one is there.
  for (const id of Object.keys(state.jobDetails)) {
    rpc('job.get', { job: Number(id) }).then(
      (detail) => {
        state.jobDetails[id] = detail;
        update();
      },
      () => {}
    );
  }
  if (state.selectedJob !== null) loadJournal(state.selectedJob);
  update();
}

// One message from the WebSocket: an answer, a notification, or an error.
export function onMessage(msg) {
  if (settleReply(msg)) return;
  if (msg && msg.method === 'notify.status' && msg.params) {
    setStatus(msg.params);
    return;
  }
  if (msg && msg.method === 'notify.event' && msg.params) {
    onEvent(msg.params);
    return;
  }
  if (msg && msg.error) pushError(msg.error.message || 'error from zipfabd');
}

// What a confirmation is about: when it changes, a button armed for the old one is disarmed
// (a second tap must never confirm a pause the operator has not seen).
function waitSignature(st) {
  const job = st && st.job;
  if (!job) return '';
  return [job.id, job.status, job.pause_reason, confirmationOf(job), job.attention, job.plate].join('|');
}

export function setStatus(st) {
  if (!st || typeof st.name !== 'string') return;
  if (waitSignature(state.status[st.name]) !== waitSignature(st)) disarmPrinter(st.name);
  state.status[st.name] = Object.assign({}, st, { _at: Date.now() });
  if (!state.printers.includes(st.name)) state.printers.push(st.name);
  update();
}

function onEvent(ev) {
  const id = ev.job;
  if (ev.event === 'paused' && ev.attention) {
    state.attention[id] = { heaters_off: !!ev.heaters_off, position_lost: !!ev.position_lost };
  } else if (ev.event === 'resumed' || ev.event === 'cancelled' || ENDED.has(ev.state)) {
    delete state.attention[id];
  }
  if (ev.event === 'prepared' || ev.event === 'started') {
    delete state.jobDetails[id];
    net.requested.details.delete(id);
  }
  const j = state.journal[id];
  if (j && j.events) {
    const last = j.events.length ? j.events[j.events.length - 1].seq : -1;
    if (!(num(ev.seq) !== null && ev.seq <= last)) j.events.push(ev);
    if (ev.state && j.job) j.job.status = ev.state;
    if (ev.event === 'prepared') loadJournal(id);
  }
  if (state.jobs && ev.state) {
    const listed = state.jobs.find((x) => x.id === id);
    if (listed) listed.status = ev.state;
  }
  if (ev.event !== 'layer') refreshJobsSoon();
  update();
}

export function refreshJobs() {
  return rpc('job.list', {}).then(
    (r) => {
      state.jobs = (r && r.jobs) || [];
      update();
    },
    (err) => pushError('job list: ' + err.message)
  );
}

function refreshJobsSoon() {
  clearTimeout(net.jobsTimer);
  net.jobsTimer = setTimeout(refreshJobs, 400);
}

export function refreshPrinter(name) {
  return rpc('printer.status', { printer: name }).then(setStatus, () => {});
}

// A job's journal (job.get with its events), into state.journal.
export function loadJournal(id) {
  const j = state.journal[id] || (state.journal[id] = { loading: false, error: null, job: null, events: null });
  j.loading = true;
  j.error = null;
  update();
  rpc('job.get', { job: id, events: true }).then(
    (job) => {
      const events = Array.isArray(job.events) ? job.events : [];
      const copy = Object.assign({}, job);
      delete copy.events;
      state.journal[id] = { loading: false, error: null, job: copy, events: events };
      update();
    },
    (err) => {
      j.loading = false;
      j.error = err.message;
      update();
    }
  );
}

// Starts what the state now needs: the printers' jobs (plates, artifacts) and their G-code.
export function effects() {
  if (state.session.status !== 'ok' || state.connection.status !== 'open') return;
  const wanted = new Set();
  for (const name of Object.keys(state.status)) {
    const job = state.status[name] && state.status[name].job;
    if (!job) continue;
    const id = job.id;
    if (!state.jobDetails[id] && !net.requested.details.has(id)) loadJobDetail(id);
    const p = previewOf(state, name);
    if (p && p.key) {
      wanted.add(p.key);
      if (!state.gcode[p.key] && !net.requested.gcode.has(p.key)) loadGcode(p.key, id, state.jobDetails[id], Math.max(1, job.plate || 1));
    }
  }
  // Forget the G-code of plates no printer shows any more.
  for (const key of Object.keys(state.gcode)) {
    if (!wanted.has(key) && state.gcode[key].status !== 'loading') {
      delete state.gcode[key];
      net.requested.gcode.delete(key);
    }
  }
}

// A printer's job (plates, artifacts), into state.jobDetails.
function loadJobDetail(id) {
  net.requested.details.add(id);
  rpc('job.get', { job: id }).then(
    (detail) => {
      state.jobDetails[id] = detail;
      update();
    },
    (err) => {
      net.requested.details.delete(id);
      if (err.code === -32000) return; // gone
      pushError('job ' + id + ': ' + err.message);
    }
  );
}

// A plate's G-code, fetched and parsed (gcode-layers.js), into state.gcode[key].
function loadGcode(key, jobId, detail, plate) {
  const plates = (detail && detail.plates) || [];
  const info = plates[plate - 1] || plates.find((p) => p.number === plate);
  if (!info || !info.gcode) return;
  net.requested.gcode.add(key);
  state.gcode[key] = { status: 'loading' };
  fetch(fileUrl(jobId, info.gcode), { credentials: 'same-origin' })
    .then((res) => {
      if (!res.ok) throw new Error('HTTP ' + res.status);
      return res.text();
    })
    .then((text) => {
      const G = window.GcodeLayers;
      const model = G.parse(text);
      if (model.meshPauseLayer < 0 && num(info.mesh_pause_after_layer) !== null) {
        G.markMeshPause(model, G.layerIndexOfNumber(model, info.mesh_pause_after_layer));
      }
      state.gcode[key] = { status: 'ready', model: model, bytes: text.length };
      update();
    })
    .catch((err) => {
      state.gcode[key] = { status: 'error', error: err.message };
      update();
    });
}

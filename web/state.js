/*
 * state.js: the page's state, the one object everything on screen is rendered from, and
 * update(): what every change to it is followed by. update() renders at once and then, once
 * per turn, starts the effects the new state needs (app.js connects the two with
 * onUpdate(render, effects)).
 */

const MAX_ERRORS = 4;

export const state = {
  session: { status: 'checking', name: null, csrf: null }, // checking | login | ok
  login: { busy: false, error: null },
  connection: { status: 'idle', attempt: 0 }, // idle | connecting | open | reconnecting
  printers: [], // names, in printers.list order
  printerInfo: {}, // name → printers.list entry
  status: {}, // name → printer.status result, plus _at (ms when it arrived)
  jobs: null, // job.list's jobs (null before the first answer)
  jobDetails: {}, // job id → job.get result (plates, artifacts), for the printers' jobs
  selectedJob: null,
  journal: {}, // job id → {loading, error, job, events}
  attention: {}, // job id → {heaters_off, position_lost} from its last "paused" event
  profiles: { mesh: null },
  armed: {}, // action key → true: the first tap was made
  pending: {}, // action key → true: the request is on its way
  gcode: {}, // "job/plate" → {status: loading | ready | error, model, error, bytes}
  preview: {}, // printer → {layer: index or null (follow live), travels, features, zoom}
  brokenImages: {}, // url → true
  upload: { busy: false, progress: null, message: null, error: false },
  errors: [], // [{id, text, count}]
};

const hooks = { render: () => {}, effects: () => {} };
let scheduled = false;

// What update() calls: render(state) at once, effects() after the current turn.
export function onUpdate(render, effects) {
  hooks.render = render;
  hooks.effects = effects;
}

export function update() {
  // Renders at once (tests read the DOM right after an action) and then starts effects.
  hooks.render(state);
  if (!scheduled) {
    scheduled = true;
    Promise.resolve().then(() => {
      scheduled = false;
      hooks.effects();
    });
  }
}

// A message in the error bar: the same text again counts up, the oldest go past MAX_ERRORS.
let errorSeq = 1;
export function pushError(text) {
  const t = String(text || 'error');
  const same = state.errors.find((e) => e.text === t);
  if (same) same.count++;
  else state.errors.push({ id: errorSeq++, text: t, count: 1 });
  while (state.errors.length > MAX_ERRORS) state.errors.shift();
  update();
}

// The state of a page that is logged out (toLogin()): the session's data goes; the preview
// options, attention notes, mesh profiles, broken images, upload message and errors stay.
export function clearSessionState(message) {
  state.session = { status: 'login', name: null, csrf: null };
  state.login = { busy: false, error: message };
  state.connection = { status: 'idle', attempt: 0 };
  state.status = {};
  state.printers = [];
  state.printerInfo = {};
  state.jobs = null;
  state.jobDetails = {};
  state.journal = {};
  state.selectedJob = null;
  state.gcode = {};
  state.armed = {};
  state.pending = {};
}

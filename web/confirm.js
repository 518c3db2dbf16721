/*
 * confirm.js: the two-tap buttons (confirm a pause, recover, pause, cancel). The first tap
 * arms a button and sends nothing; a second tap within CONFIRM_WINDOW_MS, and not sooner than
 * MIN_SECOND_TAP_MS, sends once; the button stays disabled until the answer. An action's key
 * is "printer|job|what" (armKey), so that a printer's buttons can be disarmed together.
 */
import { setText, setClass, setAttr } from './dom-helpers.js';
import { state, update } from './state.js';

const CONFIRM_WINDOW_MS = 5000; // the second tap must come within this
const MIN_SECOND_TAP_MS = 350; // a second tap sooner than this is a bounce, not a decision

const armTimes = new Map(); // key → when the first tap was made
const armTimers = new Map();

export function armKey(name, jobId, what) {
  return name + '|' + jobId + '|' + what;
}

export function disarm(key) {
  delete state.armed[key];
  armTimes.delete(key);
  clearTimeout(armTimers.get(key));
  armTimers.delete(key);
}

// Disarms every armed button of a printer.
export function disarmPrinter(name) {
  for (const k of Object.keys(state.armed)) if (k.startsWith(name + '|')) disarm(k);
}

// A tap on the button of `key`: arms it, or (armed) calls send() once.
export function twoTap(key, send) {
  if (state.pending[key]) return;
  if (state.connection.status !== 'open') return;
  const now = Date.now();
  if (state.armed[key]) {
    if (now - (armTimes.get(key) || 0) < MIN_SECOND_TAP_MS) return;
    disarm(key);
    state.pending[key] = true;
    update();
    Promise.resolve()
      .then(send)
      .catch(() => {})
      .then(() => {
        delete state.pending[key];
        update();
      });
    return;
  }
  // Arming one button of a printer disarms its others.
  disarmPrinter(key.split('|')[0]);
  state.armed[key] = true;
  armTimes.set(key, now);
  armTimers.set(key, setTimeout(() => {
    disarm(key);
    update();
  }, CONFIRM_WINDOW_MS));
  update();
}

// A two-tap button as the state has it: its label, armed, or sending.
export function renderTwoTap(s, button, key, label, armedLabel, enabled) {
  const armed = !!s.armed[key];
  const pending = !!s.pending[key];
  setText(button, pending ? 'Sending…' : armed ? armedLabel : label);
  setClass(button, 'armed', armed);
  button.disabled = pending || !enabled;
  setAttr(button, 'data-armed', armed ? 'true' : null);
  setAttr(button, 'aria-live', 'polite');
}

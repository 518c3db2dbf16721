/*
 * journal-text.js: one journal event (events.jsonl, job.get's events, notify.event) as the
 * "Details" text of the journal table. Pure, no DOM.
 */
import { num, basename, durationText, userText } from './format.js';

export function eventDetails(ev) {
  const parts = [];
  const add = (t) => {
    if (t !== null && t !== undefined && t !== '') parts.push(String(t));
  };
  switch (ev.event) {
    case 'submitted':
      add([ev.kind, ev.name || basename(ev.input), ev.printer && 'on ' + ev.printer].filter(Boolean).join(' '));
      if (ev.options && ev.options.mesh) add('mesh ' + ev.options.mesh);
      break;
    case 'prepared':
      if (Array.isArray(ev.plates)) add(ev.plates.length + ' plate' + (ev.plates.length === 1 ? '' : 's'));
      if (Array.isArray(ev.artifacts) && ev.artifacts.length) add(ev.artifacts.length + ' artifact' + (ev.artifacts.length === 1 ? '' : 's'));
      if (ev.mesh_repair && ev.mesh_repair.summary) add('repaired: ' + ev.mesh_repair.summary);
      break;
    case 'started':
      add('plate ' + ev.plate + (ev.layers ? ', ' + ev.layers + ' layers' : ''));
      break;
    case 'layer':
      add('plate ' + ev.plate + ' layer ' + ev.layer + (ev.layers ? '/' + ev.layers : ''));
      break;
    case 'paused':
      add([ev.reason, num(ev.layer) !== null && ev.layer >= 0 ? 'at layer ' + ev.layer : null, num(ev.z) !== null ? 'Z ' + ev.z : null].filter(Boolean).join(' '));
      if (ev.attention) add('needs attention: ' + ev.attention);
      break;
    case 'confirmed':
      add(ev.kind);
      if (ev.recover) add('recover ' + ev.recover);
      if (num(ev.wait_s) !== null) add('after ' + durationText(ev.wait_s));
      break;
    case 'requested':
      add(ev.action);
      break;
    case 'resends':
      add(ev.resend_requests + ' resend requests, ' + ev.lines_resent + ' lines resent');
      break;
    case 'window':
      add((ev.window || '') + (ev.reason ? ' (' + ev.reason + ')' : ''));
      break;
    case 'plate-done':
      add('plate ' + ev.plate);
      break;
    default:
      break;
  }
  if (ev.message && ev.event !== 'paused') add(ev.message);
  else if (ev.message && ev.event === 'paused' && !ev.attention) add(ev.message);
  const user = userText(ev.user);
  if (user) add('by ' + user);
  return parts.join(' · ');
}

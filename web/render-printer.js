/*
 * render-printer.js: the printers' cards, one per printer in printers.list order: the state
 * pill, the link error, the job (name, plate, layer, progress, ETA), the temperatures and the
 * two-tap pause and cancel buttons, with the pause banner (render-banner.js) and the layer
 * preview (render-preview.js). The cards are kept between renders, keyed by printer.
 */
import { el, setText, show, setClass, setAttr } from './dom-helpers.js';
import { num, durationText, clockText, temperatureText } from './format.js';
import { armKey, renderTwoTap } from './confirm.js';
import { actions } from './actions.js';
import { dom } from './page-dom.js';
import { ENDED, printerStateText } from './view.js';
import { makeBanner, renderBanner } from './render-banner.js';
import { makePreview, renderPreview } from './render-preview.js';

const cards = new Map(); // printer name → card elements

export function renderPrinters(s) {
  const names = s.printers.slice();
  for (const n of Object.keys(s.status)) if (!names.includes(n)) names.push(n);
  for (const [n, c] of cards) {
    if (!names.includes(n)) {
      c.root.remove();
      cards.delete(n);
    }
  }
  names.forEach((n, i) => {
    let c = cards.get(n);
    if (!c) {
      c = makeCard(n);
      cards.set(n, c);
    }
    if (dom.printers.children[i] !== c.root) dom.printers.insertBefore(c.root, dom.printers.children[i] || null);
    renderCard(s, n, c);
  });
  if (!names.length) {
    if (!dom.noPrinters) dom.noPrinters = el('p', { class: 'panel muted' });
    setText(dom.noPrinters, s.connection.status === 'open' ? 'zipfabd has no printers.' : 'Waiting for zipfabd…');
    if (!dom.noPrinters.parentNode) dom.printers.append(dom.noPrinters);
  } else if (dom.noPrinters && dom.noPrinters.parentNode) {
    dom.noPrinters.remove();
  }
}

function makeCard(name) {
  const c = {};
  c.root = el('article', { class: 'card', testid: 'printer-card', 'data-printer': name });
  makeBanner(c, name); // what the printer waits for, big
  c.name = el('h2', { class: 'printer-name' }, name);
  c.state = el('span', { class: 'state-pill', testid: 'printer-state' });
  c.head = el('header', { class: 'card-head' }, c.name, c.state);
  c.linkError = el('p', { class: 'link-error', testid: 'link-error' });
  c.info = makeInfo(c, name);
  makePreview(c, name);
  c.body = el('div', { class: 'card-body' }, c.info, c.preview);
  c.root.append(c.banner, c.head, c.linkError, c.body);
  return c;
}

// The job, the temperatures and the pause and cancel buttons, into the card c.
function makeInfo(c, name) {
  c.jobName = el('p', { class: 'job-name', testid: 'job-name' });
  c.plate = el('span', { testid: 'job-plate' });
  c.layer = el('span', { testid: 'job-layer' });
  c.sub = el('p', { class: 'job-sub' }, c.plate, el('span', { class: 'sep', 'aria-hidden': 'true' }, ' · '), c.layer);
  c.progress = el('progress', { class: 'job-progress', testid: 'job-progress', max: '100', value: '0' });
  c.percent = el('span', { class: 'job-percent', testid: 'job-percent' });
  c.eta = el('span', { class: 'job-eta', testid: 'job-eta' });
  c.nums = el('p', { class: 'job-nums' }, c.percent, c.eta);
  c.job = el('div', { class: 'job' }, c.jobName, c.sub, c.progress, c.nums);
  c.noJob = el('p', { class: 'no-job muted' });

  c.hotend = el('dd', { testid: 'temp-hotend' });
  c.bed = el('dd', { testid: 'temp-bed' });
  c.tempAge = el('p', { class: 'temp-age muted' });
  c.temps = el('dl', { class: 'temps' },
    el('div', null, el('dt', null, 'Hotend'), c.hotend),
    el('div', null, el('dt', null, 'Bed'), c.bed));

  c.pause = el('button', { type: 'button', class: 'btn btn-action', testid: 'pause-button' });
  c.pause.addEventListener('click', () => actions.tapJobAction(name, 'pause'));
  c.cancel = el('button', { type: 'button', class: 'btn btn-action btn-danger', testid: 'cancel-button' });
  c.cancel.addEventListener('click', () => actions.tapJobAction(name, 'cancel'));
  c.actions = el('div', { class: 'job-actions' }, c.pause, c.cancel);

  return el('div', { class: 'card-info' }, c.job, c.noJob, c.temps, c.tempAge, c.actions);
}

function renderCard(s, name, c) {
  const st = s.status[name] || null;
  const job = st ? st.job : null;
  const live = s.connection.status === 'open';
  const stateName = renderHead(s, name, c, st, live);
  renderBanner(s, name, c, live);
  renderJob(c, st, job, stateName);
  renderTemperatures(c, st);
  renderJobActions(s, name, c, job, live);
  renderPreview(s, name, c);
}

// The state pill and the link error; returns the printer's state.
function renderHead(s, name, c, st, live) {
  const info = s.printerInfo[name] || {};
  setClass(c.root, 'stale', !live);
  const stateName = st ? st.state : info.state || 'unknown';
  c.root.dataset.state = stateName || 'unknown';
  setText(c.state, st ? printerStateText(st) : info.state || '…');
  c.state.dataset.state = stateName || 'unknown';
  const linkError = st ? st.link_error : null;
  setText(c.linkError, linkError ? 'Offline: ' + linkError : '');
  show(c.linkError, !!linkError);
  return stateName;
}

function renderJob(c, st, job, stateName) {
  show(c.job, !!job);
  show(c.noJob, !job);
  if (!job) {
    setText(c.noJob, stateName === 'offline' ? 'Printer offline.' : 'No job.');
    return;
  }
  setText(c.jobName, '#' + job.id + ' ' + (job.name || ''));
  setText(c.plate, 'plate ' + Math.max(1, job.plate || 1) + ' of ' + Math.max(1, job.plates || 1));
  setText(c.layer, job.layers > 0 ? 'layer ' + Math.max(0, job.layer || 0) + ' of ' + job.layers : 'layer –');
  const pct = num(job.percent) !== null ? Math.max(0, Math.min(100, job.percent)) : 0;
  setAttr(c.progress, 'value', String(pct));
  setText(c.progress, pct.toFixed(1) + ' %');
  setText(c.percent, pct.toFixed(1) + ' %');
  setText(c.eta, etaText(st, job));
}

function etaText(st, job) {
  const eta = num(job.eta_s);
  if (eta === null) return 'ETA –';
  // eta_s counts printing time: a finishing time only while the printer prints.
  if (job.status === 'printing') return 'ETA ' + durationText(eta) + (st._at ? ' · done ≈ ' + clockText(st._at + eta * 1000, st._at) : '');
  return durationText(eta) + ' of printing left';
}

function renderTemperatures(c, st) {
  const temps = st && st.temperatures;
  setText(c.hotend, temperatureText(temps && temps.hotend));
  setText(c.bed, temperatureText(temps && temps.bed));
  const age = temps ? num(temps.age_s) : null;
  setText(c.tempAge, age !== null && age > 10 ? 'temperatures ' + Math.round(age) + ' s old' : '');
  show(c.tempAge, age !== null && age > 10);
}

// Pause (while it prints) and cancel, for a job that has not ended.
function renderJobActions(s, name, c, job, live) {
  const active = !!job && !ENDED.has(job.status);
  show(c.actions, active);
  if (!active) return;
  const canPause = job.status === 'printing';
  show(c.pause, canPause);
  setClass(c.actions, 'single', !canPause);
  if (canPause) renderTwoTap(s, c.pause, armKey(name, job.id, 'pause'), 'Pause', 'Tap again to pause', live);
  renderTwoTap(s, c.cancel, armKey(name, job.id, 'cancel'), 'Cancel job', 'Tap again to cancel job #' + job.id, live);
}

/*
 * render-jobs.js: the jobs table (job.list, newest first) and the selected job's detail: its
 * files (artifacts and the plates' G-code, as downloads) and its journal.
 */
import { el, show } from './dom-helpers.js';
import { num, basename, fileUrl, timeParts } from './format.js';
import { actions } from './actions.js';
import { dom } from './page-dom.js';
import { eventDetails } from './journal-text.js';

const ROLE_LABELS = {
  cut_sheet: 'Cut sheet',
  cut_list: 'Cut list',
  bender_program: 'Bender program',
  assembly_steps: 'Assembly steps',
  figure: 'Figure',
  labels: 'Labels',
  layout: 'Layout',
  model: 'Model',
  report: 'Report',
  gcode: 'G-code',
};

function statusPill(status) {
  return el('span', { class: 'status-pill', 'data-status': status || '' }, status || '?');
}

// A journal's time: month and day (left out on a phone, by CSS), then the time to the second.
function timeCell(iso) {
  const t = timeParts(iso);
  return el('td', { class: 'time', title: iso || null }, el('span', { class: 'date' }, t.date ? t.date.slice(5) + ' ' : ''), el('span', null, t.time));
}

// A job's submission: month, day, hours and minutes.
function shortTimeCell(iso) {
  const t = timeParts(iso);
  const text = t.date ? t.date.slice(5) + ' ' + t.time.slice(0, 5) : t.time;
  return el('td', { class: 'time', title: iso || null }, text);
}

export function renderJobs(s) {
  const jobs = (s.jobs || []).slice().sort((a, b) => b.id - a.id);
  const sig = JSON.stringify([s.selectedJob, jobs.map((j) => [j.id, j.name, j.printer, j.status, j.pause_reason, j.submitted_at])]);
  show(dom.jobsEmpty, s.jobs !== null && jobs.length === 0);
  if (dom.jobsBody.dataset.sig === sig) return;
  dom.jobsBody.dataset.sig = sig;
  dom.jobsBody.replaceChildren(...jobs.map((j) => jobRow(s, j)));
}

function jobRow(s, j) {
  const row = el('tr', { class: 'job-row' + (s.selectedJob === j.id ? ' selected' : ''), testid: 'job-row', 'data-job': String(j.id), tabindex: '0', 'aria-selected': s.selectedJob === j.id ? 'true' : 'false' },
    el('td', { class: 'num' }, String(j.id)),
    el('td', { class: 'name' }, j.name || ''),
    el('td', { class: 'col-printer' }, j.printer || ''),
    el('td', null, statusPill(j.status + (j.status === 'paused' && j.pause_reason ? ' · ' + j.pause_reason : ''))),
    shortTimeCell(j.submitted_at));
  row.addEventListener('click', () => actions.selectJob(j.id));
  row.addEventListener('keydown', (ev) => {
    if (ev.key === 'Enter' || ev.key === ' ') {
      ev.preventDefault();
      actions.selectJob(j.id);
    }
  });
  return row;
}

export function renderJobDetail(s) {
  const id = s.selectedJob;
  const j = id !== null ? s.journal[id] : null;
  show(dom.jobDetail, id !== null);
  if (id === null) {
    dom.jobDetail.dataset.sig = '';
    return;
  }
  const events = (j && j.events) || [];
  const job = (j && j.job) || (s.jobs || []).find((x) => x.id === id) || { id: id };
  const sig = JSON.stringify([id, j && j.loading, j && j.error, job.status, job.artifacts, job.plates, events.length, events.length ? events[events.length - 1].seq : 0]);
  if (dom.jobDetail.dataset.sig === sig) return;
  dom.jobDetail.dataset.sig = sig;

  const close = el('button', { type: 'button', class: 'btn btn-small btn-quiet', testid: 'job-detail-close', onclick: () => actions.selectJob(null) }, 'Close');
  const head = el('div', { class: 'detail-head' }, el('h3', null, 'Job #' + id + (job.name ? ' ' + job.name : '')), close);
  const children = [head];
  if (job.status) {
    children.push(el('p', { class: 'detail-sub' }, statusPill(job.status), ' ', job.message ? String(job.message) : ''));
  }
  const files = fileLinks(id, job);
  if (files.length) children.push(el('h4', null, 'Files'), el('ul', { class: 'files' }, ...files));
  children.push(el('h4', null, 'Journal'), ...journalParts(j, events));
  dom.jobDetail.replaceChildren(...children);
}

// Files: artifacts (designs) and the plates' G-code, as downloads.
function fileLinks(id, job) {
  const files = [];
  for (const a of job.artifacts || []) {
    if (!a || !a.file) continue;
    files.push(el('li', null,
      el('a', { href: fileUrl(id, a.file, true), download: basename(a.file), testid: 'artifact-link', 'data-role': a.role || '' },
        el('span', { class: 'role' }, ROLE_LABELS[a.role] || a.role || 'File'),
        el('span', { class: 'desc' }, a.description || ''),
        el('span', { class: 'file' }, basename(a.file)))));
  }
  for (const p of job.plates || []) {
    if (!p || !p.gcode) continue;
    files.push(el('li', null,
      el('a', { href: fileUrl(id, p.gcode, true), download: basename(p.gcode), testid: 'plate-link' },
        el('span', { class: 'role' }, 'G-code'),
        el('span', { class: 'desc' }, 'plate ' + p.number + (p.layers ? ', ' + p.layers + ' layers' : '') + (num(p.mesh_pause_after_layer) !== null ? ', mesh after layer ' + p.mesh_pause_after_layer : '')),
        el('span', { class: 'file' }, basename(p.gcode)))));
  }
  return files;
}

// What goes under "Journal": loading, an error, the events' table.
function journalParts(j, events) {
  const parts = [];
  if (j && j.loading && !events.length) parts.push(el('p', { class: 'muted' }, 'Loading…'));
  if (j && j.error) parts.push(el('p', { class: 'form-error' }, j.error));
  if (events.length) {
    const rows = events.map((ev) => el('tr', { 'data-seq': String(ev.seq), 'data-event': ev.event || '' },
      timeCell(ev.time),
      el('td', { class: 'event' }, ev.event || ''),
      el('td', null, ev.state || ''),
      el('td', { class: 'details' }, eventDetails(ev))));
    parts.push(el('div', { class: 'table-wrap' },
      el('table', { class: 'journal', testid: 'journal-table' },
        el('thead', null, el('tr', null, el('th', null, 'Time'), el('th', null, 'Event'), el('th', null, 'State'), el('th', null, 'Details'))),
        el('tbody', null, ...rows))));
  }
  return parts;
}

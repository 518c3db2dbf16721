/*
 * actions.js: what the operator's taps, clicks and keys do (window.zipfab.actions). The
 * buttons that send a confirmation, a recovery, a pause or a cancel are two-tap buttons
 * (confirm.js); the rest change the state at once.
 */
import { state, update } from './state.js';
import { armKey, twoTap } from './confirm.js';
import { call } from './net.js';
import { refreshPrinter, loadJournal } from './sync.js';
import { logIn, logOut } from './session.js';
import { upload } from './upload.js';
import { bannerOf, previewOf, previewOptionsOf } from './view.js';

// A printer's preview options, stored so that they can be changed.
function previewOptions(name) {
  return (state.preview[name] = previewOptionsOf(state, name));
}

export const actions = {
  tapConfirm(name) {
    const b = bannerOf(state, name);
    if (!b || b.attention) return;
    twoTap(armKey(name, b.job, 'confirm:' + b.confirm), () =>
      call('job.resume', { job: b.job, confirm: b.confirm }).then(() => refreshPrinter(name)));
  },
  tapRecover(name, recover) {
    const b = bannerOf(state, name);
    if (!b || !b.attention) return;
    twoTap(armKey(name, b.job, 'recover:' + recover), () =>
      call('job.resume', { job: b.job, confirm: b.confirm, recover: recover }).then(() => refreshPrinter(name)));
  },
  tapJobAction(name, what) {
    const st = state.status[name];
    const job = st && st.job;
    if (!job) return;
    if (what === 'pause' && job.status !== 'printing') return;
    twoTap(armKey(name, job.id, what), () =>
      call(what === 'pause' ? 'job.pause' : 'job.cancel', { job: job.id }).then(() => refreshPrinter(name)));
  },
  scrub(name, index) {
    const p = previewOf(state, name);
    const o = previewOptions(name);
    o.layer = p && index === p.current ? null : index;
    update();
  },
  followLive(name) {
    previewOptions(name).layer = null;
    update();
  },
  previewOption(name, option, value) {
    previewOptions(name)[option] = !!value;
    update();
  },
  imageBroken(url) {
    if (!url) return;
    state.brokenImages[url] = true;
    update();
  },
  dismissError(id) {
    state.errors = state.errors.filter((e) => e.id !== id);
    update();
  },
  selectJob(id) {
    state.selectedJob = id;
    if (id !== null) loadJournal(id); // afresh: the journal may have grown while not shown
    update();
  },
  login: logIn,
  logout: logOut,
  upload: upload,
};

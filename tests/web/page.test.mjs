#!/usr/bin/env node
// The web page (web/) in a real browser against a real zipfabd and its simulated printer: log in
// with an API key, upload the table leg, watch the progress, the mesh pause (banner, message,
// layout image, layer preview), confirm it with two taps (and only two taps send job.resume,
// once), and find the journal naming the key. Screenshots of the pause on a phone and a desktop.
//
//   npm ci --prefix tests/web
//   ZIPFAB_BINARY_DIR=build ZIPFAB_SOURCE_DIR=. node tests/web/page.test.mjs
//
// Environment: ZIPFAB_BINARY_DIR (the build: daemon/zipfabd, tools/zipfab), ZIPFAB_SOURCE_DIR
// (examples/table-leg.yaml; default: two folders up from here), CHROMIUM (default
// /usr/bin/chromium), ZIPFAB_SCREENSHOT_DIR (where web-pause-phone.png and
// web-pause-desktop.png go; default: the temporary directory; docs/images to refresh the
// documentation's), ZIPFAB_WEB_DIR (passed on to zipfabd: serve the page from that folder, not
// the built-in copy), ZIPFAB_WEB_TEST_TIME_SCALE (the simulator's time_scale, default 0.02),
// ZIPFAB_KEEP_TMP=1 (keep the temporary directory after a pass; it is always kept after a failure).
// Exit status 0 only when every step passed.
//
// step_runner.mjs runs the steps, daemon_harness.mjs starts and stops zipfabd, browser_steps.mjs
// drives Chromium and reads the page; this file has the steps themselves, in order.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { steps, seconds, sleep, note, step, waitUntil } from './step_runner.mjs';
import {
  SOURCE, ZIPFABD, TIME_SCALE, run, base, freePort, writeConfig, createKey, rememberSimPid, startDaemon, stopDaemon, tail, journal,
} from './daemon_harness.mjs';
import {
  CHROMIUM, browserRun, launchBrowser, closeBrowser, newPage, logIn, uploadFile, readProgress, layoutImage, previewState, overflow,
  saveFailureScreenshots,
} from './browser_steps.mjs';

const DESIGN = path.join(SOURCE, 'examples', 'table-leg.yaml');
const WHOLE_TEST_MS = 240_000; // below ctest's TIMEOUT, so that a hang is reported here
const MESH = 'fiberglass window screen 0.3 mm';
const PHONE = { width: 390, height: 844 };
const DESKTOP = { width: 1280, height: 800 };

// ------------------------------------------------------------------ the test

// The steps, in order. The page steps share `t`: the phone's page (phone: {page, frames,
// problems}; page: its page), the desktop's once it is open, the job, its first progress.
async function test() {
  assert.ok(fs.existsSync(DESIGN), `${DESIGN} is missing (ZIPFAB_SOURCE_DIR?)`);
  assert.ok(fs.existsSync(CHROMIUM), `${CHROMIUM} is missing (apt-get install chromium, or set CHROMIUM)`);
  const shots = path.resolve(process.env.ZIPFAB_SCREENSHOT_DIR || run.tmp);
  fs.mkdirSync(shots, { recursive: true });

  await step('zipfabd starts with a key and answers GET /api/version', () => daemonStarts());

  await launchBrowser();
  const phone = await newPage('phone', {
    viewport: PHONE,
    isMobile: true,
    hasTouch: true,
    deviceScaleFactor: 2,
  });
  const t = { shots, phone, page: phone.page, desktop: null, jobId: null, firstProgress: null };

  await step('the page shows the login form', () => loginFormShown(t));
  await step('a wrong key is refused on the form', () => wrongKeyRefused(t));
  await step('logging in with the key opens the session and its WebSocket', () => loggedIn(t));
  await step('the table leg uploads through the form (file, printer sim1, print)', () => tableLegUploads(t));
  await step('the progress advances while it prints (job-progress, job-percent, job-layer)', () => progressAdvances(t));
  await step('the mesh pause: banner, message naming the mesh, layout image from the job\'s files', () => meshPauseShown(t));
  await step('the layer preview draws the live layer\'s paths', () => previewDrawn(t));
  await step('screenshots of the pause: phone 390×844, desktop 1280×800 (logged in, reloaded)', () => pauseScreenshots(t));
  await step('the layer slider shows another layer, "Follow live" goes back', () => sliderMoves(t));
  await step('a first tap on "Mesh placed" sends no job.resume and asks for a second tap', () => firstTapArms(t));
  await step('the second tap sends exactly one job.resume with confirm "mesh-placed"', () => secondTapSends(t));
  await step('the job resumes and ends "done" (jobs table, printer state, /api/job)', () => jobEndsDone(t));
  await step('the journal names the key: one "confirmed", by phone via the web', () => journalNamesKey(t));
  await step('no uncaught errors, console errors or unexpected HTTP errors on either page', () => noProblems(t));

  await closeBrowser();
  await step('zipfabd stops on SIGTERM with status 0', () => daemonStops());
}

async function daemonStarts() {
  run.port = await freePort();
  writeConfig();
  run.key = await createKey();
  const version = await startDaemon();
  assert.match(version.text, /^OctoPrint /);
  note(`zipfabd on 127.0.0.1:${run.port}, log ${run.log}` + (process.env.ZIPFAB_WEB_DIR ? `, page from ${process.env.ZIPFAB_WEB_DIR}` : ''));
}

async function loginFormShown(t) {
  const { page } = t;
  await page.goto(base());
  await page.getByTestId('login-key').waitFor({ state: 'visible' });
  assert.equal(await page.title(), 'zipfab');
  assert.equal(await page.locator('#app').isVisible(), false, 'the app is hidden before the login');
}

async function wrongKeyRefused(t) {
  const { page } = t;
  await page.getByTestId('login-key').fill('zfk_' + '0'.repeat(64));
  await page.getByTestId('login-submit').tap();
  await waitUntil('the login error', async () => /invalid API key/.test((await page.getByTestId('login-error').textContent()) || ''));
  assert.equal(await page.getByTestId('login-error').isVisible(), true);
}

async function loggedIn(t) {
  const { page } = t;
  await logIn(page, true);
  assert.equal(await page.getByTestId('login-key').isVisible(), false);
  assert.equal(await page.getByTestId('error-bar').isVisible(), false, 'an error is shown after the login');
}

async function tableLegUploads(t) {
  const { page } = t;
  const text = await uploadFile(page, DESIGN);
  note(`upload-status: "${text}"`);
  assert.match(text, /^Uploaded table-leg\.yaml: job #(\d+) table-leg/);
  assert.equal(await page.getByTestId('upload-status').evaluate((e) => e.classList.contains('is-error')), false);
  const jobId = Number(/job #(\d+)/.exec(text)[1]);
  t.jobId = jobId;
  await waitUntil('the job in the jobs table', async () =>
    (await page.locator(`[data-testid=job-row][data-job="${jobId}"]`).count()) === 1);
}

async function progressAdvances(t) {
  const { page } = t;
  const first = await waitUntil('the job to print with some progress', async () => {
    const p = await readProgress(page);
    return p.state === 'printing' && p.shown && p.percent > 0 ? p : null;
  }, 60_000, 100);
  rememberSimPid();
  const later = await waitUntil('the progress to grow', async () => {
    const p = await readProgress(page);
    return p.state === 'printing' && p.percent > first.percent ? p : null;
  }, 20_000, 250);
  // And once more, a second later: it goes on growing.
  await sleep(1000);
  const third = await readProgress(page);
  note(`progress: ${first.percentText} layer ${first.layer}/${first.layers} → ${later.percentText} layer ${later.layer}/${later.layers} → ${third.percentText} layer ${third.layer}/${third.layers} (${third.state})`);
  assert.ok(later.percent > first.percent, 'job-percent grew');
  assert.ok(later.value > first.value, 'job-progress grew');
  assert.ok(later.layer >= first.layer && third.layer >= later.layer, 'job-layer never went back');
  assert.ok(third.percent >= later.percent, 'job-percent never went back');
  assert.ok(first.layers > 1, 'the job has layers');
  t.firstProgress = first;
}

async function meshPauseShown(t) {
  const { phone, page, jobId, firstProgress } = t;
  await page.getByTestId('pause-banner').waitFor({ state: 'visible', timeout: 90_000 });
  const banner = page.getByTestId('pause-banner');
  assert.equal(await banner.getAttribute('data-confirm'), 'mesh-placed');
  const message = await page.getByTestId('pause-message').textContent();
  note(`pause-message: "${message}"`);
  assert.ok(message.includes(MESH), `the pause message names the mesh: "${message}"`);
  const img = await waitUntil('the layout image to load', async () => {
    const i = await layoutImage(page);
    return i && i.complete && i.naturalWidth > 0 ? i : null;
  }, 15_000);
  note(`pause-layout: ${img.src} (${img.naturalWidth}×${img.naturalHeight}, shown ${Math.round(img.width)}×${Math.round(img.height)})`);
  assert.match(img.src, new RegExp(`^api/jobs/${jobId}/files/.+`));
  assert.ok(img.visible && img.width > 100 && img.height > 50, 'the layout is shown, not a sliver');
  const res = await fetch(base() + img.src, { headers: { 'X-Api-Key': run.key } });
  assert.equal(res.status, 200);
  assert.match(res.headers.get('content-type'), /^image\//);
  const confirm = page.getByTestId('confirm-button');
  assert.equal(await confirm.isVisible(), true);
  assert.equal(await confirm.textContent(), 'Mesh placed');
  assert.equal(await confirm.isEnabled(), true);
  assert.equal(phone.frames.resumes().length, 0, 'no job.resume before any tap');
  // The layers went by before the pause (the first reading was in the first layer or so).
  const atPause = await readProgress(page);
  note(`at the pause: ${atPause.percentText} layer ${atPause.layer}/${atPause.layers} (first read: ${firstProgress.percentText} layer ${firstProgress.layer})`);
  assert.equal(atPause.state, 'paused');
  assert.ok(atPause.layer > firstProgress.layer, 'job-layer grew before the pause');
  assert.ok(atPause.percent > firstProgress.percent && atPause.value > firstProgress.value, 'job-percent grew before the pause');
}

async function previewDrawn(t) {
  const { page } = t;
  const p = await waitUntil('the layer preview with extrusion paths', async () => {
    const s = await previewState(page);
    return s.svg && s.extrusions > 0 && s.d.length > 50 && s.slider && !s.slider.hidden ? s : null;
  }, 30_000);
  note(`preview: "${p.label}", ${p.extrusions} extrusion path(s), ${p.d.length} bytes of path data, slider ${p.slider.value} of 0..${p.slider.max}`);
  assert.match(p.label, /^Layer \d+ of \d+/);
  assert.match(p.label, /live/);
  assert.ok(p.box.w > 100 && p.box.h > 50, 'the drawing has a size');
}

async function pauseScreenshots(t) {
  const { phone, page, shots } = t;
  const desktop = (t.desktop = await newPage('desktop', { viewport: DESKTOP, deviceScaleFactor: 1 }));
  await logIn(desktop.page, false);
  // A reload keeps the session (the cookie): no login form, straight back to the pause.
  await desktop.page.reload();
  await desktop.page.getByTestId('pause-banner').waitFor({ state: 'visible' });
  assert.equal(await desktop.page.getByTestId('login-key').isVisible(), false, 'a reload asked for the key again');
  assert.equal(await desktop.page.getByTestId('session-name').textContent(), 'phone');
  await waitUntil('the layout image on the desktop', async () => {
    const i = await layoutImage(desktop.page);
    return i && i.complete && i.naturalWidth > 0;
  });
  await waitUntil('the layer preview on the desktop', async () => {
    const s = await previewState(desktop.page);
    return s.svg && s.extrusions > 0;
  }, 30_000);
  await waitUntil('the jobs table on the desktop', async () =>
    (await desktop.page.locator('[data-testid=job-row]').count()) > 0);

  // Both now, a few seconds into the pause (the hotend at its standby temperature), the
  // phone's at the top of the page, where the banner is.
  await page.evaluate(() => window.scrollTo(0, 0));
  await sleep(300);
  for (const [label, p] of [['phone', page], ['desktop', desktop.page]]) {
    const o = await overflow(p);
    assert.ok(o.scrollWidth <= o.clientWidth, `the ${label} page scrolls sideways (${o.scrollWidth} > ${o.clientWidth})`);
  }
  const phoneShot = path.join(shots, 'web-pause-phone.png');
  const desktopShot = path.join(shots, 'web-pause-desktop.png');
  await page.screenshot({ path: phoneShot, scale: 'css' });
  await desktop.page.screenshot({ path: desktopShot, scale: 'css' });
  await page.screenshot({ path: path.join(run.tmp, 'pause-phone-full.png'), scale: 'css', fullPage: true });
  await desktop.page.screenshot({ path: path.join(run.tmp, 'pause-desktop-full.png'), scale: 'css', fullPage: true });
  note(`screenshots: ${phoneShot}, ${desktopShot}`);
  assert.equal(await page.getByTestId('pause-banner').isVisible(), true, 'still paused');
  assert.equal(phone.frames.resumes().length + desktop.frames.resumes().length, 0);
}

async function sliderMoves(t) {
  const { phone, page } = t;
  const before = await previewState(page);
  const slider = page.getByTestId('layer-slider');
  await slider.scrollIntoViewIfNeeded();
  await slider.focus();
  await page.keyboard.press(Number(before.slider.value) > 0 ? 'Home' : 'End');
  const moved = await waitUntil('another layer in the preview', async () => {
    const s = await previewState(page);
    return s.slider.value !== before.slider.value && s.label !== before.label ? s : null;
  });
  note(`slider ${before.slider.value} → ${moved.slider.value}: "${before.label}" → "${moved.label}"`);
  assert.doesNotMatch(moved.label, /live/);
  assert.notEqual(moved.d, before.d, 'another layer\'s paths are drawn');
  assert.equal(moved.follow, true, '"Follow live" is offered');
  await page.getByTestId('follow-live').tap();
  const back = await waitUntil('the live layer again', async () => {
    const s = await previewState(page);
    return s.slider.value === before.slider.value ? s : null;
  });
  assert.equal(back.label, before.label);
  assert.equal(back.follow, false);
  assert.equal(phone.frames.resumes().length, 0, 'the preview sends nothing');
}

async function firstTapArms(t) {
  const { phone, page } = t;
  await page.evaluate(() => window.scrollTo(0, 0));
  const confirm = page.getByTestId('confirm-button');
  const sentBefore = phone.frames.sent.length;
  await confirm.tap();
  await waitUntil('the armed button', async () => (await confirm.getAttribute('data-armed')) === 'true');
  const text = await confirm.textContent();
  note(`after the first tap: "${text}"`);
  assert.match(text, /^Tap again to confirm: mesh placed$/);
  assert.equal(await confirm.evaluate((e) => e.classList.contains('armed')), true);
  await page.screenshot({ path: path.join(run.tmp, 'armed-phone.png'), scale: 'css' });
  await sleep(1000); // past MIN_SECOND_TAP_MS, well within CONFIRM_WINDOW_MS
  assert.equal(phone.frames.resumes().length, 0, 'the first tap sent job.resume');
  const methods = phone.frames.sent.slice(sentBefore).map((f) => f.msg && f.msg.method);
  assert.ok(!methods.includes('job.resume'), 'sent: ' + methods.join(', '));
  assert.equal(await page.getByTestId('pause-banner').isVisible(), true);
}

async function secondTapSends(t) {
  const { phone, page, desktop, jobId } = t;
  const confirm = page.getByTestId('confirm-button');
  await confirm.tap();
  const resumes = await waitUntil('a job.resume frame', () => {
    const r = phone.frames.resumes();
    return r.length ? r : null;
  }, 5000, 20);
  await sleep(500);
  const all = phone.frames.resumes();
  note(`sent: ${JSON.stringify(all)}`);
  assert.equal(all.length, 1, 'one job.resume');
  assert.equal(resumes[0].jsonrpc, '2.0');
  assert.deepEqual(resumes[0].params, { job: jobId, confirm: 'mesh-placed' });
  await page.getByTestId('pause-banner').waitFor({ state: 'hidden', timeout: 15_000 });
  await desktop.page.getByTestId('pause-banner').waitFor({ state: 'hidden', timeout: 15_000 });
  await waitUntil('printing again', async () => (await readProgress(page)).state === 'printing');
}

async function jobEndsDone(t) {
  const { page, jobId } = t;
  const row = page.locator(`[data-testid=job-row][data-job="${jobId}"] .status-pill`);
  await waitUntil('"done" in the jobs table', async () => (await row.textContent()) === 'done', 180_000, 500);
  const p = await waitUntil('the printer idle again', async () => {
    const r = await readProgress(page);
    return r.state === 'idle' ? r : null;
  }, 15_000);
  note(`printer-state "${p.pill}", job-percent ${p.percentText}, jobs table "done"`);
  const job = await (await fetch(base() + 'api/job', { headers: { 'X-Api-Key': run.key } })).json();
  note(`/api/job: state ${job.state}, completion ${job.progress && job.progress.completion}`);
  assert.equal(job.state, 'Operational');
  const events = journal(jobId);
  assert.equal(events[events.length - 1].event, 'done');
  assert.equal(events[events.length - 1].state, 'done');
}

async function journalNamesKey(t) {
  const { phone, desktop, jobId } = t;
  const events = journal(jobId);
  const confirmed = events.filter((e) => e.event === 'confirmed');
  note(`confirmed: ${JSON.stringify(confirmed)}`);
  assert.equal(confirmed.length, 1, 'exactly one confirmed event');
  assert.equal(confirmed[0].kind, 'mesh-placed');
  assert.equal(confirmed[0].user.name, 'phone');
  assert.equal(confirmed[0].user.via, 'web');
  const submitted = events.find((e) => e.event === 'submitted');
  assert.equal(submitted.user.name, 'phone', 'the upload was submitted by the key too');
  assert.equal(events.filter((e) => e.event === 'resumed').length, 1);
  assert.equal(phone.frames.resumes().length, 1, 'no job.resume after the second tap');
  assert.equal(desktop.frames.resumes().length, 0, 'the desktop sent no job.resume');
}

async function noProblems(t) {
  const { phone, desktop } = t;
  const problems = phone.problems.concat(desktop.problems);
  for (const p of problems) note(p);
  assert.deepEqual(problems, []);
}

async function daemonStops() {
  const exit = await stopDaemon();
  assert.deepEqual({ code: exit.code, killed: !!exit.killed }, { code: 0, killed: false }, JSON.stringify(exit));
}

// ------------------------------------------------------------------ the run

async function cleanup() {
  if (browserRun.browser) {
    await browserRun.browser.close().catch(() => {});
    browserRun.browser = null;
  }
  await stopDaemon();
}

async function main() {
  run.tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'zipfab-web-'));
  console.log(`page test: ${ZIPFABD}, ${CHROMIUM}, time_scale ${TIME_SCALE}, in ${run.tmp}`);
  let failure = null;
  const watchdog = setTimeout(() => {
    failure = failure || new Error(`the whole test took more than ${WHOLE_TEST_MS / 1000} s`);
    finish(failure);
  }, WHOLE_TEST_MS);
  for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP']) {
    process.on(signal, () => finish(new Error('stopped by ' + signal)));
  }
  process.on('uncaughtException', (err) => finish(err));
  process.on('unhandledRejection', (err) => finish(err instanceof Error ? err : new Error(String(err))));
  try {
    await test();
  } catch (err) {
    failure = err;
  }
  clearTimeout(watchdog);
  await finish(failure);
}

// Reports the outcome once (a failure: its step, screenshots, zipfabd's log), stops zipfabd and
// exits.
async function finish(failure) {
  if (steps.finishing) return;
  steps.finishing = true;
  if (failure) {
    console.log(`FAIL${failure.step ? ' in "' + failure.step + '"' : ''}: ${failure.stack || failure}`);
    await saveFailureScreenshots();
  }
  await cleanup().catch((err) => console.log('cleanup: ' + err.message));
  if (failure) {
    console.log(`zipfabd's log: ${run.log}`);
    console.log(tail(run.log, 20));
    console.log(`kept ${run.tmp}`);
    console.log(`page test: ${steps.passed} steps passed, then a failure (${seconds(steps.started)})`);
    process.exit(1);
  }
  if (process.env.ZIPFAB_KEEP_TMP === '1') console.log(`kept ${run.tmp}`);
  else fs.rmSync(run.tmp, { recursive: true, force: true });
  console.log(`page test: ${steps.passed} steps passed (${seconds(steps.started)})`);
  process.exit(0);
}

main();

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
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (err) {
  console.log(`FAIL: cannot load playwright-core (${err.message.split('\n')[0]}): run npm ci --prefix tests/web`);
  process.exit(1);
}

const here = path.dirname(fileURLToPath(import.meta.url));
const SOURCE = path.resolve(process.env.ZIPFAB_SOURCE_DIR || path.join(here, '..', '..'));
const BINARY = path.resolve(process.env.ZIPFAB_BINARY_DIR || path.join(SOURCE, 'build'));
const ZIPFABD = path.join(BINARY, 'daemon', 'zipfabd');
const ZIPFAB = path.join(BINARY, 'tools', 'zipfab');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const DESIGN = path.join(SOURCE, 'examples', 'table-leg.yaml');
// 0.02: about 12 s of printing before the mesh pause and 40 s after it (measured on the table leg).
const TIME_SCALE = Number(process.env.ZIPFAB_WEB_TEST_TIME_SCALE || '0.02');
const WHOLE_TEST_MS = 240_000; // below ctest's TIMEOUT, so that a hang is reported here
const MESH = 'fiberglass window screen 0.3 mm';
const PHONE = { width: 390, height: 844 };
const DESKTOP = { width: 1280, height: 800 };

const started = Date.now();
let passed = 0;
const seconds = (since) => ((Date.now() - since) / 1000).toFixed(1) + ' s';
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const note = (text) => console.log('     ' + text);

async function step(name, fn) {
  const t0 = Date.now();
  try {
    const result = await fn();
    passed++;
    console.log(`PASS ${name} (${seconds(t0)})`);
    return result;
  } catch (err) {
    if (finishing) throw err; // stopped from outside: the cause is printed already
    console.log(`FAIL ${name} (${seconds(t0)})`);
    err.step = name;
    throw err;
  }
}

// Polls `probe` until it returns something truthy; the error names `what` and the last value.
async function waitUntil(what, probe, timeoutMs = 15_000, intervalMs = 200) {
  const deadline = Date.now() + timeoutMs;
  let last;
  for (;;) {
    try {
      last = await probe();
      if (last) return last;
    } catch (err) {
      last = 'error: ' + err.message.split('\n')[0];
    }
    if (Date.now() > deadline) {
      throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what} (last: ${JSON.stringify(last)})`);
    }
    await sleep(intervalMs);
  }
}

// ------------------------------------------------------------------ the daemon

const run = {
  tmp: null,
  config: null,
  state: null,
  log: null,
  port: 0,
  key: null,
  daemon: null,
  daemonExit: null, // {code, signal} once it exited
  simPids: new Set(),
  browser: null,
  pages: {}, // label → page
  closing: false,
};

function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.unref();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

// The binaries may be relinked by a build running beside the test: wait until each is an
// executable that has not changed for a few seconds.
async function settledBinary(file) {
  await waitUntil(`${file} (built, executable, unchanged for 3 s)`, () => {
    const st = fs.statSync(file);
    fs.accessSync(file, fs.constants.X_OK);
    return Date.now() - st.mtimeMs > 3000;
  }, 180_000, 500);
}

function runCommand(file, args) {
  return new Promise((resolve) => {
    const child = spawn(file, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    child.stdout.on('data', (d) => (out += d));
    child.stderr.on('data', (d) => (err += d));
    child.on('error', (e) => resolve({ code: -1, out, err: err + e.message }));
    child.on('close', (code) => resolve({ code, out, err }));
  });
}

function writeConfig() {
  run.state = path.join(run.tmp, 'state');
  run.config = path.join(run.tmp, 'zipfabd.yaml');
  run.log = path.join(run.tmp, 'zipfabd.log');
  fs.writeFileSync(run.config, [
    `state_dir: ${run.state}`,
    `socket: ${path.join(run.tmp, 'zipfabd.sock')}`,
    'group: ""',
    'log_level: debug',
    'printers:',
    '  - name: sim1',
    '    port: sim',
    '    profile: prusa-mk4',
    '    material: pla',
    '    window: ping-pong',
    `    sim: {time_scale: ${TIME_SCALE}, heat_time_scale: 0}`,
    'http:',
    `  listen: 127.0.0.1:${run.port}`,
    '',
  ].join('\n'));
}

async function createKey() {
  for (let attempt = 1; ; attempt++) {
    await settledBinary(ZIPFAB);
    const r = await runCommand(ZIPFAB, ['api-key', 'create', 'phone', '--config', run.config]);
    const key = r.out.split('\n')[0].trim();
    if (r.code === 0 && /^zfk_[0-9a-f]{64}$/.test(key)) return key;
    // 126/127/-1: the binary was being replaced; anything else is a real failure.
    if (attempt >= 5 || ![126, 127, -1].includes(r.code)) {
      throw new Error(`zipfab api-key create exited ${r.code}: ${r.out}${r.err}`);
    }
    await sleep(5000);
  }
}

function rememberSimPid() {
  try {
    const pid = Number(fs.readFileSync(path.join(run.state, 'sim', 'sim1.pid'), 'utf8').trim());
    if (pid > 0) run.simPids.add(pid);
  } catch (_) {
    // not started (yet), or already gone
  }
}

async function apiVersion() {
  const res = await fetch(`http://127.0.0.1:${run.port}/api/version`, { headers: { 'X-Api-Key': run.key } });
  return res.status === 200 ? res.json() : null;
}

async function startDaemon() {
  for (let attempt = 1; ; attempt++) {
    await settledBinary(ZIPFABD);
    const log = fs.openSync(run.log, 'a');
    const child = spawn(ZIPFABD, ['--config', run.config], { stdio: ['ignore', log, log], env: process.env });
    fs.closeSync(log);
    run.daemon = child;
    run.daemonExit = null;
    child.on('exit', (code, signal) => (run.daemonExit = { code, signal }));
    child.on('error', (e) => (run.daemonExit = { code: -1, signal: null, error: e.message }));
    try {
      const version = await waitUntil('GET /api/version to answer 200', async () => {
        if (run.daemonExit) throw Object.assign(new Error('zipfabd exited: ' + JSON.stringify(run.daemonExit)), { exited: true });
        return apiVersion().catch(() => null);
      }, 20_000, 100);
      return version;
    } catch (err) {
      const code = run.daemonExit && run.daemonExit.code;
      if (attempt < 5 && [126, 127, -1].includes(code)) {
        await sleep(5000); // the binary was being replaced
        continue;
      }
      if (attempt < 5 && run.daemonExit && /cannot listen on .*in use/.test(tail(run.log, 5))) {
        run.port = await freePort(); // taken by another program since freePort() saw it free
        writeConfig();
        continue;
      }
      throw new Error(err.message + '\n' + tail(run.log, 30));
    }
  }
}

function processIsSim(pid) {
  try {
    return fs.readFileSync(`/proc/${pid}/cmdline`, 'utf8').includes('zipfab-sim');
  } catch (_) {
    return false;
  }
}

// SIGTERM, then SIGKILL after 15 s; then any zipfab-sim it left. Returns the exit.
async function stopDaemon() {
  const child = run.daemon;
  if (child && !run.daemonExit) {
    rememberSimPid();
    child.kill('SIGTERM');
    const deadline = Date.now() + 15_000;
    while (!run.daemonExit && Date.now() < deadline) await sleep(50);
    if (!run.daemonExit) {
      child.kill('SIGKILL');
      while (!run.daemonExit) await sleep(50);
      run.daemonExit.killed = true;
    }
  }
  for (const pid of run.simPids) {
    if (processIsSim(pid)) {
      try {
        process.kill(pid, 'SIGKILL');
        note(`killed a leftover zipfab-sim (pid ${pid})`);
      } catch (_) {
        // gone meanwhile
      }
    }
  }
  run.simPids.clear();
  return run.daemonExit;
}

function tail(file, lines) {
  try {
    const text = fs.readFileSync(file, 'utf8').trimEnd().split('\n');
    return text.slice(-lines).map((l) => '  | ' + l).join('\n');
  } catch (_) {
    return '  (no log)';
  }
}

function journal(job) {
  const file = path.join(run.state, 'jobs', String(job).padStart(6, '0'), 'events.jsonl');
  return fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
}

// ------------------------------------------------------------------ the browser

// Every JSON-RPC frame the page sends on its WebSockets (a reconnect opens another one).
function recordFrames(page) {
  const sent = [];
  page.on('websocket', (ws) => {
    ws.on('framesent', (frame) => {
      const text = typeof frame.payload === 'string' ? frame.payload : frame.payload.toString('utf8');
      let msg = null;
      try {
        msg = JSON.parse(text);
      } catch (_) {
        msg = null;
      }
      sent.push({ at: Date.now(), url: ws.url(), msg });
    });
  });
  return {
    sent,
    resumes: () => sent.filter((f) => f.msg && f.msg.method === 'job.resume').map((f) => f.msg),
  };
}

// Uncaught exceptions, console errors (a Content-Security-Policy violation is one) and HTTP
// errors, but those the test causes: /api/session before a login, the wrong key's login, and
// the browser's own /favicon.ico (the page has no icon).
const EXPECTED_HTTP_ERRORS = [
  { method: 'GET', path: '/api/session', status: 401 },
  { method: 'POST', path: '/api/login', status: 401 },
  { method: 'GET', path: '/favicon.ico', status: 404 },
];
function recordProblems(page, label) {
  const problems = [];
  page.on('pageerror', (err) => problems.push(`${label}: uncaught ${err.message}`));
  page.on('console', (msg) => {
    // A failed request is also logged as "Failed to load resource"; the response says which.
    if (msg.type() === 'error' && !msg.text().startsWith('Failed to load resource')) {
      problems.push(`${label}: console error: ${msg.text()}`);
    }
  });
  page.on('response', (res) => {
    if (res.status() < 400) return;
    const req = res.request();
    const url = new URL(res.url());
    const expected = EXPECTED_HTTP_ERRORS.some((e) => e.method === req.method() && e.path === url.pathname && e.status === res.status());
    if (!expected) problems.push(`${label}: HTTP ${res.status()} for ${req.method()} ${url.pathname}`);
  });
  page.on('requestfailed', (req) => {
    // The WebSocket and the page's fetches end with the browser, and a reload aborts what the
    // page before it was loading (ERR_ABORTED); any other failure counts.
    const why = (req.failure() && req.failure().errorText) || '';
    if (!run.closing && why !== 'net::ERR_ABORTED') problems.push(`${label}: request failed: ${req.method()} ${req.url()}: ${why}`);
  });
  return problems;
}

async function newPage(label, contextOptions) {
  const context = await run.browser.newContext(contextOptions);
  context.setDefaultTimeout(15_000);
  const page = await context.newPage();
  const frames = recordFrames(page);
  const problems = recordProblems(page, label);
  run.pages[label] = page;
  return { context, page, frames, problems };
}

const base = () => `http://127.0.0.1:${run.port}/`;

async function logIn(page, touch) {
  await page.goto(base());
  const key = page.getByTestId('login-key');
  await key.waitFor({ state: 'visible' });
  await key.fill(run.key);
  if (touch) await page.getByTestId('login-submit').tap();
  else await page.getByTestId('login-submit').click();
  await waitUntil('the session name "phone" in the top bar', async () =>
    (await page.getByTestId('session-name').textContent()) === 'phone');
  await waitUntil('the WebSocket to be live', async () =>
    (await page.getByTestId('connection-state').getAttribute('data-state')) === 'open');
  await waitUntil('the card of sim1', async () =>
    (await page.locator('[data-testid=printer-card][data-printer=sim1]').count()) === 1);
}

// What the card of sim1 shows of its job.
function readProgress(page) {
  return page.evaluate(() => {
    const card = document.querySelector('[data-testid=printer-card][data-printer=sim1]');
    const q = (id) => card && card.querySelector(`[data-testid="${id}"]`);
    const visible = (e) => !!e && !e.closest('[hidden]');
    const layerText = (q('job-layer') && q('job-layer').textContent) || '';
    const m = /layer (\d+) of (\d+)/.exec(layerText);
    return {
      state: card ? card.dataset.state : null,
      pill: q('printer-state') ? q('printer-state').textContent : null,
      shown: visible(q('job-progress')),
      percentText: q('job-percent') ? q('job-percent').textContent : null,
      percent: q('job-percent') ? parseFloat(q('job-percent').textContent) : NaN,
      value: q('job-progress') ? Number(q('job-progress').getAttribute('value')) : NaN,
      layer: m ? Number(m[1]) : null,
      layers: m ? Number(m[2]) : null,
    };
  });
}

function layoutImage(page) {
  return page.evaluate(() => {
    const img = document.querySelector('[data-testid=pause-layout]');
    if (!img) return null;
    return {
      src: img.getAttribute('src'),
      url: img.currentSrc || img.src,
      complete: img.complete,
      naturalWidth: img.naturalWidth,
      naturalHeight: img.naturalHeight,
      width: img.getBoundingClientRect().width,
      height: img.getBoundingClientRect().height,
      visible: !img.closest('[hidden]'),
    };
  });
}

function previewState(page) {
  return page.evaluate(() => {
    const svg = document.querySelector('[data-testid=layer-svg]');
    const slider = document.querySelector('[data-testid=layer-slider]');
    const label = document.querySelector('[data-testid=preview-label]');
    const follow = document.querySelector('[data-testid=follow-live]');
    const paths = svg ? Array.from(svg.querySelectorAll('path.extrusion')) : [];
    return {
      svg: !!svg,
      extrusions: paths.length,
      d: paths.map((p) => p.getAttribute('d') || '').join(' '),
      box: svg ? { w: svg.getBoundingClientRect().width, h: svg.getBoundingClientRect().height } : null,
      label: label ? label.textContent : null,
      slider: slider ? { value: slider.value, min: slider.min, max: slider.max, hidden: !!slider.closest('[hidden]') } : null,
      follow: follow ? !follow.closest('[hidden]') : false,
    };
  });
}

// No page scrolled sideways: nothing wider than the viewport.
function overflow(page) {
  return page.evaluate(() => ({
    scrollWidth: document.documentElement.scrollWidth,
    clientWidth: document.documentElement.clientWidth,
  }));
}

// ------------------------------------------------------------------ the test

async function test() {
  assert.ok(fs.existsSync(DESIGN), `${DESIGN} is missing (ZIPFAB_SOURCE_DIR?)`);
  assert.ok(fs.existsSync(CHROMIUM), `${CHROMIUM} is missing (apt-get install chromium, or set CHROMIUM)`);
  const shots = path.resolve(process.env.ZIPFAB_SCREENSHOT_DIR || run.tmp);
  fs.mkdirSync(shots, { recursive: true });

  await step('zipfabd starts with a key and answers GET /api/version', async () => {
    run.port = await freePort();
    writeConfig();
    run.key = await createKey();
    const version = await startDaemon();
    assert.match(version.text, /^OctoPrint /);
    note(`zipfabd on 127.0.0.1:${run.port}, log ${run.log}` + (process.env.ZIPFAB_WEB_DIR ? `, page from ${process.env.ZIPFAB_WEB_DIR}` : ''));
  });

  // The signals are this script's: it stops zipfabd before it exits (Playwright's own handlers
  // would close the browser and exit first).
  run.browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox'],
    handleSIGINT: false,
    handleSIGTERM: false,
    handleSIGHUP: false,
  });
  const phone = await newPage('phone', {
    viewport: PHONE,
    isMobile: true,
    hasTouch: true,
    deviceScaleFactor: 2,
  });
  const page = phone.page;

  await step('the page shows the login form', async () => {
    await page.goto(base());
    await page.getByTestId('login-key').waitFor({ state: 'visible' });
    assert.equal(await page.title(), 'zipfab');
    assert.equal(await page.locator('#app').isVisible(), false, 'the app is hidden before the login');
  });

  await step('a wrong key is refused on the form', async () => {
    await page.getByTestId('login-key').fill('zfk_' + '0'.repeat(64));
    await page.getByTestId('login-submit').tap();
    await waitUntil('the login error', async () => /invalid API key/.test((await page.getByTestId('login-error').textContent()) || ''));
    assert.equal(await page.getByTestId('login-error').isVisible(), true);
  });

  await step('logging in with the key opens the session and its WebSocket', async () => {
    await logIn(page, true);
    assert.equal(await page.getByTestId('login-key').isVisible(), false);
    assert.equal(await page.getByTestId('error-bar').isVisible(), false, 'an error is shown after the login');
  });

  let jobId = null;
  await step('the table leg uploads through the form (file, printer sim1, print)', async () => {
    await waitUntil('sim1 among the upload form\'s printers', async () =>
      page.getByTestId('upload-printer').evaluate((s) => Array.from(s.options).some((o) => o.value === 'sim1')));
    await page.getByTestId('upload-file').setInputFiles(DESIGN);
    await page.getByTestId('upload-printer').selectOption('sim1');
    await page.getByTestId('upload-print').setChecked(true);
    await page.getByTestId('upload-submit').tap();
    const status = page.getByTestId('upload-status');
    const text = await waitUntil('the upload status to report the job', async () => {
      const t = (await status.textContent()) || '';
      return /^Uploaded |failed/.test(t) ? t : null;
    }, 30_000);
    note(`upload-status: "${text}"`);
    assert.match(text, /^Uploaded table-leg\.yaml: job #(\d+) table-leg/);
    assert.equal(await status.evaluate((e) => e.classList.contains('is-error')), false);
    jobId = Number(/job #(\d+)/.exec(text)[1]);
    await waitUntil('the job in the jobs table', async () =>
      (await page.locator(`[data-testid=job-row][data-job="${jobId}"]`).count()) === 1);
  });

  let firstProgress = null;
  await step('the progress advances while it prints (job-progress, job-percent, job-layer)', async () => {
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
    firstProgress = first;
  });

  await step('the mesh pause: banner, message naming the mesh, layout image from the job\'s files', async () => {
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
  });

  await step('the layer preview draws the live layer\'s paths', async () => {
    const p = await waitUntil('the layer preview with extrusion paths', async () => {
      const s = await previewState(page);
      return s.svg && s.extrusions > 0 && s.d.length > 50 && s.slider && !s.slider.hidden ? s : null;
    }, 30_000);
    note(`preview: "${p.label}", ${p.extrusions} extrusion path(s), ${p.d.length} bytes of path data, slider ${p.slider.value} of 0..${p.slider.max}`);
    assert.match(p.label, /^Layer \d+ of \d+/);
    assert.match(p.label, /live/);
    assert.ok(p.box.w > 100 && p.box.h > 50, 'the drawing has a size');
  });

  let desktop = null;
  await step('screenshots of the pause: phone 390×844, desktop 1280×800 (logged in, reloaded)', async () => {
    desktop = await newPage('desktop', { viewport: DESKTOP, deviceScaleFactor: 1 });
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
  });

  await step('the layer slider shows another layer, "Follow live" goes back', async () => {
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
  });

  await step('a first tap on "Mesh placed" sends no job.resume and asks for a second tap', async () => {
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
  });

  await step('the second tap sends exactly one job.resume with confirm "mesh-placed"', async () => {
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
  });

  await step('the job resumes and ends "done" (jobs table, printer state, /api/job)', async () => {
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
  });

  await step('the journal names the key: one "confirmed", by phone via the web', async () => {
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
  });

  await step('no uncaught errors, console errors or unexpected HTTP errors on either page', async () => {
    const problems = phone.problems.concat(desktop.problems);
    for (const p of problems) note(p);
    assert.deepEqual(problems, []);
  });

  run.closing = true;
  await run.browser.close();
  run.browser = null;

  await step('zipfabd stops on SIGTERM with status 0', async () => {
    const exit = await stopDaemon();
    assert.deepEqual({ code: exit.code, killed: !!exit.killed }, { code: 0, killed: false }, JSON.stringify(exit));
  });
}

async function saveFailureScreenshots() {
  for (const [label, page] of Object.entries(run.pages)) {
    try {
      if (page.isClosed()) continue;
      const file = path.join(run.tmp, `failure-${label}.png`);
      await page.screenshot({ path: file, fullPage: true, timeout: 5000 });
      console.log(`     screenshot: ${file}`);
    } catch (_) {
      // the browser is gone
    }
  }
}

async function cleanup() {
  if (run.browser) {
    await run.browser.close().catch(() => {});
    run.browser = null;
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

let finishing = false;
async function finish(failure) {
  if (finishing) return;
  finishing = true;
  if (failure) {
    console.log(`FAIL${failure.step ? ' in "' + failure.step + '"' : ''}: ${failure.stack || failure}`);
    await saveFailureScreenshots();
  }
  await cleanup().catch((err) => console.log('cleanup: ' + err.message));
  if (failure) {
    console.log(`zipfabd's log: ${run.log}`);
    console.log(tail(run.log, 20));
    console.log(`kept ${run.tmp}`);
    console.log(`page test: ${passed} steps passed, then a failure (${seconds(started)})`);
    process.exit(1);
  }
  if (process.env.ZIPFAB_KEEP_TMP === '1') console.log(`kept ${run.tmp}`);
  else fs.rmSync(run.tmp, { recursive: true, force: true });
  console.log(`page test: ${passed} steps passed (${seconds(started)})`);
  process.exit(0);
}

main();

// The page test's browser: headless Chromium through playwright-core, its pages with every
// JSON-RPC frame they send and every problem they show recorded, and the steps and readings
// the test repeats on them: logging in, uploading, the card's progress, the pause's layout
// image, the layer preview, sideways scrolling, screenshots after a failure.
import path from 'node:path';
import { waitUntil } from './step_runner.mjs';
import { run, base } from './daemon_harness.mjs';

let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (err) {
  console.log(`FAIL: cannot load playwright-core (${err.message.split('\n')[0]}): run npm ci --prefix tests/web`);
  process.exit(1);
}

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

export const browserRun = {
  browser: null,
  pages: {}, // label → page
  closing: false,
};

// The signals are the test's: it stops zipfabd before it exits (Playwright's own handlers
// would close the browser and exit first).
export async function launchBrowser() {
  browserRun.browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox'],
    handleSIGINT: false,
    handleSIGTERM: false,
    handleSIGHUP: false,
  });
}

// Closes the browser; its pages' failed requests no longer count from here on.
export async function closeBrowser() {
  browserRun.closing = true;
  await browserRun.browser.close();
  browserRun.browser = null;
}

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
    if (!browserRun.closing && why !== 'net::ERR_ABORTED') problems.push(`${label}: request failed: ${req.method()} ${req.url()}: ${why}`);
  });
  return problems;
}

export async function newPage(label, contextOptions) {
  const context = await browserRun.browser.newContext(contextOptions);
  context.setDefaultTimeout(15_000);
  const page = await context.newPage();
  const frames = recordFrames(page);
  const problems = recordProblems(page, label);
  browserRun.pages[label] = page;
  return { context, page, frames, problems };
}

export async function logIn(page, touch) {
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

// Uploads `file` through the form to sim1, to print; returns the upload status once it tells.
export async function uploadFile(page, file) {
  await waitUntil('sim1 among the upload form\'s printers', async () =>
    page.getByTestId('upload-printer').evaluate((s) => Array.from(s.options).some((o) => o.value === 'sim1')));
  await page.getByTestId('upload-file').setInputFiles(file);
  await page.getByTestId('upload-printer').selectOption('sim1');
  await page.getByTestId('upload-print').setChecked(true);
  await page.getByTestId('upload-submit').tap();
  const status = page.getByTestId('upload-status');
  return waitUntil('the upload status to report the job', async () => {
    const t = (await status.textContent()) || '';
    return /^Uploaded |failed/.test(t) ? t : null;
  }, 30_000);
}

// What the card of sim1 shows of its job.
export function readProgress(page) {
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

export function layoutImage(page) {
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

export function previewState(page) {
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
export function overflow(page) {
  return page.evaluate(() => ({
    scrollWidth: document.documentElement.scrollWidth,
    clientWidth: document.documentElement.clientWidth,
  }));
}

export async function saveFailureScreenshots() {
  for (const [label, page] of Object.entries(browserRun.pages)) {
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

/*
 * app.js: zipfabd's web page. Plain ES2020, no framework, no build step.
 *
 * Everything on screen is render(state): a function of the state object alone (the DOM nodes
 * it keeps between calls are a cache, keyed by printer and by what they show). The network
 * code (session, WebSocket JSON-RPC, uploads, G-code fetches) changes `state` and calls
 * update(), which renders and then starts whatever the new state needs (effects()).
 * window.zipfab = {state, render, update, actions, view} is there for tests and harnesses;
 * a page whose <body> has data-noboot does not connect by itself.
 */
(function () {
  'use strict';

  const CONFIRM_WINDOW_MS = 5000; // the second tap must come within this
  const MIN_SECOND_TAP_MS = 350; // a second tap sooner than this is a bounce, not a decision
  const DEFAULT_BED = { width: 250, depth: 210 };
  const RPC_TIMEOUT_MS = 20000;
  const BACKOFF_MS = [1000, 2000, 4000, 8000, 15000];
  const MAX_ERRORS = 4;
  const UPLOAD_EXTENSIONS = ['.yaml', '.yml', '.stl', '.3mf', '.obj', '.gcode'];
  const ENDED = new Set(['done', 'cancelled', 'failed', 'interrupted']);
  const CONFIRM_LABELS = {
    'mesh-placed': 'Mesh placed',
    'bed-cleared': 'Bed cleared',
    resume: 'Resume',
  };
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

  // ------------------------------------------------------------------ state

  const state = {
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

  // ------------------------------------------------------------------ small helpers

  function el(tag, props) {
    const e = document.createElement(tag);
    if (props) {
      for (const key of Object.keys(props)) {
        const v = props[key];
        if (v === null || v === undefined || v === false) continue;
        if (key === 'class') e.className = v;
        else if (key === 'text') e.textContent = String(v);
        else if (key === 'testid') e.setAttribute('data-testid', v);
        else if (key.startsWith('on') && typeof v === 'function') e.addEventListener(key.slice(2), v);
        else e.setAttribute(key, v === true ? '' : String(v));
      }
    }
    for (let i = 2; i < arguments.length; i++) {
      const c = arguments[i];
      if (c === null || c === undefined || c === false) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }
  function setText(e, text) {
    const t = text === null || text === undefined ? '' : String(text);
    if (e.textContent !== t) e.textContent = t;
  }
  function show(e, visible) {
    if (e.hidden === !!visible) e.hidden = !visible;
  }
  function setClass(e, name, on) {
    e.classList.toggle(name, !!on);
  }
  function setAttr(e, name, value) {
    if (value === null || value === undefined || value === false) {
      if (e.hasAttribute(name)) e.removeAttribute(name);
    } else {
      const v = value === true ? '' : String(value);
      if (e.getAttribute(name) !== v) e.setAttribute(name, v);
    }
  }
  function num(v) {
    return typeof v === 'number' && Number.isFinite(v) ? v : null;
  }
  function pad2(n) {
    return String(n).padStart(2, '0');
  }
  function basename(path) {
    const s = String(path || '');
    return s.slice(s.lastIndexOf('/') + 1);
  }
  // /api/jobs/ID/files/REL, each part of REL encoded (relative to the page, so a reverse proxy
  // may serve it under a prefix).
  function fileUrl(jobId, rel, download) {
    const parts = String(rel || '').split('/').filter((p) => p !== '' && p !== '.').map(encodeURIComponent);
    return 'api/jobs/' + encodeURIComponent(String(jobId)) + '/files/' + parts.join('/') + (download ? '?download=1' : '');
  }

  function durationText(seconds) {
    const s = Math.max(0, Math.round(seconds));
    if (s < 60) return s + ' s';
    const m = Math.round(s / 60);
    if (m < 60) return m + ' min';
    return Math.floor(m / 60) + ' h ' + pad2(m % 60) + ' min';
  }
  function clockText(ms, nowMs) {
    const d = new Date(ms);
    const hm = pad2(d.getHours()) + ':' + pad2(d.getMinutes());
    if (Math.abs(ms - nowMs) < 20 * 3600 * 1000 && new Date(nowMs).getDate() === d.getDate()) return hm;
    return d.toLocaleDateString(undefined, { weekday: 'short' }) + ' ' + hm;
  }
  // "2026-12-15T05:01:02.345Z" → {date: "2026-12-15", time: "05:01:02"} in local time.
  function timeParts(iso) {
    if (!iso) return { date: '', time: '–' };
    const d = new Date(iso);
    if (Number.isNaN(d.getTime())) return { date: '', time: String(iso) };
    return {
      date: d.getFullYear() + '-' + pad2(d.getMonth() + 1) + '-' + pad2(d.getDate()),
      time: pad2(d.getHours()) + ':' + pad2(d.getMinutes()) + ':' + pad2(d.getSeconds()),
    };
  }
  function temperatureText(t) {
    if (!t || num(t.actual_c) === null) return '–';
    const actual = Math.round(t.actual_c);
    const target = num(t.target_c);
    if (target === null) return actual + ' °C';
    if (target <= 0) return actual + ' °C · off';
    return actual + ' / ' + Math.round(target) + ' °C';
  }
  function userText(user) {
    if (user === null || user === undefined) return '';
    if (typeof user === 'string') return user;
    if (typeof user === 'object') {
      if (user.name) return String(user.name);
      if (user.key) return 'key ' + user.key;
      if (user.uid !== undefined) return 'uid ' + user.uid;
    }
    return String(user);
  }

  // ------------------------------------------------------------------ view model (pure)

  function confirmationOf(job) {
    if (!job) return null;
    if (Object.prototype.hasOwnProperty.call(job, 'confirm')) return job.confirm || null;
    if (job.status === 'awaiting-bed-clear') return 'bed-cleared';
    if (job.status !== 'paused') return null;
    return job.pause_reason === 'mesh' ? 'mesh-placed' : 'resume';
  }

  function bedOf(status) {
    const b = status && (status.bed_size_mm || status.bed_mm);
    if (Array.isArray(b) && b.length >= 2 && b[0] > 0 && b[1] > 0) return { width: b[0], depth: b[1] };
    if (b && typeof b === 'object') {
      const w = num(b.x) || num(b.width) || num(b.width_mm);
      const d = num(b.y) || num(b.depth) || num(b.depth_mm);
      if (w > 0 && d > 0) return { width: w, depth: d };
    }
    return DEFAULT_BED;
  }

  // The layout artifact for a plate: one naming the plate if there are several, else the first.
  function layoutOf(detail, plate) {
    const layouts = ((detail && detail.artifacts) || []).filter((a) => a && a.role === 'layout' && a.file);
    if (!layouts.length) return null;
    const re = new RegExp('plate[-_ ]?0*' + plate + '(?!\\d)', 'i');
    return layouts.find((a) => re.test(a.file)) || layouts[0];
  }

  function bannerOf(s, name) {
    const st = s.status[name];
    const job = st && st.job;
    if (!job) return null;
    const confirm = confirmationOf(job);
    const waiting = job.status === 'paused' || job.status === 'awaiting-bed-clear' || st.state === 'awaiting-bed-clear';
    if (!confirm || !waiting) return null;
    const plate = Math.max(1, job.plate || 1);
    const plates = Math.max(1, job.plates || 1);
    const meshName = job.mesh || '';
    const b = {
      job: job.id,
      confirm: confirm,
      kicker: '',
      title: '',
      todo: '',
      message: job.pause_message || job.message || '',
      attention: job.attention || null,
      recover: null,
      layout: null,
      label: CONFIRM_LABELS[confirm] || confirm,
    };
    if (confirm === 'mesh-placed') {
      b.kicker = 'Mesh pause · plate ' + plate + (plates > 1 ? ' of ' + plates : '');
      b.title = 'Lay the mesh';
      b.todo = 'Lay the ' + (meshName || 'mesh') + ' over plate ' + plate + ' and pull it taut. Keep it clear of the nozzle’s path to the part.';
    } else if (confirm === 'bed-cleared') {
      b.kicker = plate > 1 ? 'Plate ' + (plate - 1) + ' done' : 'Before plate 1';
      b.title = 'Clear the bed';
      b.todo = plate > 1
        ? 'Take the print off and check the bed is clean for plate ' + plate + ' of ' + plates + '.'
        : 'Take any print off and check the bed is clean before plate 1' + (plates > 1 ? ' of ' + plates : '') + '.';
    } else {
      const reason = job.pause_reason;
      b.kicker = 'Paused' + (reason ? ' · ' + reason : '');
      if (reason === 'printer-not-responding') {
        b.title = 'Printer not responding';
        b.todo = 'No reply from the printer. Check its cable and power; nothing was lost. Resume once it answers.';
      } else if (reason === 'stray-command') {
        b.title = 'Look at the part';
        b.todo = 'The printer ran a line zipfab did not number: a move may have run out of order. A blob you can pick off: resume. A shifted or torn layer: cancel.';
      } else {
        b.title = 'Paused';
        b.todo = 'Paused by an operator or the firmware. Resume when ready.';
      }
    }
    if (b.message === b.todo) b.message = '';
    if (b.attention) {
      // Heaters off: reheat or rehome; a lost position: rehome only (the "paused" event says
      // which; without it both are offered and zipfabd refuses the wrong one).
      const info = s.attention[job.id] || {};
      b.recover = info.position_lost ? ['rehome'] : ['reheat', 'rehome'];
      b.title = 'Needs attention';
    }
    // The layout shows where the mesh (or the next plate's parts) go; not for other pauses.
    const detail = s.jobDetails[job.id];
    const layout = confirm !== 'resume' ? layoutOf(detail, plate) : null;
    if (layout) {
      const url = fileUrl(job.id, layout.file);
      if (!s.brokenImages[url]) b.layout = { url: url, description: layout.description || 'Layout', file: layout.file };
    }
    return b;
  }

  function gcodeKey(jobId, plate) {
    return jobId + '/' + plate;
  }

  // What the layer preview of a printer needs, or null when it shows none.
  function previewOf(s, name) {
    const st = s.status[name];
    const job = st && st.job;
    if (!job || (job.status !== 'printing' && job.status !== 'paused')) return null;
    const plate = Math.max(1, job.plate || 1);
    const detail = s.jobDetails[job.id];
    const plateInfo = detail && Array.isArray(detail.plates) ? detail.plates[plate - 1] || detail.plates.find((p) => p.number === plate) : null;
    const p = Object.assign({ layer: null, travels: false, features: false, zoom: true }, s.preview[name]);
    const out = {
      key: null,
      status: 'waiting',
      error: null,
      model: null,
      layers: 0,
      current: -1,
      index: -1,
      follow: p.layer === null,
      travels: p.travels,
      features: p.features,
      zoom: p.zoom,
      bed: bedOf(st),
      jobLayers: job.layers || 0,
    };
    if (!detail) return out;
    if (!plateInfo || !plateInfo.gcode) {
      out.status = 'none';
      return out;
    }
    out.key = gcodeKey(job.id, plate);
    const g = s.gcode[out.key];
    if (!g || g.status === 'loading') {
      out.status = 'loading';
      return out;
    }
    if (g.status === 'error') {
      out.status = 'error';
      out.error = g.error;
      return out;
    }
    const model = g.model;
    out.status = 'ready';
    out.model = model;
    out.layers = model.layers.length;
    const G = window.GcodeLayers;
    out.current = Math.max(model.layers.length ? 0 : -1, G.layerIndexOfNumber(model, num(job.layer) === null ? -1 : job.layer));
    out.index = p.layer === null ? out.current : Math.max(0, Math.min(out.layers - 1, p.layer));
    if (out.index === out.current) out.follow = true;
    return out;
  }

  function printerStateText(st) {
    if (!st) return 'unknown';
    const job = st.job;
    let text = st.state || 'unknown';
    if (job && job.status === 'paused' && job.pause_reason) text += ' · ' + job.pause_reason;
    return text;
  }

  function connectionText(s) {
    switch (s.connection.status) {
      case 'open':
        return 'live';
      case 'connecting':
        return 'connecting…';
      case 'reconnecting':
        return 'reconnecting…';
      default:
        return 'offline';
    }
  }

  function eventDetails(ev) {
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

  const view = { bannerOf, previewOf, confirmationOf, layoutOf, bedOf, fileUrl, durationText, eventDetails, temperatureText };

  // ------------------------------------------------------------------ render

  const dom = {}; // fixed elements, found once
  const cards = new Map(); // printer name → card elements

  function initDom() {
    if (dom.ready) return;
    const $ = (id) => document.getElementById(id);
    Object.assign(dom, {
      ready: true,
      boot: $('boot'),
      session: $('session'),
      sessionName: $('session-name'),
      conn: $('connection-state'),
      logout: $('logout'),
      errorBar: $('error-bar'),
      login: $('login'),
      loginForm: $('login-form'),
      loginKey: $('login-key'),
      loginError: $('login-error'),
      loginSubmit: $('login-submit'),
      app: $('app'),
      printers: $('printers'),
      uploadForm: $('upload-form'),
      uploadFile: $('upload-file'),
      uploadPrinter: $('upload-printer'),
      uploadMesh: $('upload-mesh'),
      uploadPrint: $('upload-print'),
      uploadSubmit: $('upload-submit'),
      uploadProgress: $('upload-progress'),
      uploadStatus: $('upload-status'),
      jobsBody: $('jobs-body'),
      jobsEmpty: $('jobs-empty'),
      jobDetail: $('job-detail'),
    });
    dom.logout.addEventListener('click', () => actions.logout());
    dom.loginForm.addEventListener('submit', (ev) => {
      ev.preventDefault();
      actions.login(dom.loginKey.value.trim());
    });
    dom.uploadForm.addEventListener('submit', (ev) => {
      ev.preventDefault();
      actions.upload();
    });
  }

  function render(s) {
    initDom();
    const loggedIn = s.session.status === 'ok';
    show(dom.boot, s.session.status === 'checking');
    show(dom.login, s.session.status === 'login');
    show(dom.app, loggedIn);
    show(dom.session, loggedIn);
    setText(dom.sessionName, s.session.name ? s.session.name : '');
    setText(dom.conn, connectionText(s));
    dom.conn.dataset.state = s.connection.status;
    renderErrors(s);
    renderLogin(s);
    if (!loggedIn) return;
    renderPrinters(s);
    renderUpload(s);
    renderJobs(s);
    renderJobDetail(s);
  }

  function renderErrors(s) {
    const sig = JSON.stringify(s.errors);
    show(dom.errorBar, s.errors.length > 0);
    if (dom.errorBar.dataset.sig === sig) return;
    dom.errorBar.dataset.sig = sig;
    dom.errorBar.replaceChildren(
      ...s.errors.map((e) =>
        el('div', { class: 'error-item' },
          el('span', { class: 'error-text', testid: 'error-text' }, e.text + (e.count > 1 ? ' (×' + e.count + ')' : '')),
          el('button', { type: 'button', class: 'error-dismiss', testid: 'error-dismiss', 'aria-label': 'Dismiss', onclick: () => actions.dismissError(e.id) }, '×'))
      )
    );
  }

  function renderLogin(s) {
    setText(dom.loginError, s.login.error || '');
    show(dom.loginError, !!s.login.error);
    dom.loginSubmit.disabled = s.login.busy;
    setText(dom.loginSubmit, s.login.busy ? 'Logging in…' : 'Log in');
  }

  // --- printer cards

  function makeCard(name) {
    const c = {};
    c.root = el('article', { class: 'card', testid: 'printer-card', 'data-printer': name });
    // The banner: what the printer waits for, big.
    c.kicker = el('p', { class: 'banner-kicker' });
    c.title = el('p', { class: 'banner-title' });
    c.todo = el('p', { class: 'banner-todo' });
    c.message = el('p', { class: 'banner-message', testid: 'pause-message' });
    c.attention = el('p', { class: 'banner-attention', testid: 'attention-message' });
    c.layoutImg = el('img', { class: 'banner-layout-img', testid: 'pause-layout', alt: '', decoding: 'async' });
    c.layoutImg.addEventListener('error', () => actions.imageBroken(c.layoutImg.getAttribute('src')));
    c.layoutCaption = el('figcaption', { class: 'banner-layout-caption' });
    c.layout = el('figure', { class: 'banner-layout' }, c.layoutImg, c.layoutCaption);
    c.confirm = el('button', { type: 'button', class: 'btn btn-confirm', testid: 'confirm-button' });
    c.confirm.addEventListener('click', () => actions.tapConfirm(name));
    c.reheat = el('button', { type: 'button', class: 'btn btn-confirm btn-recover', testid: 'recover-reheat' });
    c.reheat.addEventListener('click', () => actions.tapRecover(name, 'reheat'));
    c.rehome = el('button', { type: 'button', class: 'btn btn-confirm btn-recover', testid: 'recover-rehome' });
    c.rehome.addEventListener('click', () => actions.tapRecover(name, 'rehome'));
    c.recover = el('div', { class: 'banner-recover' }, c.reheat, c.rehome);
    c.banner = el('div', { class: 'banner', testid: 'pause-banner', role: 'alert' },
      c.kicker, c.title, c.attention, c.todo, c.message, c.layout, c.confirm, c.recover);

    c.name = el('h2', { class: 'printer-name' }, name);
    c.state = el('span', { class: 'state-pill', testid: 'printer-state' });
    c.head = el('header', { class: 'card-head' }, c.name, c.state);
    c.linkError = el('p', { class: 'link-error', testid: 'link-error' });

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

    c.info = el('div', { class: 'card-info' }, c.job, c.noJob, c.temps, c.tempAge, c.actions);

    // The layer preview.
    c.previewTitle = el('p', { class: 'preview-label', testid: 'preview-label' });
    c.svgBox = el('div', { class: 'svg-box' });
    c.ticks = el('datalist', { id: 'ticks-' + name.replace(/[^A-Za-z0-9_-]/g, '_') });
    c.slider = el('input', { type: 'range', class: 'layer-slider', testid: 'layer-slider', min: '0', max: '0', step: '1', value: '0', list: c.ticks.id, 'aria-label': 'Layer' });
    c.slider.addEventListener('input', () => actions.scrub(name, Number(c.slider.value)));
    c.follow = el('button', { type: 'button', class: 'btn btn-small', testid: 'follow-live' }, 'Follow live');
    c.follow.addEventListener('click', () => actions.followLive(name));
    const toggle = (testid, label, option) => {
      const input = el('input', { type: 'checkbox', testid: testid });
      input.addEventListener('change', () => actions.previewOption(name, option, input.checked));
      return { input: input, label: el('label', { class: 'check small' }, input, ' ' + label) };
    };
    c.travels = toggle('travel-toggle', 'travels', 'travels');
    c.features = toggle('feature-toggle', 'features', 'features');
    c.zoom = toggle('zoom-toggle', 'zoom', 'zoom');
    c.previewStatus = el('p', { class: 'preview-status muted', testid: 'preview-status' });
    c.legend = el('p', { class: 'legend' });
    c.preview = el('div', { class: 'card-preview' },
      c.previewTitle, c.svgBox, c.ticks, c.slider,
      el('div', { class: 'preview-bar' }, c.travels.label, c.features.label, c.zoom.label, c.follow),
      c.legend, c.previewStatus);

    c.body = el('div', { class: 'card-body' }, c.info, c.preview);
    c.root.append(c.banner, c.head, c.linkError, c.body);
    return c;
  }

  function armKey(name, jobId, what) {
    return name + '|' + jobId + '|' + what;
  }

  function renderTwoTap(s, button, key, label, armedLabel, enabled) {
    const armed = !!s.armed[key];
    const pending = !!s.pending[key];
    setText(button, pending ? 'Sending…' : armed ? armedLabel : label);
    setClass(button, 'armed', armed);
    button.disabled = pending || !enabled;
    setAttr(button, 'data-armed', armed ? 'true' : null);
    setAttr(button, 'aria-live', 'polite');
  }

  function renderCard(s, name, c) {
    const st = s.status[name] || null;
    const info = s.printerInfo[name] || {};
    const job = st ? st.job : null;
    const live = s.connection.status === 'open';
    setClass(c.root, 'stale', !live);
    const stateName = st ? st.state : info.state || 'unknown';
    c.root.dataset.state = stateName || 'unknown';
    setText(c.state, st ? printerStateText(st) : info.state || '…');
    c.state.dataset.state = stateName || 'unknown';
    const linkError = st ? st.link_error : null;
    setText(c.linkError, linkError ? 'Offline: ' + linkError : '');
    show(c.linkError, !!linkError);

    // Banner
    const b = bannerOf(s, name);
    show(c.banner, !!b);
    setClass(c.root, 'waiting', !!b);
    if (b) {
      c.banner.dataset.confirm = b.confirm;
      setText(c.kicker, name + ' · ' + b.kicker);
      setClass(c.banner, 'has-layout', !!b.layout);
      setClass(c.banner, 'has-attention', !!b.attention);
      setText(c.title, b.title);
      setText(c.todo, b.todo);
      setText(c.message, b.message);
      show(c.message, !!b.message);
      setText(c.attention, b.attention || '');
      show(c.attention, !!b.attention);
      show(c.layout, !!b.layout);
      if (b.layout) {
        setAttr(c.layoutImg, 'src', b.layout.url);
        setAttr(c.layoutImg, 'alt', b.layout.description);
        setText(c.layoutCaption, b.layout.description);
      } else {
        setAttr(c.layoutImg, 'src', null);
      }
      const confirmWords = (CONFIRM_LABELS[b.confirm] || b.confirm).toLowerCase();
      show(c.confirm, !b.attention);
      show(c.recover, !!b.attention);
      if (!b.attention) {
        renderTwoTap(s, c.confirm, armKey(name, b.job, 'confirm:' + b.confirm), b.label, 'Tap again to confirm: ' + confirmWords, live);
      } else {
        const can = (r) => b.recover.includes(r);
        show(c.reheat, can('reheat'));
        show(c.rehome, can('rehome'));
        renderTwoTap(s, c.reheat, armKey(name, b.job, 'recover:reheat'), 'Reheat and resume', 'Tap again to confirm: reheat and resume', live);
        renderTwoTap(s, c.rehome, armKey(name, b.job, 'recover:rehome'), 'Re-home and resume', 'Tap again to confirm: re-home and resume', live);
      }
    }

    // Job
    show(c.job, !!job);
    show(c.noJob, !job);
    if (!job) {
      setText(c.noJob, stateName === 'offline' ? 'Printer offline.' : 'No job.');
    } else {
      setText(c.jobName, '#' + job.id + ' ' + (job.name || ''));
      setText(c.plate, 'plate ' + Math.max(1, job.plate || 1) + ' of ' + Math.max(1, job.plates || 1));
      setText(c.layer, job.layers > 0 ? 'layer ' + Math.max(0, job.layer || 0) + ' of ' + job.layers : 'layer –');
      const pct = num(job.percent) !== null ? Math.max(0, Math.min(100, job.percent)) : 0;
      setAttr(c.progress, 'value', String(pct));
      setText(c.progress, pct.toFixed(1) + ' %');
      setText(c.percent, pct.toFixed(1) + ' %');
      const eta = num(job.eta_s);
      let etaText = 'ETA –';
      if (eta !== null) {
        // eta_s counts printing time: a finishing time only while the printer prints.
        if (job.status === 'printing') etaText = 'ETA ' + durationText(eta) + (st._at ? ' · done ≈ ' + clockText(st._at + eta * 1000, st._at) : '');
        else etaText = durationText(eta) + ' of printing left';
      }
      setText(c.eta, etaText);
    }

    // Temperatures
    const temps = st && st.temperatures;
    setText(c.hotend, temperatureText(temps && temps.hotend));
    setText(c.bed, temperatureText(temps && temps.bed));
    const age = temps ? num(temps.age_s) : null;
    setText(c.tempAge, age !== null && age > 10 ? 'temperatures ' + Math.round(age) + ' s old' : '');
    show(c.tempAge, age !== null && age > 10);

    // Pause / cancel
    const active = !!job && !ENDED.has(job.status);
    show(c.actions, active);
    if (active) {
      const canPause = job.status === 'printing';
      show(c.pause, canPause);
      setClass(c.actions, 'single', !canPause);
      if (canPause) renderTwoTap(s, c.pause, armKey(name, job.id, 'pause'), 'Pause', 'Tap again to pause', live);
      renderTwoTap(s, c.cancel, armKey(name, job.id, 'cancel'), 'Cancel job', 'Tap again to cancel job #' + job.id, live);
    }

    renderPreview(s, name, c);
  }

  function renderPreview(s, name, c) {
    const p = previewOf(s, name);
    show(c.preview, !!p);
    setClass(c.body, 'with-preview', !!p);
    if (!p) {
      if (c.svgBox.firstChild) c.svgBox.replaceChildren();
      c.svgBox.dataset.sig = '';
      return;
    }
    const statusText = {
      waiting: 'Waiting for the job’s plates…',
      none: 'No G-code for this plate.',
      loading: 'Loading the plate’s G-code…',
      error: 'Could not load the G-code: ' + (p.error || 'error'),
      ready: '',
    }[p.status];
    setText(c.previewStatus, statusText);
    show(c.previewStatus, !!statusText);
    const ready = p.status === 'ready' && p.layers > 0;
    show(c.slider, ready);
    show(c.svgBox, p.status === 'ready');
    show(c.follow, ready && !p.follow);
    c.travels.input.checked = p.travels;
    c.features.input.checked = p.features;
    c.zoom.input.checked = p.zoom;
    if (p.status !== 'ready') {
      setText(c.previewTitle, 'Layer preview');
      show(c.legend, false);
      return;
    }
    const model = p.model;
    if (ready) {
      setAttr(c.slider, 'max', String(p.layers - 1));
      if (c.slider.value !== String(p.index)) c.slider.value = String(p.index);
      setAttr(c.slider, 'aria-valuetext', 'layer index ' + p.index);
      const tickSig = model.meshPauseLayer + '/' + model.bondingLayer + '/' + p.current;
      if (c.ticks.dataset.sig !== tickSig) {
        c.ticks.dataset.sig = tickSig;
        c.ticks.replaceChildren(...[p.current, model.meshPauseLayer].filter((v) => v >= 0).map((v) => el('option', { value: String(v) })));
      }
    }
    const layer = model.layers[p.index];
    if (layer) {
      const number = layer.number !== null && layer.number !== undefined ? layer.number : p.index;
      const total = p.jobLayers || p.layers;
      const tags = [];
      if (p.index === p.current) tags.push('live');
      if (layer.meshPause) tags.push('mesh goes on after this layer');
      if (layer.bonding) tags.push('bonds through the mesh');
      if (layer.z !== null && layer.z !== undefined) tags.unshift('Z ' + Math.round(layer.z * 1000) / 1000);
      setText(c.previewTitle, 'Layer ' + number + ' of ' + total + (tags.length ? ' · ' + tags.join(' · ') : ''));
    } else {
      setText(c.previewTitle, 'No layers in this G-code');
    }
    setClass(c.previewTitle, 'is-live', p.index === p.current);
    // The legend of feature colours, when shown by feature.
    const features = p.features && layer ? Array.from(new Set(layer.extrusions.map((x) => x.type || ''))) : [];
    const legendSig = features.join('\u0000');
    if (c.legend.dataset.sig !== legendSig) {
      c.legend.dataset.sig = legendSig;
      c.legend.replaceChildren(...features.map((f) =>
        el('span', { class: 'legend-item' }, svgSwatch(window.GcodeLayers.featureColor(f)), ' ' + (f || 'extrusion'))));
    }
    show(c.legend, features.length > 0);

    const sig = [p.key, p.index, p.travels, p.features, p.zoom, p.bed.width, p.bed.depth, model.meshPauseLayer].join('|');
    if (c.svgBox.dataset.sig !== sig) {
      c.svgBox.dataset.sig = sig;
      const svgText = window.GcodeLayers.layerSvg(model, p.index, {
        bedWidth: p.bed.width,
        bedDepth: p.bed.depth,
        travels: p.travels,
        features: p.features,
        zoom: p.zoom,
        id: 'zf-' + name.replace(/[^A-Za-z0-9_-]/g, '_'),
      });
      const doc = new DOMParser().parseFromString(svgText, 'image/svg+xml');
      const root = doc.documentElement;
      if (!root || root.nodeName !== 'svg' || doc.getElementsByTagName('parsererror').length) {
        c.svgBox.replaceChildren(el('p', { class: 'muted' }, 'Could not draw this layer.'));
      } else {
        const svg = document.importNode(root, true);
        svg.setAttribute('data-testid', 'layer-svg');
        svg.setAttribute('class', 'layer-svg');
        c.svgBox.replaceChildren(svg);
      }
    }
  }

  // A colour swatch as a tiny SVG (no inline style attributes: the page's CSP forbids them).
  function svgSwatch(color) {
    const ns = 'http://www.w3.org/2000/svg';
    const svg = document.createElementNS(ns, 'svg');
    svg.setAttribute('viewBox', '0 0 10 10');
    svg.setAttribute('class', 'swatch');
    svg.setAttribute('aria-hidden', 'true');
    const r = document.createElementNS(ns, 'rect');
    r.setAttribute('width', '10');
    r.setAttribute('height', '10');
    r.setAttribute('rx', '2');
    r.setAttribute('fill', /^#[0-9a-fA-F]{3,8}$/.test(color) ? color : '#888');
    svg.append(r);
    return svg;
  }

  function renderPrinters(s) {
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

  // --- upload form

  function syncOptions(select, options) {
    const sig = JSON.stringify(options);
    if (select.dataset.sig === sig) return;
    const previous = select.value;
    select.dataset.sig = sig;
    select.replaceChildren(...options.map((o) => el('option', { value: o.value, title: o.title || null }, o.label)));
    if (options.some((o) => o.value === previous)) select.value = previous;
  }

  function renderUpload(s) {
    const printers = s.printers.map((n) => ({ value: n, label: n }));
    syncOptions(dom.uploadPrinter, printers.length ? printers : [{ value: '', label: 'no printers' }]);
    const meshes = [{ value: '', label: 'printer’s default' }].concat(
      (s.profiles.mesh || []).map((p) => ({ value: p.name, label: p.description && p.description !== p.name ? p.description + ' (' + p.name + ')' : p.name, title: p.name }))
    );
    syncOptions(dom.uploadMesh, meshes);
    const u = s.upload;
    dom.uploadSubmit.disabled = u.busy || !printers.length;
    setText(dom.uploadSubmit, u.busy ? 'Uploading…' : 'Upload');
    show(dom.uploadProgress, u.busy);
    if (u.busy) {
      if (u.progress === null) dom.uploadProgress.removeAttribute('value');
      else setAttr(dom.uploadProgress, 'value', String(Math.round(u.progress * 100)));
    }
    let text = u.message || '';
    if (u.busy) text = u.progress === null ? 'Uploading…' : 'Uploading… ' + Math.round(u.progress * 100) + ' %';
    setText(dom.uploadStatus, text);
    setClass(dom.uploadStatus, 'is-error', !u.busy && u.error);
  }

  // --- jobs table and journal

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

  function renderJobs(s) {
    const jobs = (s.jobs || []).slice().sort((a, b) => b.id - a.id);
    const sig = JSON.stringify([s.selectedJob, jobs.map((j) => [j.id, j.name, j.printer, j.status, j.pause_reason, j.submitted_at])]);
    show(dom.jobsEmpty, s.jobs !== null && jobs.length === 0);
    if (dom.jobsBody.dataset.sig === sig) return;
    dom.jobsBody.dataset.sig = sig;
    dom.jobsBody.replaceChildren(...jobs.map((j) => {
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
    }));
  }

  function renderJobDetail(s) {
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
    // Files: artifacts (designs) and the plates' G-code, as downloads.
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
    if (files.length) children.push(el('h4', null, 'Files'), el('ul', { class: 'files' }, ...files));

    children.push(el('h4', null, 'Journal'));
    if (j && j.loading && !events.length) children.push(el('p', { class: 'muted' }, 'Loading…'));
    if (j && j.error) children.push(el('p', { class: 'form-error' }, j.error));
    if (events.length) {
      const rows = events.map((ev) => el('tr', { 'data-seq': String(ev.seq), 'data-event': ev.event || '' },
        timeCell(ev.time),
        el('td', { class: 'event' }, ev.event || ''),
        el('td', null, ev.state || ''),
        el('td', { class: 'details' }, eventDetails(ev))));
      children.push(el('div', { class: 'table-wrap' },
        el('table', { class: 'journal', testid: 'journal-table' },
          el('thead', null, el('tr', null, el('th', null, 'Time'), el('th', null, 'Event'), el('th', null, 'State'), el('th', null, 'Details'))),
          el('tbody', null, ...rows))));
    }
    dom.jobDetail.replaceChildren(...children);
  }

  // ------------------------------------------------------------------ network

  const net = {
    ws: null,
    nextId: 1,
    calls: new Map(), // id → {resolve, reject, timer}
    retryTimer: null,
    loggingOut: false,
    jobsTimer: null,
    requested: { details: new Set(), gcode: new Set() },
  };

  class RpcError extends Error {
    constructor(code, message) {
      super(message);
      this.code = code;
    }
  }

  async function http(method, url, body, headers) {
    const init = { method: method, credentials: 'same-origin', headers: Object.assign({ Accept: 'application/json' }, headers || {}) };
    if (body !== undefined) {
      init.headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
    const res = await fetch(url, init);
    let data = null;
    try {
      data = await res.json();
    } catch (_) {
      data = null;
    }
    return { status: res.status, ok: res.ok, data: data };
  }

  function errorText(res, fallback) {
    if (res && res.data && typeof res.data.error === 'string') return res.data.error;
    if (res && res.data && res.data.error && res.data.error.message) return res.data.error.message;
    return fallback + (res ? ' (HTTP ' + res.status + ')' : '');
  }

  function wsUrl(csrf) {
    const url = new URL('ws', window.location.href);
    url.protocol = window.location.protocol === 'https:' ? 'wss:' : 'ws:';
    url.search = '?csrf=' + encodeURIComponent(csrf || '');
    url.hash = '';
    return url.toString();
  }

  function rpc(method, params) {
    return new Promise((resolve, reject) => {
      const ws = net.ws;
      if (!ws || ws.readyState !== WebSocket.OPEN) {
        reject(new RpcError(null, 'not connected to zipfabd: ' + method + ' was not sent'));
        return;
      }
      const id = net.nextId++;
      const timer = setTimeout(() => {
        net.calls.delete(id);
        reject(new RpcError(null, method + ': no answer from zipfabd'));
      }, RPC_TIMEOUT_MS);
      net.calls.set(id, { resolve: resolve, reject: reject, timer: timer });
      ws.send(JSON.stringify({ jsonrpc: '2.0', id: id, method: method, params: params || {} }));
    });
  }

  // rpc() that shows a failure in the error bar (and still rejects).
  function call(method, params) {
    return rpc(method, params).catch((err) => {
      pushError(err.message || String(err));
      throw err;
    });
  }

  function connect() {
    if (net.ws || state.session.status !== 'ok') return;
    clearTimeout(net.retryTimer);
    net.retryTimer = null;
    state.connection.status = state.connection.attempt > 0 ? 'reconnecting' : 'connecting';
    update();
    let ws;
    try {
      ws = new WebSocket(wsUrl(state.session.csrf));
    } catch (err) {
      pushError('cannot open the WebSocket: ' + err.message);
      scheduleReconnect();
      return;
    }
    net.ws = ws;
    ws.addEventListener('open', () => {
      if (net.ws !== ws) return;
      state.connection.status = 'open';
      state.connection.attempt = 0;
      update();
      initialLoad().catch(() => {});
    });
    ws.addEventListener('message', (ev) => {
      if (net.ws !== ws) return;
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch (_) {
        pushError('zipfabd sent something that is not JSON');
        return;
      }
      onMessage(msg);
    });
    ws.addEventListener('close', () => {
      if (net.ws !== ws) return;
      net.ws = null;
      for (const [, c] of net.calls) {
        clearTimeout(c.timer);
        c.reject(new RpcError(null, 'the connection to zipfabd closed before the answer came'));
      }
      net.calls.clear();
      if (net.loggingOut || state.session.status !== 'ok') {
        state.connection.status = 'idle';
        update();
        return;
      }
      scheduleReconnect();
    });
  }

  function scheduleReconnect() {
    const attempt = state.connection.attempt;
    const delay = BACKOFF_MS[Math.min(attempt, BACKOFF_MS.length - 1)] * (0.8 + 0.4 * Math.random());
    state.connection.attempt = attempt + 1;
    state.connection.status = 'reconnecting';
    update();
    clearTimeout(net.retryTimer);
    net.retryTimer = setTimeout(async () => {
      net.retryTimer = null;
      // A closed socket may be an ended session: ask before trying again.
      try {
        const res = await http('GET', 'api/session');
        if (res.status === 401) {
          toLogin('The session ended: log in again.');
          return;
        }
        if (res.ok && res.data && res.data.csrf) {
          state.session.csrf = res.data.csrf;
          state.session.name = res.data.name || state.session.name;
        }
      } catch (_) {
        // the server is away: try the socket anyway, it fails fast
      }
      connect();
    }, delay);
  }

  async function initialLoad() {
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

  function onMessage(msg) {
    if (msg && msg.id !== undefined && msg.id !== null && net.calls.has(msg.id)) {
      const c = net.calls.get(msg.id);
      net.calls.delete(msg.id);
      clearTimeout(c.timer);
      if (msg.error) c.reject(new RpcError(msg.error.code, msg.error.message || 'error ' + msg.error.code));
      else c.resolve(msg.result);
      return;
    }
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

  function setStatus(st) {
    if (!st || typeof st.name !== 'string') return;
    if (waitSignature(state.status[st.name]) !== waitSignature(st)) {
      for (const k of Object.keys(state.armed)) if (k.startsWith(st.name + '|')) disarm(k);
    }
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

  function refreshJobs() {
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

  function loadJournal(id) {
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
  function effects() {
    if (state.session.status !== 'ok' || state.connection.status !== 'open') return;
    const wanted = new Set();
    for (const name of Object.keys(state.status)) {
      const job = state.status[name] && state.status[name].job;
      if (!job) continue;
      const id = job.id;
      if (!state.jobDetails[id] && !net.requested.details.has(id)) {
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

  // ------------------------------------------------------------------ actions

  let errorSeq = 1;
  function pushError(text) {
    const t = String(text || 'error');
    const same = state.errors.find((e) => e.text === t);
    if (same) same.count++;
    else state.errors.push({ id: errorSeq++, text: t, count: 1 });
    while (state.errors.length > MAX_ERRORS) state.errors.shift();
    update();
  }

  const armTimes = new Map(); // key → when the first tap was made
  const armTimers = new Map();

  function disarm(key) {
    delete state.armed[key];
    armTimes.delete(key);
    clearTimeout(armTimers.get(key));
    armTimers.delete(key);
  }

  // Two taps: the first arms the button (nothing is sent) for CONFIRM_WINDOW_MS; a second tap
  // in that time, and not sooner than MIN_SECOND_TAP_MS, sends once; the button stays disabled
  // until the answer.
  function twoTap(key, send) {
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
    const printer = key.split('|')[0] + '|';
    for (const k of Object.keys(state.armed)) if (k.startsWith(printer)) disarm(k);
    state.armed[key] = true;
    armTimes.set(key, now);
    armTimers.set(key, setTimeout(() => {
      disarm(key);
      update();
    }, CONFIRM_WINDOW_MS));
    update();
  }

  function refreshPrinter(name) {
    return rpc('printer.status', { printer: name }).then(setStatus, () => {});
  }

  const actions = {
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
      const o = (state.preview[name] = Object.assign({ layer: null, travels: false, features: false, zoom: true }, state.preview[name]));
      o.layer = p && index === p.current ? null : index;
      update();
    },
    followLive(name) {
      const o = (state.preview[name] = Object.assign({ layer: null, travels: false, features: false, zoom: true }, state.preview[name]));
      o.layer = null;
      update();
    },
    previewOption(name, option, value) {
      const o = (state.preview[name] = Object.assign({ layer: null, travels: false, features: false, zoom: true }, state.preview[name]));
      o[option] = !!value;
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
    async login(key) {
      if (!key) {
        state.login.error = 'Paste an API key first.';
        update();
        return;
      }
      state.login.busy = true;
      state.login.error = null;
      update();
      try {
        const res = await http('POST', 'api/login', { key: key });
        if (res.ok && res.data && res.data.csrf) {
          state.login.busy = false;
          dom.loginKey.value = '';
          startSession(res.data);
        } else {
          state.login.busy = false;
          state.login.error = errorText(res, 'login failed');
          update();
        }
      } catch (err) {
        state.login.busy = false;
        state.login.error = 'cannot reach zipfabd: ' + err.message;
        update();
      }
    },
    async logout() {
      net.loggingOut = true;
      const csrf = state.session.csrf;
      try {
        await http('POST', 'api/logout', undefined, { 'X-CSRF-Token': csrf || '' });
      } catch (_) {
        // logged out here all the same
      }
      toLogin(null);
    },
    upload() {
      const file = dom.uploadFile.files && dom.uploadFile.files[0];
      if (!file) {
        state.upload = { busy: false, progress: null, message: 'Choose a file first.', error: true };
        update();
        return;
      }
      const lower = file.name.toLowerCase();
      if (!UPLOAD_EXTENSIONS.some((x) => lower.endsWith(x))) {
        state.upload = { busy: false, progress: null, message: file.name + ': not a ' + UPLOAD_EXTENSIONS.join(', ') + ' file', error: true };
        update();
        return;
      }
      const form = new FormData();
      form.append('file', file, file.name);
      form.append('print', dom.uploadPrint.checked ? 'true' : 'false');
      form.append('printer', dom.uploadPrinter.value);
      if (dom.uploadMesh.value) form.append('mesh', dom.uploadMesh.value);
      const xhr = new XMLHttpRequest();
      xhr.open('POST', 'api/files/local');
      xhr.setRequestHeader('X-CSRF-Token', state.session.csrf || '');
      xhr.responseType = 'text';
      xhr.upload.addEventListener('progress', (ev) => {
        state.upload.progress = ev.lengthComputable && ev.total > 0 ? ev.loaded / ev.total : null;
        update();
      });
      xhr.addEventListener('load', () => {
        let data = null;
        try {
          data = JSON.parse(xhr.responseText);
        } catch (_) {
          data = null;
        }
        if (xhr.status === 201 || (xhr.status >= 200 && xhr.status < 300)) {
          const job = data && data.zipfab && data.zipfab.job;
          const stored = data && data.files && data.files.local && data.files.local.name;
          state.upload = {
            busy: false,
            progress: null,
            error: false,
            message: 'Uploaded ' + (stored || file.name) + (job ? ': job #' + job.id + ' ' + (job.name || '') + ' (' + job.status + ')' : ''),
          };
          dom.uploadFile.value = '';
          refreshJobs();
        } else if (xhr.status === 401) {
          state.upload = { busy: false, progress: null, error: true, message: 'the session ended: log in again' };
          toLogin('The session ended: log in again.');
        } else {
          const why = data && typeof data.error === 'string' ? data.error : 'HTTP ' + xhr.status;
          state.upload = { busy: false, progress: null, error: true, message: 'Upload failed: ' + why };
        }
        update();
      });
      const failed = (why) => () => {
        state.upload = { busy: false, progress: null, error: true, message: 'Upload failed: ' + why };
        update();
      };
      xhr.addEventListener('error', failed('network error'));
      xhr.addEventListener('abort', failed('aborted'));
      state.upload = { busy: true, progress: 0, message: null, error: false };
      update();
      xhr.send(form);
    },
  };

  // ------------------------------------------------------------------ session

  function startSession(data) {
    net.loggingOut = false;
    state.session = { status: 'ok', name: data.name || null, csrf: data.csrf };
    state.login = { busy: false, error: null };
    state.connection.attempt = 0;
    update();
    connect();
  }

  function toLogin(message) {
    clearTimeout(net.retryTimer);
    net.retryTimer = null;
    const ws = net.ws;
    net.ws = null;
    if (ws) {
      try {
        ws.close();
      } catch (_) {
        // closed already
      }
    }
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
    net.requested.details.clear();
    net.requested.gcode.clear();
    update();
    if (dom.loginKey) dom.loginKey.focus();
  }

  async function boot() {
    update();
    try {
      const res = await http('GET', 'api/session');
      if (res.ok && res.data && res.data.csrf) startSession(res.data);
      else toLogin(res.status === 401 ? null : errorText(res, 'zipfabd did not answer as expected'));
    } catch (err) {
      toLogin('cannot reach zipfabd: ' + err.message);
    }
  }

  let scheduled = false;
  function update() {
    // Renders at once (tests read the DOM right after an action) and then starts effects.
    render(state);
    if (!scheduled) {
      scheduled = true;
      Promise.resolve().then(() => {
        scheduled = false;
        effects();
      });
    }
  }

  window.zipfab = { state: state, render: render, update: update, actions: actions, view: view, net: net, onMessage: onMessage };

  function start() {
    if (document.body && document.body.hasAttribute('data-noboot')) return;
    boot();
  }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
})();

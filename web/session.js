/*
 * session.js: the session and its WebSocket. boot() asks zipfabd for a session (the cookie);
 * logIn() makes one from an API key; startSession() opens the socket, connect() reopens it
 * after a drop (with a back-off, and after asking whether the session still holds), and
 * toLogin() ends it all and shows the login form.
 */
import { state, update, pushError, clearSessionState } from './state.js';
import { net, http, errorText, failPendingCalls } from './net.js';
import { initialLoad, onMessage } from './sync.js';
import { dom } from './page-dom.js';

const BACKOFF_MS = [1000, 2000, 4000, 8000, 15000];

export async function boot() {
  update();
  try {
    const res = await http('GET', 'api/session');
    if (res.ok && res.data && res.data.csrf) startSession(res.data);
    else toLogin(res.status === 401 ? null : errorText(res, 'zipfabd did not answer as expected'));
  } catch (err) {
    toLogin('cannot reach zipfabd: ' + err.message);
  }
}

export async function logIn(key) {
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
}

export async function logOut() {
  net.loggingOut = true;
  const csrf = state.session.csrf;
  try {
    await http('POST', 'api/logout', undefined, { 'X-CSRF-Token': csrf || '' });
  } catch (_) {
    // logged out here all the same
  }
  toLogin(null);
}

function startSession(data) {
  net.loggingOut = false;
  state.session = { status: 'ok', name: data.name || null, csrf: data.csrf };
  state.login = { busy: false, error: null };
  state.connection.attempt = 0;
  update();
  connect();
}

// Ends the session here (the socket, the session's data) and shows the login form.
export function toLogin(message) {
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
  clearSessionState(message);
  net.requested.details.clear();
  net.requested.gcode.clear();
  update();
  if (dom.loginKey) dom.loginKey.focus();
}

function wsUrl(csrf) {
  const url = new URL('ws', window.location.href);
  url.protocol = window.location.protocol === 'https:' ? 'wss:' : 'ws:';
  url.search = '?csrf=' + encodeURIComponent(csrf || '');
  url.hash = '';
  return url.toString();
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
    failPendingCalls();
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
  net.retryTimer = setTimeout(reconnect, delay);
}

// A closed socket may be an ended session: ask before trying again.
async function reconnect() {
  net.retryTimer = null;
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
}

/*
 * net.js: the page's requests to zipfabd: HTTP with JSON (http()), and JSON-RPC calls on the
 * WebSocket (rpc(), call()), whose answers settleReply() hands to the waiting call. The socket
 * itself is opened and reopened by session.js; `net` holds what the network code shares
 * (window.zipfab.net).
 */
import { pushError } from './state.js';

const RPC_TIMEOUT_MS = 20000;

export const net = {
  ws: null,
  nextId: 1,
  calls: new Map(), // id → {resolve, reject, timer}
  retryTimer: null,
  loggingOut: false,
  jobsTimer: null,
  requested: { details: new Set(), gcode: new Set() },
};

export class RpcError extends Error {
  constructor(code, message) {
    super(message);
    this.code = code;
  }
}

export async function http(method, url, body, headers) {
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

export function errorText(res, fallback) {
  if (res && res.data && typeof res.data.error === 'string') return res.data.error;
  if (res && res.data && res.data.error && res.data.error.message) return res.data.error.message;
  return fallback + (res ? ' (HTTP ' + res.status + ')' : '');
}

export function rpc(method, params) {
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
export function call(method, params) {
  return rpc(method, params).catch((err) => {
    pushError(err.message || String(err));
    throw err;
  });
}

// The answer to a call still waiting settles it; false when msg answers none.
export function settleReply(msg) {
  if (!(msg && msg.id !== undefined && msg.id !== null && net.calls.has(msg.id))) return false;
  const c = net.calls.get(msg.id);
  net.calls.delete(msg.id);
  clearTimeout(c.timer);
  if (msg.error) c.reject(new RpcError(msg.error.code, msg.error.message || 'error ' + msg.error.code));
  else c.resolve(msg.result);
  return true;
}

// Every call still waiting fails: the socket closed.
export function failPendingCalls() {
  for (const [, c] of net.calls) {
    clearTimeout(c.timer);
    c.reject(new RpcError(null, 'the connection to zipfabd closed before the answer came'));
  }
  net.calls.clear();
}

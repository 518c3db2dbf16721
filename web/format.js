/*
 * format.js: numbers, times, temperatures, users and file addresses as the page shows them.
 * Pure functions, no DOM.
 */

export function num(v) {
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

export function pad2(n) {
  return String(n).padStart(2, '0');
}

export function basename(path) {
  const s = String(path || '');
  return s.slice(s.lastIndexOf('/') + 1);
}

// /api/jobs/ID/files/REL, each part of REL encoded (relative to the page, so a reverse proxy
// may serve it under a prefix).
export function fileUrl(jobId, rel, download) {
  const parts = String(rel || '').split('/').filter((p) => p !== '' && p !== '.').map(encodeURIComponent);
  return 'api/jobs/' + encodeURIComponent(String(jobId)) + '/files/' + parts.join('/') + (download ? '?download=1' : '');
}

export function durationText(seconds) {
  const s = Math.max(0, Math.round(seconds));
  if (s < 60) return s + ' s';
  const m = Math.round(s / 60);
  if (m < 60) return m + ' min';
  return Math.floor(m / 60) + ' h ' + pad2(m % 60) + ' min';
}

export function clockText(ms, nowMs) {
  const d = new Date(ms);
  const hm = pad2(d.getHours()) + ':' + pad2(d.getMinutes());
  if (Math.abs(ms - nowMs) < 20 * 3600 * 1000 && new Date(nowMs).getDate() === d.getDate()) return hm;
  return d.toLocaleDateString(undefined, { weekday: 'short' }) + ' ' + hm;
}

// "2026-12-15T05:01:02.345Z" → {date: "2026-12-15", time: "05:01:02"} in local time.
export function timeParts(iso) {
  if (!iso) return { date: '', time: '–' };
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return { date: '', time: String(iso) };
  return {
    date: d.getFullYear() + '-' + pad2(d.getMonth() + 1) + '-' + pad2(d.getDate()),
    time: pad2(d.getHours()) + ':' + pad2(d.getMinutes()) + ':' + pad2(d.getSeconds()),
  };
}

export function temperatureText(t) {
  if (!t || num(t.actual_c) === null) return '–';
  const actual = Math.round(t.actual_c);
  const target = num(t.target_c);
  if (target === null) return actual + ' °C';
  if (target <= 0) return actual + ' °C · off';
  return actual + ' / ' + Math.round(target) + ' °C';
}

export function userText(user) {
  if (user === null || user === undefined) return '';
  if (typeof user === 'string') return user;
  if (typeof user === 'object') {
    if (user.name) return String(user.name);
    if (user.key) return 'key ' + user.key;
    if (user.uid !== undefined) return 'uid ' + user.uid;
  }
  return String(user);
}

// The page test's zipfabd: its configuration (one simulated printer, the web server on a free
// port), an API key made with `zipfab api-key create`, starting it and stopping it (SIGTERM,
// then any zipfab-sim it left), its log and its jobs' journals. `run` holds the run's files,
// port, key and process.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { sleep, note, waitUntil } from './step_runner.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
export const SOURCE = path.resolve(process.env.ZIPFAB_SOURCE_DIR || path.join(here, '..', '..'));
const BINARY = path.resolve(process.env.ZIPFAB_BINARY_DIR || path.join(SOURCE, 'build'));
export const ZIPFABD = path.join(BINARY, 'daemon', 'zipfabd');
const ZIPFAB = path.join(BINARY, 'tools', 'zipfab');
// 0.02: about 12 s of printing before the mesh pause and 40 s after it (measured on the table leg).
export const TIME_SCALE = Number(process.env.ZIPFAB_WEB_TEST_TIME_SCALE || '0.02');

export const run = {
  tmp: null,
  config: null,
  state: null,
  log: null,
  port: 0,
  key: null,
  daemon: null,
  daemonExit: null, // {code, signal} once it exited
  simPids: new Set(),
};

export const base = () => `http://127.0.0.1:${run.port}/`;

export function freePort() {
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

export function writeConfig() {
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

export async function createKey() {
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

export function rememberSimPid() {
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

export async function startDaemon() {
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
export async function stopDaemon() {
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
  killLeftoverSims();
  return run.daemonExit;
}

// The zipfab-sim processes zipfabd started (their pid files, remembered) that are still there.
function killLeftoverSims() {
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
}

export function tail(file, lines) {
  try {
    const text = fs.readFileSync(file, 'utf8').trimEnd().split('\n');
    return text.slice(-lines).map((l) => '  | ' + l).join('\n');
  } catch (_) {
    return '  (no log)';
  }
}

export function journal(job) {
  const file = path.join(run.state, 'jobs', String(job).padStart(6, '0'), 'events.jsonl');
  return fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
}

// A stand-in for `mpmctl view` that speaks the gateway's protocol (HTTP files, /stats, the
// WebSocket at /ws) with a synthetic session: three objects falling as particle blobs with
// sphere surface meshes, and a grey collider ramp. Used to work on the page without a daemon
// and by viewer_test.mjs --mock for the parts of the protocol that the real daemon's default
// scene does not exercise (uint16 positions, colliders).
//   node tests/viewer/mock_gateway.mjs [--port 8090] [--encoding float32|uint16]
//        [--fps 10] [--error CODE] [--particles N]
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const viewerDir = path.resolve(here, '../../client/viewer');
const require = createRequire(path.join(viewerDir, 'package.json'));
const { WebSocketServer } = require('ws');

function arg(name, dflt) {
  const i = process.argv.indexOf(`--${name}`);
  return i >= 0 ? process.argv[i + 1] : dflt;
}
const port = Number(arg('port', 8090));
const encoding = arg('encoding', 'float32');
const fps = Number(arg('fps', 10));
const forcedError = arg('error', '');
const perObject = Number(arg('particles', 3000));
const framesTotal = 120;
const frameDuration = 1 / 24;
const id = 's-mock0001';
const objects = [
  { name: 'fluid_column', material: 'fluid', material_model: 'fluid', particles: perObject },
  { name: 'elastic_ball', material: 'elastic', material_model: 'fixed_corotated', particles: perObject },
  { name: 'snow_block', material: 'snow', material_model: 'snow', particles: perObject },
];
const extent = [1, 1, 1];
let state = 'RUNNING';
let newest = -1;
let deleted = false;
const started = Date.now();

const files = {
  '/': ['index.html', 'text/html'],
  '/index.html': ['index.html', 'text/html'],
  '/viewer.js': ['viewer.js', 'text/javascript'],
  '/viewer.css': ['viewer.css', 'text/css'],
  '/three.module.js': ['node_modules/three/build/three.module.js', 'text/javascript'],
  '/OrbitControls.js': ['node_modules/three/examples/jsm/controls/OrbitControls.js', 'text/javascript'],
};

// --- synthetic frames --------------------------------------------------------------------------
function centre(o, k) {
  const t = k * frameDuration;
  const x = 0.2 + 0.3 * o, z = 0.5;
  const y0 = 0.75 - 0.1 * o;
  let y = y0 - 0.5 * 9.81 * t * t;
  if (y < 0.12) y = 0.12 + Math.abs(Math.sin(t * 6)) * 0.05;
  return [x, y, z];
}

function sphereMesh(c, r) {
  const rings = 12, segs = 18;
  const v = [], idx = [];
  for (let i = 0; i <= rings; i++) {
    const th = Math.PI * i / rings;
    for (let j = 0; j <= segs; j++) {
      const ph = 2 * Math.PI * j / segs;
      v.push(c[0] + r * Math.sin(th) * Math.cos(ph), c[1] + r * Math.cos(th), c[2] + r * Math.sin(th) * Math.sin(ph));
    }
  }
  for (let i = 0; i < rings; i++) {
    for (let j = 0; j < segs; j++) {
      const a = i * (segs + 1) + j, b = a + segs + 1;
      idx.push(a, b, a + 1, b, b + 1, a + 1);
    }
  }
  return { v: new Float32Array(v), i: new Uint32Array(idx) };
}

const ramp = { v: new Float32Array([0.05, 0.02, 0.05, 0.95, 0.02, 0.05, 0.95, 0.3, 0.95, 0.05, 0.3, 0.95]),
               i: new Uint32Array([0, 1, 2, 0, 2, 3]) };

function encodeFrame(k, live, content) {
  const n = content.particles ? perObject * objects.length : 0;
  const meshes = [];
  if (content.meshes) {
    objects.forEach((o, oi) => meshes.push({ name: o.name, kind: 'object', index: oi, ...sphereMesh(centre(oi, k), 0.08) }));
    meshes.push({ name: 'ramp', kind: 'collider', index: 0, ...ramp });
  }
  const header = { session: id, frame: k, time: k * frameDuration, substeps: 40 * k, live, particles: n };
  const arrays = [];
  let pos = null, obj = null;
  if (n) {
    const rnd = mulberry(7);
    if (encoding === 'uint16') pos = new Uint16Array(3 * n); else pos = new Float32Array(3 * n);
    obj = new Uint16Array(n);
    for (let oi = 0; oi < objects.length; oi++) {
      const c = centre(oi, k);
      for (let p = 0; p < perObject; p++) {
        const q = oi * perObject + p;
        let x, y, z;
        do { x = rnd() * 2 - 1; y = rnd() * 2 - 1; z = rnd() * 2 - 1; } while (x * x + y * y + z * z > 1);
        const w = [c[0] + 0.08 * x, c[1] + 0.08 * y, c[2] + 0.08 * z];
        for (let a = 0; a < 3; a++) {
          pos[3 * q + a] = encoding === 'uint16' ? Math.round(Math.min(1, Math.max(0, w[a] / extent[a])) * 65535) : w[a];
        }
        obj[q] = oi;
      }
    }
    header.positions = { encoding };
    if (encoding === 'uint16') header.positions.extent = extent;
    arrays.push([header.positions, pos]);
    header.object = {};
    arrays.push([header.object, obj]);
  }
  header.meshes = meshes.map((m) => ({ name: m.name, kind: m.kind, index: m.index,
                                       vertices: { count: m.v.length }, indices: { count: m.i.length } }));
  header.meshes.forEach((hm, i) => { arrays.push([hm.vertices, meshes[i].v]); arrays.push([hm.indices, meshes[i].i]); });
  // Offsets depend on the header length, which depends on the offsets: fix the header size first.
  for (const [slot] of arrays) slot.offset = 999999999;
  let hlen = Buffer.byteLength(JSON.stringify(header));
  hlen += (4 - ((8 + hlen) % 4)) % 4;
  let off = 8 + hlen;
  for (const [slot, arr] of arrays) { slot.offset = off; off += arr.byteLength; off += (4 - (off % 4)) % 4; }
  let text = JSON.stringify(header);
  text = text.padEnd(hlen, ' ');
  const out = Buffer.alloc(off);
  out.write('MPMF', 0, 'ascii');
  out.writeUInt32LE(hlen, 4);
  out.write(text, 8, 'utf8');
  for (const [slot, arr] of arrays) Buffer.from(arr.buffer, arr.byteOffset, arr.byteLength).copy(out, slot.offset);
  return out;
}

function mulberry(a) {
  return () => { a |= 0; a = (a + 0x6D2B79F5) | 0; let t = Math.imul(a ^ (a >>> 15), 1 | a);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t; return ((t ^ (t >>> 14)) >>> 0) / 4294967296; };
}

// --- sessions ----------------------------------------------------------------------------------
function summary() {
  const left = framesTotal - (newest + 1);
  return { id, scene_name: 'mock: three blobs fall', state, frames_done: newest + 1, frames_total: framesTotal,
           eta_s: state === 'RUNNING' ? left / fps : null, substeps_per_s: state === 'RUNNING' ? 40 * fps : 0,
           labels: { owner: 'mock', run: '1' } };
}
function sessionMsg() {
  return { type: 'session', session: { ...summary(), objects, colliders: ['ramp'], domain_extent: extent,
           frame_duration: frameDuration, oldest_frame: newest >= 0 ? 0 : -1, newest_frame: newest,
           meshing: true, error: '' } };
}

setInterval(() => {
  if (state === 'RUNNING' && newest < framesTotal - 1) {
    newest++;
    if (newest === framesTotal - 1) state = 'COMPLETED';
    for (const c of clients) pump(c);
  }
}, 1000 / fps);

// --- HTTP + WebSocket ------------------------------------------------------------------------------
const clients = new Set();
let maxHeld = 0;
const server = http.createServer((req, res) => {
  const u = new URL(req.url, 'http://x');
  if (u.pathname === '/stats') {
    let held = 0, frames = 0;
    for (const c of clients) { held += c.ws.bufferedAmount; frames += c.inFlight ? 1 : 0; }
    res.writeHead(200, { 'content-type': 'application/json' });
    res.end(JSON.stringify({ viewers: clients.size, frames_held: frames, bytes_held: held, max_bytes_held: maxHeld }));
    return;
  }
  if (u.pathname === '/mock/delete') { deleted = true; res.end('ok'); return; }
  const f = files[u.pathname];
  if (!f) { res.writeHead(404); res.end('not found'); return; }
  res.writeHead(200, { 'content-type': f[1], 'cache-control': 'no-store' });
  res.end(fs.readFileSync(path.join(viewerDir, f[0])));
});
const wss = new WebSocketServer({ server, path: '/ws' });

function sendFrame(c, k, live) {
  const buf = encodeFrame(k, live, c.content);
  c.ws.send(buf);
  c.inFlight = k;
  c.lastSent = k;
  maxHeld = Math.max(maxHeld, buf.length);
}

function pump(c) {
  if (!c.open || c.inFlight !== null || deleted) return;
  if (c.seek !== null) { const k = c.seek; c.seek = null; sendFrame(c, k, false); return; }
  if (c.following && newest >= 0 && newest !== c.lastSent) sendFrame(c, newest, true);
}

wss.on('connection', (ws) => {
  const c = { ws, open: false, following: true, seek: null, inFlight: null, lastSent: -1,
              content: { particles: true, meshes: true } };
  clients.add(c);
  const tick = setInterval(() => {
    if (forcedError) {
      ws.send(JSON.stringify({ type: 'error', scope: 'daemon', code: forcedError, message: `mock: ${forcedError}` }));
      return;
    }
    ws.send(JSON.stringify({ type: 'sessions', sessions: deleted ? [] : [summary()] }));
    if (c.open) {
      if (deleted) ws.send(JSON.stringify({ type: 'error', scope: 'session', code: 'NOT_FOUND', message: `session ${id} not found` }));
      else ws.send(JSON.stringify(sessionMsg()));
    }
  }, 1000);
  ws.on('close', () => { clearInterval(tick); clients.delete(c); });
  ws.on('message', (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(String(data));
    switch (m.op) {
      case 'list':
        if (forcedError) ws.send(JSON.stringify({ type: 'error', scope: 'daemon', code: forcedError, message: `mock: ${forcedError}` }));
        else ws.send(JSON.stringify({ type: 'sessions', sessions: [summary()] }));
        break;
      case 'open':
        if (m.session !== id || deleted) {
          ws.send(JSON.stringify({ type: 'error', scope: 'session', code: 'NOT_FOUND', message: `session ${m.session} not found` }));
          return;
        }
        c.open = true; c.following = true; c.lastSent = -1; c.seek = null;
        c.content = { particles: !!m.particles, meshes: !!m.meshes };
        ws.send(JSON.stringify(sessionMsg()));
        pump(c);
        break;
      case 'content': c.content = { particles: !!m.particles, meshes: !!m.meshes }; break;
      case 'follow': c.following = true; c.lastSent = -1; pump(c); break;
      case 'seek': c.following = false; c.seek = Math.max(0, Math.min(newest, m.frame | 0)); pump(c); break;
      case 'ack': if (c.inFlight === m.frame) c.inFlight = null; pump(c); break;
      case 'control': {
        const to = { pause: 'PAUSED', resume: 'RUNNING', cancel: 'CANCELLED' }[m.action];
        if (to) state = to;
        ws.send(JSON.stringify({ type: 'control', action: m.action, ok: !!to, state }));
        break;
      }
      default: break;
    }
  });
});

server.listen(port, '127.0.0.1', () => console.log(`mock gateway on http://127.0.0.1:${port}/ (${encoding})`));

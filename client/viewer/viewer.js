// The page of `mpmctl view`: a sessions list and a live three.js view of one session's frames.
// It talks to the gateway over one WebSocket at /ws (text JSON both ways, frames as binary
// messages, see parseFrame), renders the newest frame it has and acks it; the gateway sends
// the next frame only after that ack, so a slow page drops frames and never queues them.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

// Distinct saturated colours by object index (the browser test looks for them in screenshots).
const PALETTE = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#46f0f0',
                 '#f032e6', '#bcf60c', '#fabebe', '#008080', '#e6beff', '#9a6324'];
const COLLIDER_COLOUR = '#9a9a9a';
const BACKGROUND = '#202328';
const TERMINAL = new Set(['COMPLETED', 'FAILED', 'CANCELLED']);

// State kept for people (the DOM) and for tests (window.viewerState).
const state = {
  connected: false,
  sessions: [],
  unreachableNodes: [], // cluster nodes whose sessions the daemon could not list
  session: null,        // the open session's last "session" message, or null
  frame: null,          // index of the frame on screen
  time: null,           // its simulation time
  live: false,          // whether the page follows the newest frame (its mode: follow() and
                        // seek() set it; a frame that arrives late never changes it)
  errors: [],           // every error seen: {scope, code, message, at}
  objectColours: {},    // object name -> "#rrggbb"
  framesRendered: 0,
  framesReceived: 0,    // binary frames that arrived (rendered or dropped for a newer one)
  frameBytes: 0,        // size of the last frame message
  mode: 'surfaces',     // 'surfaces' or 'particles'
  playing: true,        // playback running (live, or stepping through held frames)
  gateway: null,        // the gateway's last "gateway" message: what it will send next
};
window.viewerState = state;

const $ = (id) => document.getElementById(id);
const ui = {
  conn: $('conn'), banner: $('banner'), bannerCode: $('banner-code'), bannerText: $('banner-text'),
  bannerClose: $('banner-close'), sessionsBody: document.querySelector('#sessions tbody'),
  sessionsEmpty: $('sessions-empty'), sessionsUnreachable: $('sessions-unreachable'), view: $('view'), overlay: $('overlay'), legend: $('legend'),
  head: $('session-head'), play: $('btn-play'), slider: $('slider'), live: $('btn-live'),
  roFrame: $('ro-frame'), roRange: $('ro-range'), roTime: $('ro-time'), roRate: $('ro-rate'),
  roFps: $('ro-fps'), particles: $('tg-particles'), pause: $('btn-pause'),
  resume: $('btn-resume'), cancel: $('btn-cancel'),
};

// ---------------------------------------------------------------------------------------------
// Messages and errors

let bannerError = null;   // the error the banner shows

function reportError(err) {
  const e = { scope: err.scope || 'page', code: err.code || 'ERROR', message: err.message || '',
              at: Date.now() };
  state.errors.push(e);
  if (state.errors.length > 200) state.errors.splice(0, state.errors.length - 200);
  bannerError = e;
  ui.bannerCode.textContent = e.code;
  ui.bannerText.textContent = `${e.scope}: ${e.message}`;
  ui.banner.hidden = false;
  ui.banner.dataset.scope = e.scope;
  ui.banner.dataset.code = e.code;
  updateOverlay();
}

// A later good message of a scope clears that scope's error: "sessions" the daemon's, "session"
// the session's, a frame the frame's, a control answer the control's.
function clearBanner(scopes) {
  if (bannerError && (!scopes || scopes.includes(bannerError.scope))) {
    bannerError = null;
    ui.banner.hidden = true;
    updateOverlay();
  }
}
ui.bannerClose.addEventListener('click', () => clearBanner());

// The overlay in the middle of the view: what there is to see instead of a frame, or the error.
function updateOverlay() {
  let text = '';
  let error = false;
  const err = bannerError;
  if (err && (err.scope === 'session' || err.scope === 'daemon' || err.scope === 'connection' ||
              state.frame === null)) {
    text = `${err.code}: ${err.message}`;
    error = true;
  } else if (!state.connected) {
    text = 'Connecting to the gateway…';
  } else if (!openId) {
    text = 'Pick a session to watch.';
  } else if (state.frame === null) {
    const st = state.session ? state.session.state : '';
    text = st && TERMINAL.has(st) && state.session.newest_frame < 0
      ? `Session ${openId} is ${st} and holds no frame.`
      : `Waiting for the first frame of ${openId}…`;
  }
  ui.overlay.textContent = text;
  ui.overlay.hidden = text === '';
  ui.overlay.classList.toggle('error', error);
}

// ---------------------------------------------------------------------------------------------
// WebSocket

let ws = null;
let openId = new URLSearchParams(location.search).get('session') || null;
let reconnectDelay = 500;

function send(msg) {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg));
}

function connect() {
  const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
  ws = new WebSocket(url);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => {
    state.connected = true;
    reconnectDelay = 500;
    ui.conn.textContent = 'connected';
    ui.conn.className = 'conn on';
    clearBanner(['connection']);
    send({ op: 'list' });
    if (openId) openSession(openId, true);
    updateOverlay();
  };
  ws.onmessage = (ev) => {
    if (typeof ev.data === 'string') {
      let msg;
      try { msg = JSON.parse(ev.data); } catch (e) {
        reportError({ scope: 'page', code: 'BAD_MESSAGE', message: `unreadable message: ${e}` });
        return;
      }
      onMessage(msg);
    } else {
      onFrame(ev.data);
    }
  };
  ws.onclose = (ev) => {
    const was = state.connected;
    state.connected = false;
    ui.conn.textContent = 'disconnected';
    ui.conn.className = 'conn off';
    if (was || !state.errors.some((e) => e.scope === 'connection')) {
      reportError({ scope: 'connection', code: 'WEBSOCKET_CLOSED',
                    message: `the connection to the gateway closed (code ${ev.code}${ev.reason ? ', ' + ev.reason : ''}); reconnecting…` });
    }
    awaitingAck = null;
    setTimeout(connect, reconnectDelay);
    reconnectDelay = Math.min(reconnectDelay * 2, 5000);
  };
}

function onMessage(msg) {
  switch (msg.type) {
    case 'sessions':
      state.sessions = msg.sessions || [];
      state.unreachableNodes = msg.unreachable_nodes || [];
      clearBanner(['daemon']);   // the daemon answers (again)
      renderSessions();
      break;
    case 'session':
      onSession(msg.session);
      break;
    case 'gateway':
      state.gateway = msg;
      break;
    case 'error':
      if (msg.scope === 'frame' && seekInFlight !== null) {   // the frame asked for is not held
        seekInFlight = null;
        seekWanted = null;
      }
      reportError(msg);
      break;
    case 'control':
      if (!msg.ok) {
        reportError({ scope: 'control', code: msg.code || 'FAILED',
                      message: msg.message || `${msg.action} failed` });
      } else if (state.session && msg.state) {
        clearBanner(['control']);
        state.session.state = msg.state;
        updateControls();
        renderHead();
      }
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------------------------------------
// Sessions list

function fmtEta(s) {
  if (s === null || s === undefined || !isFinite(s)) return '–';
  s = Math.max(0, Math.round(s));
  if (s < 60) return `${s}s`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m}m ${String(s % 60).padStart(2, '0')}s`;
  return `${Math.floor(m / 60)}h ${String(m % 60).padStart(2, '0')}m`;
}

function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

function renderSessions() {
  const body = ui.sessionsBody;
  body.replaceChildren();
  for (const s of state.sessions) {
    const tr = el('tr');
    tr.dataset.session = s.id;
    if (s.id === openId) tr.classList.add('current');
    tr.append(el('td', 'id', s.id));
    const scene = el('td', 'scene', s.scene_name || '');
    scene.title = s.scene_name || '';
    tr.append(scene);
    const st = el('td');
    st.append(el('span', `state ${s.state}`, s.state));
    tr.append(st);
    const prog = el('td');
    const total = s.frames_total || 0;
    prog.append(el('div', '', `${s.frames_done ?? 0} / ${total}`));
    const bar = el('div', 'bar');
    const fill = el('div');
    fill.style.width = `${total ? Math.min(100, 100 * (s.frames_done || 0) / total) : 0}%`;
    bar.append(fill);
    prog.append(bar);
    tr.append(prog);
    tr.append(el('td', '', fmtEta(s.eta_s)));
    const labels = el('td');
    for (const [k, v] of Object.entries(s.labels || {})) labels.append(el('span', 'label', `${k}=${v}`));
    tr.append(labels);
    tr.addEventListener('click', () => openSession(s.id));
    body.append(tr);
  }
  ui.sessionsEmpty.hidden = state.sessions.length > 0;
  const away = state.unreachableNodes;
  ui.sessionsUnreachable.hidden = away.length === 0;
  ui.sessionsUnreachable.textContent = away.length
    ? `Not reachable: node ${away.join(', ')} (their sessions are not listed).` : '';
}

// ---------------------------------------------------------------------------------------------
// The open session

function openSession(id, reopen = false) {
  if (!reopen && id === openId && state.session) return;
  if (id !== openId || !reopen) resetSession();
  openId = id;
  const url = new URL(location.href);
  url.searchParams.set('session', id);
  history.replaceState(null, '', url);
  clearBanner(['session', 'control']);
  state.live = true;
  state.playing = true;
  seekWanted = null;
  awaitingAck = null;
  send({ op: 'open', session: id, particles: true, meshes: true });
  contentSent = null;
  renderSessions();
  updateControls();
  updateOverlay();
}

function resetSession() {
  state.session = null;
  state.frame = null;
  state.time = null;
  state.objectColours = {};
  pending = null;
  for (const m of meshes.values()) { scene.remove(m.mesh); m.mesh.geometry.dispose(); m.mesh.material.dispose(); }
  meshes.clear();
  points.visible = false;
  if (domainBox) { scene.remove(domainBox); domainBox.geometry.dispose(); domainBox = null; }
  framedFor = null;
  ui.legend.replaceChildren();
  ui.head.replaceChildren();
  needsRender = true;
}

let contentSent = null;
function sendContent() {
  const s = state.session;
  if (!s) return;
  const wantParticles = state.mode === 'particles' || !s.meshing;
  const wantMeshes = (state.mode === 'surfaces' && !!s.meshing) || (s.colliders || []).length > 0;
  const key = `${wantParticles}/${wantMeshes}`;
  if (key === contentSent) return;
  contentSent = key;
  send({ op: 'content', particles: wantParticles, meshes: wantMeshes });
}

function onSession(s) {
  if (!s || s.id !== openId) return;
  clearBanner(['session']);
  const first = !state.session;
  state.session = s;
  if (first || JSON.stringify(s.objects.map((o) => o.name)) !== JSON.stringify(Object.keys(state.objectColours))) {
    state.objectColours = {};
    s.objects.forEach((o, i) => { state.objectColours[o.name] = PALETTE[i % PALETTE.length]; });
    paintColours();
    renderLegend();
  }
  if (s.error) {
    if (!state.errors.some((e) => e.scope === 'session' && e.message === s.error)) {
      reportError({ scope: 'session', code: s.state || 'FAILED', message: s.error });
    }
  }
  if (first && !s.meshing && state.mode === 'surfaces') {
    // nothing to mesh: points it is (the toggle stays where the user put it for later sessions)
    ui.particles.checked = true;
  }
  ensureDomain(s.domain_extent);
  sendContent();
  updateSlider();
  updateControls();
  renderHead();
  updateOverlay();
}

function renderHead() {
  const s = state.session;
  ui.head.replaceChildren();
  if (!s) return;
  ui.head.append(el('b', '', s.id), ' ', el('span', `state ${s.state}`, s.state), ' ',
                 el('span', 'muted', s.scene_name || ''));
}

function renderLegend() {
  ui.legend.replaceChildren();
  for (const [name, colour] of Object.entries(state.objectColours)) {
    const row = el('div');
    const sw = el('span', 'sw');
    sw.style.background = colour;
    row.append(sw, name);
    ui.legend.append(row);
  }
  if (state.session && (state.session.colliders || []).length) {
    const row = el('div');
    const sw = el('span', 'sw');
    sw.style.background = COLLIDER_COLOUR;
    row.append(sw, `colliders (${state.session.colliders.length})`);
    ui.legend.append(row);
  }
}

function updateControls() {
  const s = state.session;
  const st = s ? s.state : '';
  ui.pause.disabled = !(st === 'RUNNING' || st === 'QUEUED' || st === 'BUILDING');
  ui.resume.disabled = st !== 'PAUSED';
  ui.cancel.disabled = !s || TERMINAL.has(st);
  const haveFrames = s && s.newest_frame >= 0;
  ui.slider.disabled = !haveFrames;
  ui.play.disabled = !haveFrames;
  ui.live.disabled = !haveFrames;
  ui.live.classList.toggle('active', state.live);
  ui.play.textContent = state.playing ? '❚❚' : '▶';
  ui.play.title = state.playing ? 'Pause playback' : 'Play';
  ui.particles.checked = state.mode === 'particles' || (s && !s.meshing);
  ui.particles.disabled = !!(s && !s.meshing);
}

function updateSlider() {
  const s = state.session;
  if (!s) return;
  const lo = Math.max(0, s.oldest_frame ?? 0);
  const hi = Math.max(lo, s.newest_frame ?? 0);
  ui.slider.min = lo;
  ui.slider.max = hi;
  if (!dragging && state.frame !== null) ui.slider.value = state.frame;
  ui.roRange.textContent = s.newest_frame >= 0 ? `[${lo} … ${hi}] / ${s.frames_total}` : '';
  ui.roRate.textContent = s.substeps_per_s ? Math.round(s.substeps_per_s).toLocaleString('en') : '–';
}

function control(action) {
  if (!openId) return;
  if (action === 'cancel' && !window.confirm(`Cancel session ${openId}? Its run stops for good.`)) return;
  send({ op: 'control', action });
}
ui.pause.addEventListener('click', () => control('pause'));
ui.resume.addEventListener('click', () => control('resume'));
ui.cancel.addEventListener('click', () => control('cancel'));

// ---------------------------------------------------------------------------------------------
// Timeline: follow live, seek, playback through held frames

let dragging = false;
let seekWanted = null;    // the frame the slider asks for, sent when the previous seek arrived
let seekInFlight = null;
let playTimer = null;

function seek(k) {
  k = Math.round(k);
  state.live = false;
  seekWanted = k;
  if (seekInFlight === null) {
    seekInFlight = k;
    send({ op: 'seek', frame: k });
  }
  updateControls();
}

function follow() {
  state.live = true;
  state.playing = true;
  seekWanted = null;
  seekInFlight = null;
  clearTimeout(playTimer);
  send({ op: 'follow' });
  updateControls();
}

ui.slider.addEventListener('pointerdown', () => { dragging = true; });
window.addEventListener('pointerup', () => { dragging = false; });
ui.slider.addEventListener('input', () => {
  state.playing = false;
  clearTimeout(playTimer);
  seek(Number(ui.slider.value));
});
ui.slider.addEventListener('change', () => { dragging = false; seek(Number(ui.slider.value)); });
ui.live.addEventListener('click', follow);
ui.play.addEventListener('click', () => {
  if (state.playing) {
    state.playing = false;
    clearTimeout(playTimer);
    if (state.live && state.frame !== null) seek(state.frame);   // freeze on the frame shown
  } else {
    state.playing = true;
    const s = state.session;
    if (!s || state.frame === null || state.frame >= s.newest_frame) follow();
    else schedulePlayStep();
  }
  updateControls();
});
ui.particles.addEventListener('change', () => {
  state.mode = ui.particles.checked ? 'particles' : 'surfaces';
  sendContent();
  // the gateway sends the frame on screen anew in the new form
  needsRender = true;
});

// Playback of held frames: one step per frame duration of simulated time (at least 1/30 s).
function schedulePlayStep() {
  clearTimeout(playTimer);
  if (!state.playing || state.live || !state.session) return;
  const s = state.session;
  const ms = Math.min(1000, Math.max(33, 1000 * (s.frame_duration || 0.04)));
  playTimer = setTimeout(() => {
    if (!state.playing || state.live) return;
    if (state.frame >= s.newest_frame) { follow(); return; }
    seek(state.frame + 1);
  }, ms);
}

// ---------------------------------------------------------------------------------------------
// Frames: "MPMF", uint32 header length, header JSON, arrays at the header's byte offsets

function parseFrame(buf) {
  if (buf.byteLength < 8) throw new Error(`frame of ${buf.byteLength} bytes`);
  const dv = new DataView(buf);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== 'MPMF') throw new Error(`frame magic "${magic}"`);
  const len = dv.getUint32(4, true);
  if (8 + len > buf.byteLength) throw new Error(`frame header of ${len} bytes past the end`);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 8, len)));
  return { header, buf };
}

function view(Type, buf, offset, count, what) {
  if (offset % Type.BYTES_PER_ELEMENT !== 0 || offset + count * Type.BYTES_PER_ELEMENT > buf.byteLength) {
    throw new Error(`${what}: ${count} values at ${offset} outside the ${buf.byteLength}-byte frame`);
  }
  return new Type(buf, offset, count);
}

let pending = null;       // the newest frame received, not yet rendered
let awaitingAck = null;

function onFrame(buf) {
  state.framesReceived++;
  state.frameBytes = buf.byteLength;
  let f;
  try { f = parseFrame(buf); } catch (e) {
    reportError({ scope: 'page', code: 'BAD_FRAME', message: String(e.message || e) });
    return;
  }
  const h = f.header;
  if (h.session !== openId) {           // a frame of a session no longer open: let the next come
    send({ op: 'ack', frame: h.frame });
    return;
  }
  if (seekInFlight !== null && !h.live) {
    seekInFlight = null;
    if (seekWanted !== null && seekWanted !== h.frame) {
      const k = seekWanted;
      seekWanted = null;
      seek(k);
    } else {
      seekWanted = null;
    }
  }
  if (pending) send({ op: 'ack', frame: pending.header.frame });   // dropped for this newer one
  pending = f;                          // newest wins
  awaitingAck = h.frame;
  clearBanner(['frame']);
}

// ---------------------------------------------------------------------------------------------
// three.js scene

// ?aa=0 turns multisampling off (it is the dearest part of a frame on a software rasteriser).
const renderer = new THREE.WebGLRenderer({ antialias: new URLSearchParams(location.search).get('aa') !== '0' });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
ui.view.append(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(BACKGROUND);
window.viewerScene = scene;   // for tests and the console
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
camera.position.set(2.2, 1.6, 2.6);
scene.add(camera);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0.5, 0.4, 0.5);
controls.addEventListener('change', () => { needsRender = true; });

// Lights: a strong ambient term keeps every face in its object's hue, a key light from over the
// camera's shoulder shows the shape.
scene.add(new THREE.AmbientLight(0xffffff, 1.1));
const key = new THREE.DirectionalLight(0xffffff, 2.8);
key.position.set(0.6, 1.0, 0.4);
camera.add(key);
camera.add(key.target);
key.target.position.set(0, 0, -1);

// Particles: one Points object; uint16 positions go to the GPU as normalised shorts and the
// object's scale turns them into domain coordinates.
const pointsMaterial = new THREE.PointsMaterial({ size: 0.006, vertexColors: true, sizeAttenuation: true });
const points = new THREE.Points(new THREE.BufferGeometry(), pointsMaterial);
points.frustumCulled = false;
points.visible = false;
scene.add(points);
let pointColourKey = null;

const meshes = new Map();   // "object:i" / "collider:i" -> {mesh, capV, capI}
let domainBox = null;
let framedFor = null;
const domainSphere = new THREE.Sphere(new THREE.Vector3(0.5, 0.5, 0.5), 0.87);

function ensureDomain(extent) {
  if (!extent || extent.length !== 3) return;
  const key = extent.join(',');
  if (domainBox && domainBox.userData.key === key) return;
  if (domainBox) { scene.remove(domainBox); domainBox.geometry.dispose(); }
  const [x, y, z] = extent;
  const geo = new THREE.EdgesGeometry(new THREE.BoxGeometry(x, y, z));
  domainBox = new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ color: 0x8a9099 }));
  domainBox.position.set(x / 2, y / 2, z / 2);
  domainBox.userData.key = key;
  scene.add(domainBox);
  const m = Math.max(x, y, z);
  domainSphere.center.set(x / 2, y / 2, z / 2);
  domainSphere.radius = Math.hypot(x, y, z) / 2;
  pointsMaterial.size = m / 160;
  if (framedFor !== key) {              // frame the domain once per session
    framedFor = key;
    controls.target.set(x / 2, y * 0.4, z / 2);
    camera.position.set(x / 2 + 1.25 * m, y * 0.4 + 0.95 * m, z / 2 + 1.9 * m);
    camera.near = m / 100;
    camera.far = m * 20;
    camera.updateProjectionMatrix();
    controls.update();
  }
  needsRender = true;
}

function objectColour(i) {
  const s = state.session;
  const name = s && s.objects[i] ? s.objects[i].name : null;
  return (name && state.objectColours[name]) || PALETTE[i % PALETTE.length];
}

function paintColours() {
  for (const [k, m] of meshes) {
    if (k.startsWith('object:')) m.mesh.material.color.set(objectColour(m.index));
  }
  pointColourKey = null;
  needsRender = true;
}

// Area-weighted vertex normals over the used part of the buffers.
function computeNormals(pos, idx, nv, ni, out) {
  out.fill(0, 0, nv);
  for (let t = 0; t < ni; t += 3) {
    const a = idx[t] * 3, b = idx[t + 1] * 3, c = idx[t + 2] * 3;
    const ux = pos[b] - pos[a], uy = pos[b + 1] - pos[a + 1], uz = pos[b + 2] - pos[a + 2];
    const vx = pos[c] - pos[a], vy = pos[c + 1] - pos[a + 1], vz = pos[c + 2] - pos[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    out[a] += nx; out[a + 1] += ny; out[a + 2] += nz;
    out[b] += nx; out[b + 1] += ny; out[b + 2] += nz;
    out[c] += nx; out[c + 1] += ny; out[c + 2] += nz;
  }
  for (let i = 0; i < nv; i += 3) {
    const l = Math.hypot(out[i], out[i + 1], out[i + 2]) || 1;
    out[i] /= l; out[i + 1] /= l; out[i + 2] /= l;
  }
}

// Puts one frame mesh into its three.js mesh, reusing the GPU buffers while they are big enough.
function updateMesh(buf, m) {
  const key = `${m.kind}:${m.index}`;
  const vtx = view(Float32Array, buf, m.vertices.offset, m.vertices.count, `mesh ${m.name} vertices`);
  const idx = view(Uint32Array, buf, m.indices.offset, m.indices.count, `mesh ${m.name} indices`);
  let entry = meshes.get(key);
  if (!entry || entry.capV < vtx.length || entry.capI < idx.length) {
    const capV = 3 * (Math.ceil(vtx.length / 3 * 1.25) + 1);   // whole vertices and triangles
    const capI = 3 * (Math.ceil(idx.length / 3 * 1.25) + 1);
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(capV), 3).setUsage(THREE.DynamicDrawUsage));
    geo.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(capV), 3).setUsage(THREE.DynamicDrawUsage));
    geo.setIndex(new THREE.BufferAttribute(new Uint32Array(capI), 1).setUsage(THREE.DynamicDrawUsage));
    if (entry) {
      entry.mesh.geometry.dispose();
      entry.mesh.geometry = geo;
    } else {
      const colour = m.kind === 'collider' ? COLLIDER_COLOUR : objectColour(m.index);
      const mat = new THREE.MeshLambertMaterial({ color: colour, side: THREE.DoubleSide });
      const mesh = new THREE.Mesh(geo, mat);
      mesh.frustumCulled = false;
      mesh.name = m.name;
      scene.add(mesh);
      entry = { mesh, index: m.index, kind: m.kind };
      meshes.set(key, entry);
    }
    entry.capV = capV;
    entry.capI = capI;
  }
  const geo = entry.mesh.geometry;
  const pa = geo.getAttribute('position');
  const na = geo.getAttribute('normal');
  const ia = geo.getIndex();
  pa.array.set(vtx);
  ia.array.set(idx);
  if (m.normals && m.normals.count === vtx.length) {
    na.array.set(view(Float32Array, buf, m.normals.offset, m.normals.count, `mesh ${m.name} normals`));
  } else {
    computeNormals(pa.array, ia.array, vtx.length, idx.length, na.array);
  }
  for (const a of [pa, na, ia]) { a.clearUpdateRanges(); }
  pa.addUpdateRange(0, vtx.length);
  na.addUpdateRange(0, vtx.length);
  ia.addUpdateRange(0, idx.length);
  pa.needsUpdate = na.needsUpdate = ia.needsUpdate = true;
  geo.setDrawRange(0, idx.length);
  geo.boundingSphere = domainSphere;    // not recomputed over the buffers' unused tails
  entry.seen = true;
}

function updatePoints(buf, h) {
  const n = h.particles | 0;
  const geo = points.geometry;
  const p = h.positions;
  let attr;
  if (p.encoding === 'uint16') {
    attr = new THREE.BufferAttribute(view(Uint16Array, buf, p.offset, 3 * n, 'positions'), 3, true);
    const e = p.extent || [1, 1, 1];
    points.scale.set(e[0], e[1], e[2]);
  } else {
    attr = new THREE.BufferAttribute(view(Float32Array, buf, p.offset, 3 * n, 'positions'), 3);
    points.scale.set(1, 1, 1);
  }
  // A new attribute per frame (the frame's own bytes, no copy); the old one's GPU buffer goes
  // with a geometry dispose when the type or size changes, otherwise it is refilled in place.
  const old = geo.getAttribute('position');
  if (old && old.array.constructor === attr.array.constructor && old.count === n) {
    old.array = attr.array;
    old.needsUpdate = true;
  } else {
    geo.dispose();
    geo.setAttribute('position', attr);
  }
  // Colours by object index; recomputed only when the object array or the palette changed.
  const obj = h.object ? view(Uint16Array, buf, h.object.offset, n, 'object') : null;
  let colours = geo.getAttribute('color');
  if (!colours || colours.count !== n) {
    colours = new THREE.BufferAttribute(new Uint8Array(3 * n), 3, true);
    geo.setAttribute('color', colours);
    pointColourKey = null;
  }
  const ck = obj ? `${n}:${hashSample(obj)}` : `${n}:none`;
  if (ck !== pointColourKey) {
    pointColourKey = ck;
    const rgb = [];
    const nObj = state.session ? state.session.objects.length : 1;
    for (let i = 0; i < Math.max(1, nObj); i++) {
      const c = new THREE.Color(objectColour(i));
      rgb.push([Math.round(c.r * 255), Math.round(c.g * 255), Math.round(c.b * 255)]);
      // Color.set takes sRGB and keeps linear; vertex colours are linear too
    }
    const a = colours.array;
    for (let i = 0; i < n; i++) {
      const c = rgb[obj ? obj[i] % rgb.length : 0];
      a[3 * i] = c[0]; a[3 * i + 1] = c[1]; a[3 * i + 2] = c[2];
    }
    colours.needsUpdate = true;
  }
  geo.setDrawRange(0, n);
  geo.boundingSphere = domainSphere;    // in the Points' own (possibly scaled) space: only for sorting
}

function hashSample(a) {
  let h = a.length;
  const step = Math.max(1, Math.floor(a.length / 64));
  for (let i = 0; i < a.length; i += step) h = (h * 31 + a[i]) | 0;
  return h;
}

function applyFrame(f) {
  const h = f.header;
  const buf = f.buf;
  for (const m of meshes.values()) m.seen = false;
  let objectMeshes = 0;
  for (const m of h.meshes || []) {
    updateMesh(buf, m);
    if (m.kind !== 'collider') objectMeshes++;
  }
  const showSurfaces = state.mode === 'surfaces' && objectMeshes > 0;
  for (const m of meshes.values()) {
    // colliders stay from the frame that last carried them; object surfaces show only this frame's
    m.mesh.visible = m.kind === 'collider' ? true : (m.seen && showSurfaces);
  }
  if (h.particles > 0 && h.positions && !showSurfaces) {
    updatePoints(buf, h);
    points.visible = true;
  } else {
    points.visible = false;
  }
  state.frame = h.frame;
  state.time = h.time;
  if (state.session && h.frame > state.session.newest_frame) state.session.newest_frame = h.frame;
}

// ---------------------------------------------------------------------------------------------
// Render loop: newest frame in, render, ack

let needsRender = true;
let fpsCount = 0;
let fpsSince = performance.now();

function resize() {
  const w = ui.view.clientWidth || 1, h = ui.view.clientHeight || 1;
  const c = renderer.domElement;
  if (c.width !== Math.floor(w * renderer.getPixelRatio()) || c.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, true);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    needsRender = true;
  }
}

function tick() {
  requestAnimationFrame(tick);
  resize();
  let rendered = null;
  if (pending) {
    const f = pending;
    pending = null;
    try {
      applyFrame(f);
      rendered = f.header.frame;
    } catch (e) {
      reportError({ scope: 'page', code: 'BAD_FRAME', message: String(e.message || e) });
      send({ op: 'ack', frame: f.header.frame });
    }
    needsRender = true;
  }
  if (needsRender) {
    needsRender = false;
    renderer.render(scene, camera);
  }
  if (rendered !== null) {
    state.framesRendered++;
    fpsCount++;
    send({ op: 'ack', frame: rendered });
    if (awaitingAck === rendered) awaitingAck = null;
    ui.roFrame.textContent = String(state.frame);
    ui.roTime.textContent = state.time !== null && state.time !== undefined ? Number(state.time).toFixed(3) : '–';
    updateSlider();
    updateControls();
    updateOverlay();
    if (!state.live && state.playing) schedulePlayStep();
  }
  const now = performance.now();
  if (now - fpsSince >= 1000) {
    ui.roFps.textContent = state.session ? `${(1000 * fpsCount / (now - fpsSince)).toFixed(1)} fps` : '';
    fpsCount = 0;
    fpsSince = now;
  }
}

window.addEventListener('resize', () => { needsRender = true; });
updateControls();
updateOverlay();
connect();
requestAnimationFrame(tick);

// The viewer in a real browser: Debian's chromium, headless, WebGL through SwiftShader, driven
// by puppeteer-core, against a real mpmd running scenes/default.json and a real `mpmctl view`.
//   MPMD=build/server/service/mpmd MPMCTL=build/client/cli/mpmctl MPM_SCENES=scenes \
//   MPM_VIEWER_SCREENSHOTS=build/viewer-screenshots node tests/viewer/viewer_test.mjs
// Checks: the page lists the session and opens it; two screenshots 2 s apart both hold every
// object's colour and differ; scrubbing to 0 shows frame 0; the pause button pauses the session
// (mpmctl status); a CPU-throttled page keeps the gateway's bytes held under three frames and
// still reaches the newest frame; an unreachable daemon, a wrong token, a deleted session and a
// closed WebSocket each show their error on the page. Exits 77 (ctest's SKIP_RETURN_CODE) with
// a SKIP line when chromium or client/viewer/node_modules is missing.
import { spawn, execFile } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const viewerDir = path.join(root, 'client/viewer');
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
const SKIP = 77;

function skip(why) {
  console.log(`SKIP: viewer browser test: ${why}`);
  process.exit(SKIP);
}
if (!fs.existsSync(chromium)) skip(`${chromium} is missing (apt-get install chromium; scripts/deps.sh)`);
if (!fs.existsSync(path.join(viewerDir, 'node_modules/puppeteer-core'))) {
  skip('client/viewer/node_modules is missing (npm ci in client/viewer; scripts/deps.sh)');
}
const puppeteer = createRequire(path.join(viewerDir, 'package.json'))('puppeteer-core');

const MPMD = process.env.MPMD || path.join(root, 'build/server/service/mpmd');
const MPMCTL = process.env.MPMCTL || path.join(root, 'build/client/cli/mpmctl');
const SCENES = process.env.MPM_SCENES || path.join(root, 'scenes');
const SHOTS = process.env.MPM_VIEWER_SCREENSHOTS || path.join(root, 'build/viewer-screenshots');
for (const [name, p] of [['MPMD', MPMD], ['MPMCTL', MPMCTL]]) {
  if (!fs.existsSync(p)) { console.error(`viewer_test: ${name} ${p} does not exist`); process.exit(1); }
}
fs.mkdirSync(SHOTS, { recursive: true });
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'mpm_viewer_test_'));

// ---------------------------------------------------------------------------------------------
// Checks, processes, waiting

let passed = 0, failed = 0;
const t0 = Date.now();
const stamp = () => `${((Date.now() - t0) / 1000).toFixed(1).padStart(6)}s`;
function log(msg) { console.log(`${stamp()} ${msg}`); }
function check(ok, what, detail = '') {
  if (ok) { passed++; log(`ok   ${what}${detail ? ': ' + detail : ''}`); } else { failed++; log(`FAIL ${what}${detail ? ': ' + detail : ''}`); }
  return ok;
}
class Fatal extends Error {}
function require_(ok, what, detail = '') { if (!check(ok, what, detail)) throw new Fatal(what); }

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function waitFor(fn, timeoutMs, stepMs = 200) {
  const end = Date.now() + timeoutMs;
  let last;
  for (;;) {
    try { last = await fn(); } catch (e) { last = undefined; }
    if (last) return last;
    if (Date.now() > end) return last;
    await sleep(stepMs);
  }
}

const children = [];
function start(name, argv) {
  const logFile = path.join(work, `${name}.log`);
  const out = fs.openSync(logFile, 'w');
  const child = spawn(argv[0], argv.slice(1), { stdio: ['ignore', out, out] });
  fs.closeSync(out);
  child.logFile = logFile;
  child.label = name;
  child.exited = null;
  child.on('exit', (code, sig) => { child.exited = sig || code; });
  children.push(child);
  return child;
}
function logOf(child) { try { return fs.readFileSync(child.logFile, 'utf8'); } catch { return ''; } }
async function stop(child) {
  if (!child || child.exited !== null) return;
  child.kill('SIGTERM');
  if (!(await waitFor(() => child.exited !== null, 5000, 50))) child.kill('SIGKILL');
}

function run(argv, timeoutMs = 30000) {
  return new Promise((resolve) => {
    execFile(argv[0], argv.slice(1), { timeout: timeoutMs }, (err, stdout, stderr) => {
      resolve({ code: err ? (typeof err.code === 'number' ? err.code : -1) : 0, out: stdout, err: stderr });
    });
  });
}

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
    s.on('error', reject);
  });
}

async function httpGet(url) {
  const r = await fetch(url);
  return { status: r.status, text: await r.text() };
}

// A gateway (`mpmctl view`) on a free port, ready when it serves its page.
async function startGateway(name, mpmctlArgs) {
  const port = await freePort();
  const child = start(name, [MPMCTL, ...mpmctlArgs, 'view', '--listen', `127.0.0.1:${port}`]);
  const url = `http://127.0.0.1:${port}/`;
  const up = await waitFor(async () => (await httpGet(url)).status === 200, 15000);
  require_(up, `${name} serves the page`, up ? url : `not up; its log:\n${logOf(child)}`);
  return { child, port, url };
}

// ---------------------------------------------------------------------------------------------
// Screenshots and their colours

// Pixels of each colour in a PNG (counted in the page: the browser decodes its own screenshot):
// a pixel counts for a colour when it is saturated and bright enough and its hue is within 14
// degrees, so lit and shaded faces of an object both count.
async function colourCounts(page, png, colours) {
  return page.evaluate(async (b64, cols) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = new OffscreenCanvas(img.width, img.height);
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, img.width, img.height).data;
    const hsv = (r, gg, b) => {
      const mx = Math.max(r, gg, b), mn = Math.min(r, gg, b), dd = mx - mn;
      let h = 0;
      if (dd > 0) {
        if (mx === r) h = ((gg - b) / dd) % 6; else if (mx === gg) h = (b - r) / dd + 2; else h = (r - gg) / dd + 4;
        h *= 60; if (h < 0) h += 360;
      }
      return [h, mx ? dd / mx : 0, mx / 255];
    };
    const targets = Object.entries(cols).map(([name, hex]) => {
      const v = parseInt(hex.slice(1), 16);
      return [name, hsv((v >> 16) & 255, (v >> 8) & 255, v & 255)[0]];
    });
    const counts = Object.fromEntries(targets.map(([n]) => [n, 0]));
    for (let i = 0; i < d.length; i += 4) {
      const [h, s, v] = hsv(d[i], d[i + 1], d[i + 2]);
      if (s < 0.35 || v < 0.12) continue;
      for (const [n, h0] of targets) {
        const dh = Math.abs(h - h0);
        if (Math.min(dh, 360 - dh) <= 14) counts[n]++;
      }
    }
    return counts;
  }, png.toString('base64'), colours);
}

// Pixels that differ by more than 24 in some channel between two PNGs of the same size.
async function pixelsDiffering(page, a, b) {
  return page.evaluate(async (a64, b64) => {
    const load = async (s) => {
      const img = new Image(); img.src = `data:image/png;base64,${s}`; await img.decode();
      const c = new OffscreenCanvas(img.width, img.height); const g = c.getContext('2d');
      g.drawImage(img, 0, 0); return g.getImageData(0, 0, img.width, img.height).data;
    };
    const x = await load(a64), y = await load(b64);
    if (x.length !== y.length) return -1;
    let n = 0;
    for (let i = 0; i < x.length; i += 4) {
      if (Math.abs(x[i] - y[i]) > 24 || Math.abs(x[i + 1] - y[i + 1]) > 24 || Math.abs(x[i + 2] - y[i + 2]) > 24) n++;
    }
    return n;
  }, a.toString('base64'), b.toString('base64'));
}

async function viewShot(page, name) {
  const el = await page.$('#stage');
  const png = Buffer.from(await el.screenshot({ type: 'png' }));
  fs.writeFileSync(path.join(SHOTS, `${name}.png`), png);
  return png;
}
async function pageShot(page, name) {
  await page.screenshot({ path: path.join(SHOTS, `${name}.png`) });
}

const vs = (page) => page.evaluate(() => {
  const s = window.viewerState;
  return { connected: s.connected, frame: s.frame, time: s.time, live: s.live, framesRendered: s.framesRendered,
           framesReceived: s.framesReceived, frameBytes: s.frameBytes, errors: s.errors,
           objectColours: s.objectColours, session: s.session, sessions: s.sessions };
});
async function banner(page) {
  return page.evaluate(() => {
    const b = document.getElementById('banner');
    const o = document.getElementById('overlay');
    return { shown: !b.hidden && b.offsetHeight > 0, text: b.textContent.replace(/\s+/g, ' ').trim(),
             overlay: o.hidden ? '' : o.textContent };
  });
}
async function waitError(page, code, timeoutMs = 20000) {
  const ok = await waitFor(async () => {
    const b = await banner(page);
    const st = await vs(page);
    return b.shown && b.text.includes(code) && st.errors.some((e) => e.code === code) ? b : null;
  }, timeoutMs);
  return ok;
}

async function status(server, id, token) {
  const r = await run([MPMCTL, '--server', server, ...(token ? ['--token', token] : []), 'status', id]);
  const m = /state: (\w+)/.exec(r.out);
  return m ? m[1] : `(exit ${r.code}: ${r.err.trim()})`;
}

// ---------------------------------------------------------------------------------------------

const browserArgs = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                     '--ignore-gpu-blocklist', '--enable-webgl', '--window-size=1280,800'];
let browser = null;

const pageErrors = [];   // script errors and console errors of the pages while they should have none
async function newPage(url) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  page.expectErrors = false;
  page.on('pageerror', (e) => { log(`page error: ${e.message}`); pageErrors.push(e.message); });
  page.on('console', (m) => {
    if (m.type() !== 'error' && m.type() !== 'warning') return;
    log(`page console ${m.type()}: ${m.text()}`);
    if (m.type() === 'error' && !page.expectErrors) pageErrors.push(m.text());
  });
  await page.goto(url, { waitUntil: 'load' });
  return page;
}

async function main() {
  // The daemon and the session.
  const port = await freePort();
  const server = `127.0.0.1:${port}`;
  const mpmd = start('mpmd', [MPMD, '--listen', server, '--require-session-metadata', '--log-level', 'warning', '--data-dir', path.join(work, 'data')]);
  const healthy = await waitFor(async () => (await run([MPMCTL, '--server', server, '--timeout', '2', 'health'])).code === 0, 20000);
  require_(healthy, 'mpmd is healthy', healthy ? server : logOf(mpmd));

  const scene = path.join(SCENES, 'default.json');
  const sub = await run([MPMCTL, '--server', server, '--json', 'submit', scene, '--label', 'test=viewer', '--paused']);
  const idm = /"id":"(s-[a-z0-9-]+)"/.exec(sub.out);
  require_(sub.code === 0 && idm, 'submit scenes/default.json (paused)', idm ? idm[1] : `${sub.out}${sub.err}`);
  const id = idm[1];

  const gw = await startGateway('gateway', ['--server', server]);
  browser = await puppeteer.launch({ executablePath: chromium, headless: true, args: browserArgs,
                                     protocolTimeout: 120000 });
  const page = await newPage(gw.url);

  // WebGL works (else every later check is about a blank canvas).
  const gl = await page.evaluate(() => {
    const c = document.createElement('canvas');
    const g = c.getContext('webgl2') || c.getContext('webgl');
    if (!g) return null;
    const ext = g.getExtension('WEBGL_debug_renderer_info');
    return ext ? g.getParameter(ext.UNMASKED_RENDERER_WEBGL) : 'webgl';
  });
  require_(!!gl, 'WebGL in headless chromium', gl || 'no context');

  // The list shows the session; a click opens it.
  const row = await page.waitForSelector(`tr[data-session="${id}"]`, { timeout: 15000 }).catch(() => null);
  require_(!!row, 'the sessions list shows the session', id);
  const rowText = await page.$eval(`tr[data-session="${id}"]`, (e) => e.textContent);
  check(/PAUSED|QUEUED|BUILDING|RUNNING/.test(rowText) && rowText.includes('test=viewer'),
        'the row has the state and the label', rowText.replace(/\s+/g, ' '));
  await pageShot(page, '01-sessions');
  // Clicked inside the page on the row as it is now: the list is re-rendered every second, so
  // a handle from waitForSelector may already be detached (seen once in CI).
  await page.$eval(`tr[data-session="${id}"]`, (e) => e.click());
  const opened = await waitFor(async () => { const s = await vs(page); return s.session && s.session.id === id; }, 15000);
  require_(!!opened, 'clicking the row opens the session');
  let r = await run([MPMCTL, '--server', server, 'resume', id]);
  check(r.code === 0, 'mpmctl resume', r.err.trim());

  // The first frames, each object's colour, and frames that advance.
  const first = await waitFor(async () => { const s = await vs(page); return s.frame !== null && s.frame >= 2 ? s : null; }, 120000, 250);
  require_(!!first, 'frames arrive and render', first ? `frame ${first.frame}, ${first.frameBytes} bytes` : '');
  const colours = first.objectColours;
  check(Object.keys(colours).length === 3, 'three objects with a colour each', JSON.stringify(colours));
  await sleep(500);
  const shotA = await viewShot(page, '02-live-a');
  const stA = await vs(page);
  await sleep(2000);
  const shotB = await viewShot(page, '03-live-b');
  const stB = await vs(page);
  const countsA = await colourCounts(page, shotA, colours);
  const countsB = await colourCounts(page, shotB, colours);
  for (const [name] of Object.entries(colours)) {
    check(countsA[name] > 200 && countsB[name] > 200, `screenshots show ${name} (${colours[name]})`,
          `${countsA[name]} and ${countsB[name]} pixels`);
  }
  const differing = await pixelsDiffering(page, shotA, shotB);
  check(stB.frame > stA.frame && differing > 100, 'the two screenshots 2 s apart differ',
        `frames ${stA.frame} -> ${stB.frame}, ${differing} pixels differ`);
  check(stA.live && stB.live, 'the page follows live');

  // Page frame rate while following live (bounded by the simulation's own rate).
  {
    const s0 = await vs(page);
    const d0 = s0.session.frames_done;
    await sleep(4000);
    const s1 = await vs(page);
    const fps = (s1.framesRendered - s0.framesRendered) / 4;
    const simFps = (s1.session.frames_done - d0) / 4;
    log(`info page renders ${fps.toFixed(2)} frames/s following live; the session produced ${simFps.toFixed(2)} frames/s; ${s1.frameBytes} bytes per frame`);
  }

  // Scrubbing to 0 shows frame 0.
  await page.evaluate(() => {
    const s = document.getElementById('slider');
    s.value = '0';
    s.dispatchEvent(new Event('input', { bubbles: true }));
    s.dispatchEvent(new Event('change', { bubbles: true }));
  });
  const at0 = await waitFor(async () => { const s = await vs(page); return s.frame === 0 && !s.live ? s : null; }, 15000);
  check(!!at0, 'scrubbing the slider to 0 shows frame 0', at0 ? `t = ${at0.time}` : '');
  const shot0 = await viewShot(page, '04-frame0');
  const counts0 = await colourCounts(page, shot0, colours);
  check(Object.values(counts0).every((n) => n > 200), 'frame 0 shows every object', JSON.stringify(counts0));
  await sleep(1500);
  check((await vs(page)).frame === 0, 'the page stays on frame 0 (not following)');

  // Playback from 0 steps through held frames.
  await page.click('#btn-play');
  await sleep(1500);
  const played = await vs(page);
  check(played.frame > 0, 'play steps through held frames', `frame ${played.frame}`);

  // Follow live again, then the pause button pauses the session.
  await page.click('#btn-live');
  const live = await waitFor(async () => { const s = await vs(page); return s.live && s.frame > played.frame ? s : null; }, 20000);
  check(!!live, '"follow live" goes back to the newest frames', live ? `frame ${live.frame}` : '');
  await page.click('#btn-pause');
  const paused = await waitFor(async () => (await status(server, id)) === 'PAUSED', 15000);
  check(!!paused, 'the pause button pauses the session (mpmctl status: PAUSED)', await status(server, id));
  const pausedUi = await waitFor(async () => (await vs(page)).session.state === 'PAUSED', 5000);
  check(!!pausedUi, 'the page shows PAUSED');
  await pageShot(page, '05-paused');

  // A slow browser: CPU throttled 20x on a resumed session. The gateway holds few bytes and the
  // page still gets to the newest frame.
  const cdp = await page.createCDPSession();
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 20 });
  await page.click('#btn-resume');
  const resumed = await waitFor(async () => (await status(server, id)) === 'RUNNING', 15000);
  check(!!resumed, 'the resume button resumes the session', await status(server, id));
  const sSlow0 = await vs(page);
  let maxHeld = 0, maxFrameBytes = sSlow0.frameBytes, stats = null;
  for (let i = 0; i < 16; i++) {
    await sleep(500);
    stats = JSON.parse((await httpGet(`${gw.url}stats`)).text);
    maxHeld = Math.max(maxHeld, stats.max_bytes_held);
    maxFrameBytes = Math.max(maxFrameBytes, (await vs(page)).frameBytes);
  }
  const sSlow1 = await vs(page);
  const produced = sSlow1.session.frames_done - sSlow0.session.frames_done;
  log(`info throttled page: rendered ${sSlow1.framesRendered - sSlow0.framesRendered} frames in 8 s while the session produced ${produced}; /stats ${JSON.stringify(stats)}`);
  check(maxHeld > 0 && maxHeld <= 3 * maxFrameBytes, 'the gateway holds at most 3 frames for a slow page',
        `max_bytes_held ${maxHeld}, frame ${maxFrameBytes} bytes`);
  r = await run([MPMCTL, '--server', server, 'pause', id]);
  const newest = await waitFor(async () => {
    const s = await vs(page);
    return s.session.state === 'PAUSED' ? s.session.newest_frame : null;
  }, 15000);
  const light = () => page.evaluate(() => ({ frame: viewerState.frame, rx: viewerState.framesReceived,
                                               n: viewerState.framesRendered, connected: viewerState.connected,
                                               live: viewerState.live, gateway: viewerState.gateway,
                                               errors: viewerState.errors.slice(-3) }));
  const caught = await waitFor(async () => { const s = await light(); return s.frame === newest ? s : null; }, 60000, 1000);
  const last = await light();
  check(newest !== null && !!caught, 'the throttled page reaches the newest frame',
        `newest ${newest}, page ${last.frame} (frames received ${last.rx}, rendered ${last.n}, live ${last.live}); ` +
        `gateway ${JSON.stringify(last.gateway)}; errors ${JSON.stringify(last.errors)}; /stats ${(await httpGet(`${gw.url}stats`)).text}`);
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 1 });
  await viewShot(page, '06-throttled-newest');

  // Page frame rate over held frames (playback from 0 for up to 8 s, paced at most 30 frames/s).
  {
    await page.evaluate(() => {
      const s = document.getElementById('slider');
      s.value = '0';
      s.dispatchEvent(new Event('input', { bubbles: true }));
      s.dispatchEvent(new Event('change', { bubbles: true }));
    });
    await waitFor(async () => (await vs(page)).frame === 0, 10000);
    const s0 = await vs(page);
    const tStart = Date.now();
    await page.click('#btn-play');
    await waitFor(async () => (await vs(page)).frame >= newest, 8000, 100);  // 8 s at most: a rate, not a race
    const s1 = await vs(page);
    const secs = (Date.now() - tStart) / 1000;
    log(`info playback of held frames 0..${s1.frame}: ${((s1.framesRendered - s0.framesRendered) / secs).toFixed(1)} frames/s (${s1.frameBytes} bytes per frame)`);
  }
  check(pageErrors.length === 0, 'no script or console errors on the page', pageErrors.slice(0, 3).join(' | '));
  page.expectErrors = true;   // from here on the page meets errors on purpose

  // Errors. A deleted session: NOT_FOUND on the page that watches it.
  r = await run([MPMCTL, '--server', server, 'delete', id]);
  check(r.code === 0, 'mpmctl delete', r.err.trim());
  const nf = await waitError(page, 'NOT_FOUND');
  check(!!nf, 'a deleted session shows NOT_FOUND', nf ? nf.text : JSON.stringify(await banner(page)));
  await pageShot(page, '07-error-not-found');
  await page.close();

  // An unreachable daemon: UNAVAILABLE.
  const closed = await freePort();
  const gwDown = await startGateway('gateway-unreachable', ['--server', `127.0.0.1:${closed}`, '--timeout', '2']);
  const pDown = await newPage(gwDown.url);
  pDown.expectErrors = true;
  const un = await waitError(pDown, 'UNAVAILABLE');
  check(!!un, 'an unreachable daemon shows UNAVAILABLE', un ? un.text : JSON.stringify(await banner(pDown)));
  check((await banner(pDown)).overlay !== '', 'the view says so too (no blank canvas)', (await banner(pDown)).overlay);
  await pageShot(pDown, '08-error-unavailable');
  // The gateway goes away: the page says the WebSocket closed.
  await stop(gwDown.child);
  const wsClosed = await waitError(pDown, 'WEBSOCKET_CLOSED', 10000);
  check(!!wsClosed, 'a closed WebSocket shows on the page', wsClosed ? wsClosed.text : '');
  check((await vs(pDown)).connected === false, 'viewerState.connected is false');
  await pDown.close();

  // A wrong token against a daemon with tokens: UNAUTHENTICATED.
  const tokens = path.join(work, 'tokens');
  fs.writeFileSync(tokens, '# viewer test\nviewer-token-0123456789 viewer\n');
  const port2 = await freePort();
  const server2 = `127.0.0.1:${port2}`;
  const mpmd2 = start('mpmd-tokens', [MPMD, '--listen', server2, '--auth-tokens', tokens, '--log-level', 'warning']);
  const healthy2 = await waitFor(async () => (await run([MPMCTL, '--server', server2, '--token', 'viewer-token-0123456789', '--timeout', '2', 'health'])).code === 0, 20000);
  require_(healthy2, 'mpmd with --auth-tokens is healthy', healthy2 ? server2 : logOf(mpmd2));
  const gwTok = await startGateway('gateway-wrong-token', ['--server', server2, '--token', 'wrong-token-0123456789']);
  const pTok = await newPage(gwTok.url);
  pTok.expectErrors = true;
  const ua = await waitError(pTok, 'UNAUTHENTICATED');
  check(!!ua, 'a wrong token shows UNAUTHENTICATED', ua ? ua.text : JSON.stringify(await banner(pTok)));
  await pageShot(pTok, '09-error-unauthenticated');
  await pTok.close();
}

let code = 0;
try {
  await main();
} catch (e) {
  if (!(e instanceof Fatal)) { failed++; log(`FAIL ${e.stack || e}`); }
  code = 1;
} finally {
  if (browser) await browser.close().catch(() => {});
  for (const c of children) await stop(c);
  if (failed) {
    for (const c of children) log(`--- ${c.label} log (${c.logFile}):\n${logOf(c).slice(-4000)}`);
  }
  fs.rmSync(work, { recursive: true, force: true });
}
console.log(`screenshots in ${SHOTS}`);
console.log(`viewer: ${passed} passed, ${failed} failed`);
process.exit(failed || code ? 1 : 0);

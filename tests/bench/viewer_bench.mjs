// viewer_bench: the frame rate the browser viewer shows, and the gateway's CPU share, for a
// session that already exists (e.g. scenes/dam-break.json's 1,048,576 particles, paused after
// a few frames). Starts `mpmctl view` against --server, opens the page in headless chromium
// (SwiftShader: software WebGL, a lower bound for a real GPU), scrubs through the held frames
// in turn for --seconds (each one fetched, sent, uploaded and drawn), and prints frames shown
// per second, bytes per frame and the gateway's CPU time over wall time. Never asserts time.
//   node tests/bench/viewer_bench.mjs --server 127.0.0.1:50051 --session s-... [--particles]
//        [--seconds 10] [--mpmctl build/client/cli/mpmctl]
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const opt = (name, fallback) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : fallback; };
const server = opt('--server', '127.0.0.1:50051'), session = opt('--session');
const seconds = Number(opt('--seconds', '10')), particles = args.includes('--particles');
const mpmctl = opt('--mpmctl', path.join(root, 'build/client/cli/mpmctl'));
if (!session) { console.error('viewer_bench: --session ID is required'); process.exit(1); }
const puppeteer = createRequire(path.join(root, 'client/viewer/package.json'))('puppeteer-core');
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const port = await new Promise((resolve) => {
  const s = net.createServer();
  s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
});
const gateway = spawn(mpmctl, ['--server', server, 'view', '--listen', `127.0.0.1:${port}`], { stdio: 'ignore' });
const cpu = () => { const f = fs.readFileSync(`/proc/${gateway.pid}/stat`, 'utf8').split(') ')[1].split(' ');
                    return (Number(f[11]) + Number(f[12])) / 100; };  // utime + stime, s
await sleep(500);
const browser = await puppeteer.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
         '--window-size=1280,800'] });
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  await page.goto(`http://127.0.0.1:${port}/?session=${session}`);
  const state = () => page.evaluate(() => ({ n: window.viewerState.framesRendered, frame: window.viewerState.frame,
                                             bytes: window.viewerState.frameBytes, session: window.viewerState.session }));
  for (let i = 0; i < 200 && !(await state()).session; ++i) await sleep(100);
  if (particles) await page.click('#tg-particles');
  await sleep(2000);
  const held = await page.evaluate(() => [window.viewerState.session.oldest_frame, window.viewerState.session.newest_frame]);
  const seek = (k) => page.evaluate((f) => {
    const s = document.getElementById('slider');
    s.value = String(f);
    s.dispatchEvent(new Event('input', { bubbles: true }));
    s.dispatchEvent(new Event('change', { bubbles: true }));
  }, k);
  const s0 = await state(), c0 = cpu(), t0 = Date.now();
  let k = held[0], shown = 0;
  while (Date.now() - t0 < seconds * 1000) {
    k = k >= held[1] ? held[0] : k + 1;
    await seek(k);
    for (let i = 0; i < 600 && (await state()).frame !== k; ++i) await sleep(20);
    shown++;
  }
  const s1 = await state(), c1 = cpu(), wall = (Date.now() - t0) / 1000;
  const stats = await (await fetch(`http://127.0.0.1:${port}/stats`)).text();
  console.log(`viewer_bench session ${session} ${particles ? 'particles' : 'surfaces'}: ` +
              `${(shown / wall).toFixed(2)} frames/s shown (${s1.n - s0.n} rendered) over ${wall.toFixed(1)} s, frames ${held[0]}..${held[1]}, ` +
              `${s1.bytes} bytes a frame, gateway CPU ${(100 * (c1 - c0) / wall).toFixed(1)}% of one core; /stats ${stats}`);
} finally {
  await browser.close();
  gateway.kill('SIGTERM');
}

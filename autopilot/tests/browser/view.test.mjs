// Browser test of `autopilot view` against the daemon on loopback (Debian chromium via
// playwright-core, no browser download). Usage: node view.test.mjs [path/to/autopilot]
// Env: CHROMIUM (default /usr/bin/chromium), OUT (screenshot dir, default ./out),
// REQUIRE_DOCK_COMPLETE=1 to fail unless the status log shows "Dock: complete".
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const bin = process.argv[2] || '../../../target/debug/autopilot';
const out = process.env.OUT || 'out';
mkdirSync(out, { recursive: true });
const mavPort = 14560 + Math.floor(Math.random() * 400);
const httpPort = 18080 + Math.floor(Math.random() * 400);
const procs = [];
function start(args) {
  const p = spawn(bin, args, { stdio: ['ignore', 'inherit', 'inherit'] });
  procs.push(p);
  return p;
}
function stopAll() { for (const p of procs) { try { p.kill('SIGINT'); } catch (_) {} } }
function fail(msg) { console.error('FAIL: ' + msg); process.exitCode = 1; throw new Error(msg); }
const t0 = Date.now();
const state = mkdtempSync(join(tmpdir(), 'view-test-'));
start(['run', '--gcs', `udpout:127.0.0.1:${mavPort}`, '--map', 'harbour', '--state-dir', state]);
start(['view', '--gcs', `udpin:127.0.0.1:${mavPort}`, '--listen', `127.0.0.1:${httpPort}`, '--map', 'harbour']);

let browser;
try {
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu'] });
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
  const url = `http://127.0.0.1:${httpPort}/`;
  for (let i = 0; ; i++) {
    try { await page.goto(url); break; } catch (e) { if (i > 50) throw e; await page.waitForTimeout(200); }
  }
  // 1. The map renders: wait for a full mirror, then check canvas pixels (not only the DOM).
  await page.waitForFunction(() => window.mapView.map && window.mapView.mapUpdates > 0 && window.mapView.frames > 0,
    null, { timeout: 20000 });
  await page.waitForTimeout(1500); // remaining tiles of the full sync
  const px = await page.evaluate(() => {
    const c = document.querySelector('[data-testid=map-canvas]');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const n = { white: 0, free: 0, lidar: 0, hull: 0 };
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
      if (r === 255 && g === 255 && b === 255) n.white++;
      else if (r === 180 && g === 200 && b === 220) n.free++;
      else if (r === 80 && g === 80 && b === 80) n.lidar++;
      else if (r === 242 && g === 182 && b === 0) n.hull++;
    }
    return n;
  });
  console.log('canvas pixels', JSON.stringify(px));
  if (px.free < 10000 || px.lidar < 1000) fail('map not rendered: ' + JSON.stringify(px));
  if (px.hull < 20) fail('vessel hull not drawn');
  await page.screenshot({ path: `${out}/1-map.png` });

  const canvas = page.getByTestId('map-canvas');
  const tel = () => page.evaluate(() => window.mapView.telemetry);
  const berths = (await tel()).berths;
  if (!berths.length) fail('no berth markers');
  // 2. Click inside an obstacle (the north pier root, 23.5 m N 9.0 m E on the harbour map:
  //    occupied in the mirror, checked below) and expect the daemon's reason in words.
  const obstacle = await page.evaluate(() => {
    const m = window.mapView.map;
    for (const [x, y] of [[23.5, 9.0], [25.0, 5.0], [0.5, 0.5]]) {
      const row = Math.floor(m.rows - (x - m.ox) / m.res), col = Math.floor((y - m.oy) / m.res);
      if (row >= 0 && row < m.rows && col >= 0 && col < m.cols) return [x, y];
    }
    return null;
  });
  const cellAt = (x, y) => page.evaluate(([x, y]) => {
    const c = window.mapView.worldToClient(x, y);
    const cv = document.querySelector('[data-testid=map-canvas]');
    const r = cv.getBoundingClientRect();
    const d = cv.getContext('2d').getImageData(Math.round(c.x - r.left), Math.round(c.y - r.top), 1, 1).data;
    return [d[0], d[1], d[2]];
  }, [x, y]);
  // Find an occupied pixel near the candidate by scanning a few points.
  let hit = null;
  for (const dx of [0, -0.5, 0.5, -1, 1]) for (const dy of [0, -0.5, 0.5, -1, 1]) {
    if (hit) break;
    const p = [obstacle[0] + dx, obstacle[1] + dy];
    const c = await cellAt(...p);
    if (c[0] === 80 && c[1] === 80 && c[2] === 80) hit = p;
  }
  if (!hit) fail('no lidar-occupied cell near the obstacle candidate');
  const clickWorld = async (x, y) => {
    const c = await page.evaluate(([x, y]) => window.mapView.worldToClient(x, y), [x, y]);
    await page.mouse.click(c.x, c.y);
    await page.getByTestId('dock-dialog').waitFor({ state: 'visible' });
  };
  await clickWorld(...hit);
  const q = await page.getByTestId('dock-dialog').innerText();
  if (!/Dock here\? \(/.test(q)) fail('dialog text: ' + q);
  await page.getByTestId('dock-heading').fill('90');
  await page.getByTestId('dock-confirm').click();
  await page.waitForFunction(() => /refused|accepted/.test(document.querySelector('[data-testid=dock-result]').textContent),
    null, { timeout: 10000 });
  const rej = await page.getByTestId('dock-result').innerText();
  console.log('obstacle click:', rej);
  await page.screenshot({ path: `${out}/2-obstacle-rejected.png` });
  const obstacleOk = /refused/.test(rej) && !/no reason given/.test(rej);
  const logText = await page.getByTestId('status-log').innerText();
  if (!obstacleOk) console.error('NOT MET: inside-obstacle dock was not refused with a reason: ' + rej);
  else if (!logText.includes(rej.split(': ').slice(1).join(': '))) fail('reason missing from the status log');
  await page.getByTestId('dock-cancel').click();

  // 3. A free berth with a heading: accepted.
  const b = berths[0];
  await clickWorld(b[0][0], b[0][1]);
  await page.getByTestId('dock-heading').fill(String(b[0][2]));
  await page.getByTestId('dock-confirm').click();
  await page.waitForFunction(() => /refused|accepted/.test(document.querySelector('[data-testid=dock-result]').textContent),
    null, { timeout: 10000 });
  const acc = await page.getByTestId('dock-result').innerText();
  console.log(`berth ${b[1]} click:`, acc);
  await page.screenshot({ path: `${out}/3-berth-accepted.png` });
  if (!/accepted/.test(acc)) fail('berth dock not accepted: ' + acc);

  // 4. Hostile input straight over the WebSocket: none may become a command.
  const before = await tel();
  await page.evaluate(async (port) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`);
    await new Promise((r) => { ws.onopen = r; });
    for (const m of ['{"type":"dock","x":1e999,"y":0,"heading_deg":0}', '{"type":"dock","x":"1","y":0,"heading_deg":0}',
      '{"type":"dock","x":10,"y":10,"heading_deg":400}', '{"type":"arm"}', '[1,2]', 'x'.repeat(3000),
      '{"type":"goto","x":10,"y":10,"extra":1}', '{"type":"dock","x":1000,"y":10,"heading_deg":0}']) ws.send(m);
    ws.send(new Uint8Array([1, 2, 3]));
    await new Promise((r) => setTimeout(r, 600));
    ws.close();
  }, httpPort);
  await page.waitForTimeout(400);
  const after = await tel();
  console.log('requests accepted', before.requests_accepted, '->', after.requests_accepted,
    'dropped', before.requests_dropped, '->', after.requests_dropped);
  if (after.requests_accepted !== before.requests_accepted) fail('hostile input became a command');
  if (after.requests_dropped - before.requests_dropped < 9) fail('hostile input not counted');

  // 5. "Dock: complete" needs the autopilot core loop in the daemon.
  let complete = false;
  try {
    await page.waitForFunction(() => /Dock: complete/.test(document.querySelector('[data-testid=status-log]').textContent),
      null, { timeout: Number(process.env.DOCK_TIMEOUT_MS || 5000) });
    complete = true;
  } catch (_) {}
  await page.screenshot({ path: `${out}/4-final.png` });
  console.log('Dock: complete seen:', complete);
  if (!complete && process.env.REQUIRE_DOCK_COMPLETE === '1') fail('"Dock: complete" never appeared');
  if (!obstacleOk && process.env.REQUIRE_OBSTACLE_REJECT !== '0') fail('inside-obstacle dock not refused with a reason');
  console.log(`PASS browser test in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
} catch (e) {
  if (!process.exitCode) { console.error(e); process.exitCode = 1; }
} finally {
  if (browser) await browser.close();
  stopAll();
}

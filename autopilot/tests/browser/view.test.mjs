// Browser test of `autopilot view` against SITL (`sim sitl`: simulator, daemon and view as
// separate processes over the real links) on loopback, with Debian chromium via playwright-core
// (no browser download). Usage: node view.test.mjs [path/to/target/debug]
// Env: CHROMIUM (default /usr/bin/chromium), OUT (screenshot dir, default ./out),
// DOCK_TIMEOUT_MS (default 150000) for "Dock: complete" in the status log.
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { createSocket } from 'node:dgram';
import { mkdirSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const binDir = process.argv[2] || '../../../target/debug';
const out = process.env.OUT || 'out';
mkdirSync(out, { recursive: true });
const mavPort = 14560 + Math.floor(Math.random() * 400);
const httpPort = 18080 + Math.floor(Math.random() * 400);
const procs = [];
function start(exe, args) {
  const p = spawn(join(binDir, exe), args, { stdio: ['ignore', 'inherit', 'inherit'] });
  procs.push(p);
  return p;
}
function stopAll() { for (const p of procs) { try { p.kill('SIGINT'); } catch (_) {} } }
function fail(msg) { console.error('FAIL: ' + msg); process.exitCode = 1; throw new Error(msg); }
const t0 = Date.now();
const state = mkdtempSync(join(tmpdir(), 'view-test-'));
// The harbour from its default start (8 m N, 10 m E, heading north): the lidar sees the south
// breakwater (x ≈ 4.6 m) and open water around; the test docks 3 m east of the start.
start('sim', ['sitl', '--map', 'harbour', '--gcs', `udpout:127.0.0.1:${mavPort}`,
  '--view-listen', `127.0.0.1:${httpPort}`, '--state-dir', state]);

// A minimal ground station on the daemon's udpout port: arms the boat as an operator would in
// QGroundControl (COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM, MAVLink 2, CRC_EXTRA 152).
const gcs = createSocket('udp4');
let daemonAddr = null;
let armAck = null;
gcs.on('message', (m, rinfo) => {
  daemonAddr = rinfo;
  // COMMAND_ACK (id 77): command u16 at payload 0, result u8 at 2.
  if (m[0] === 0xfd && (m[7] | (m[8] << 8) | (m[9] << 16)) === 77 && (m[10] | (m[11] << 8)) === 400) armAck = m[12];
});
await new Promise((r) => gcs.bind(mavPort, '127.0.0.1', r));
function crcX25(bytes) {
  let crc = 0xffff;
  for (const b of bytes) {
    let t = (b ^ (crc & 0xff)) & 0xff;
    t = (t ^ (t << 4)) & 0xff;
    crc = ((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4)) & 0xffff;
  }
  return crc;
}
let seq = 0;
function commandLong(command, params) {
  const payload = Buffer.alloc(33);
  params.forEach((v, i) => payload.writeFloatLE(v, i * 4));
  payload.writeUInt16LE(command, 28);
  payload[30] = 1; payload[31] = 1; payload[32] = 0;
  const head = Buffer.from([0xfd, payload.length, 0, 0, seq++ & 0xff, 255, 190, 76, 0, 0]);
  const body = Buffer.concat([head.subarray(1), payload]);
  const crc = crcX25([...body, 152]);
  return Buffer.concat([head, payload, Buffer.from([crc & 0xff, crc >> 8])]);
}
async function arm() {
  for (let i = 0; i < 100; i++) {
    if (daemonAddr) {
      armAck = null;
      gcs.send(commandLong(400, [1, 0, 0, 0, 0, 0, 0]), daemonAddr.port, daemonAddr.address);
      await new Promise((r) => setTimeout(r, 300));
      if (armAck === 0) return;
    } else await new Promise((r) => setTimeout(r, 200));
  }
  fail('the daemon never accepted arming (last result ' + armAck + ')');
}

let browser;
try {
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'] });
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
  if (px.free < 10000 || px.lidar < 200) fail('map not rendered: ' + JSON.stringify(px));
  if (px.hull < 20) fail('vessel hull not drawn');
  await page.screenshot({ path: `${out}/1-map.png` });

  const canvas = page.getByTestId('map-canvas');
  const tel = () => page.evaluate(() => window.mapView.telemetry);
  const berths = (await tel()).berths;
  if (!berths.length) fail('no berth markers');
  // 2. Click inside an obstacle (the south breakwater in front of the start, 4.6 m N 10 m E:
  //    lidar-occupied in the mirror, checked below) and expect the daemon's reason in words.
  const obstacle = await page.evaluate(() => {
    const m = window.mapView.map;
    for (const [x, y] of [[4.6, 10.0], [4.6, 11.0], [4.6, 9.0]]) {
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
  for (const dx of [0, -0.1, 0.1, -0.2, 0.2, -0.3, 0.3]) for (const dy of [0, -0.5, 0.5, -1, 1]) {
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

  await arm();
  console.log('armed');
  // 3. A free berth with a heading, in water the lidar has mapped (3 m east of the start,
  //    heading 90°): accepted.
  const b = [[8.0, 13.0, 90], 'east of the start'];
  await clickWorld(b[0][0], b[0][1]);
  await page.getByTestId('dock-heading').fill(String(b[0][2]));
  await page.getByTestId('dock-confirm').click();
  await page.waitForFunction(() => /refused|accepted/.test(document.querySelector('[data-testid=dock-result]').textContent),
    null, { timeout: 10000 });
  const acc = await page.getByTestId('dock-result').innerText();
  console.log(`berth ${b[1]} click:`, acc);
  await page.screenshot({ path: `${out}/3-berth-accepted.png` });
  if (!/accepted/.test(acc)) fail('berth dock not accepted: ' + acc);
  // The planned path streams in (MAP_PATH) and is drawn (#06f).
  await page.waitForFunction(() => window.mapView.telemetry.path.length >= 2, null, { timeout: 10000 })
    .catch(() => fail('no planned path streamed'));
  await page.waitForTimeout(300);
  const pathPx = await page.evaluate(() => {
    const c = document.querySelector('[data-testid=map-canvas]');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] === 0 && d[i + 1] === 102 && d[i + 2] === 255) n++;
    return n;
  });
  console.log('path pixels', pathPx);
  if (pathPx < 20) fail('planned path not drawn');
  await page.screenshot({ path: `${out}/3b-path.png` });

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

  // 5. The boat docks: "Dock: complete" in the status log.
  let complete = false;
  try {
    await page.waitForFunction(() => /Dock: complete/.test(document.querySelector('[data-testid=status-log]').textContent),
      null, { timeout: Number(process.env.DOCK_TIMEOUT_MS || 150000) });
    complete = true;
  } catch (_) {}
  await page.screenshot({ path: `${out}/4-final.png` });
  console.log('Dock: complete seen:', complete);
  if (!complete) fail('"Dock: complete" never appeared: ' + await page.getByTestId('status-log').innerText());
  if (!obstacleOk && process.env.REQUIRE_OBSTACLE_REJECT !== '0') fail('inside-obstacle dock not refused with a reason');
  console.log(`PASS browser test in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
} catch (e) {
  if (!process.exitCode) { console.error(e); process.exitCode = 1; }
} finally {
  if (browser) await browser.close();
  gcs.close();
  stopAll();
}

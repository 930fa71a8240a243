// harness.mjs — what the browser tests (editor.test.mjs), the screenshots (screenshots.mjs)
// and the bench (bench.mjs) of the `modal serve` page share: starting the server on a scene,
// launching Debian's Chromium headless with software WebGL through playwright-core, opening
// the page, and reading screenshots (a small PNG decoder on node:zlib, no dependency).
//
// Where things come from (check.sh sets them up):
// - playwright-core: installed by check.sh with `npm ci` from this folder's package-lock.json
//   into `$TARGET/ci/browser/node_modules` (TARGET = $CARGO_TARGET_DIR or ./target, which the
//   repository ignores); MODAL_BROWSER_MODULES=DIR overrides the folder holding node_modules;
// - the binary: MODAL_BIN, else `$TARGET/debug/modal`;
// - the browser: CHROMIUM, else /usr/bin/chromium (Debian's `chromium` package).
// MODAL_EDITOR_WEB_DIR (read by the server) is passed through: with it the server reads the
// page from that folder instead of the binary, for work on the page without a rebuild.

import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import zlib from 'node:zlib';

/** The workspace root (three levels above this file). */
export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');
/** The cargo target folder. */
export const TARGET = path.resolve(ROOT, process.env.CARGO_TARGET_DIR ?? 'target');
/** The folder whose node_modules holds playwright-core. */
export const MODULES = path.resolve(process.env.MODAL_BROWSER_MODULES ?? path.join(TARGET, 'ci/browser'));
/** The `modal` binary. */
export const MODAL_BIN = process.env.MODAL_BIN ?? path.join(TARGET, 'debug/modal');
/** Debian's Chromium. */
export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

/** A scene of examples/scenes/. */
export const scenePath = (name) => path.join(ROOT, 'examples/scenes', name);

/** Loads playwright-core from MODULES. */
export function playwright() {
  const require = createRequire(path.join(MODULES, 'package.json'));
  try {
    return require('playwright-core');
  } catch (error) {
    throw new Error(`playwright-core not found under ${MODULES}/node_modules ` +
      `(run bash crates/editor/browser/check.sh, which installs it): ${error.message}`);
  }
}

// ---------------------------------------------------------------------------------------------
// The server
// ---------------------------------------------------------------------------------------------

/**
 * Starts `modal serve SCENE --port 0` and waits for its `modal serve: URL` line.
 * @returns {Promise<{url: string, child: import('node:child_process').ChildProcess,
 *   output: () => string, stop: () => Promise<void>}>}
 */
export function startServer(scene, { args = [], timeoutMs = 60_000 } = {}) {
  return new Promise((resolve, reject) => {
    const child = spawn(MODAL_BIN, ['serve', scene, '--port', '0', ...args], {
      cwd: ROOT,
      env: process.env,
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    // Never leave a server behind, even when the script dies.
    const killOnExit = () => child.kill('SIGKILL');
    process.once('exit', killOnExit);
    child.once('exit', () => process.removeListener('exit', killOnExit));
    let stdout = '';
    let stderr = '';
    let settled = false;
    const output = () => `stdout:\n${stdout}\nstderr:\n${stderr}`;
    const fail = (message) => {
      if (settled) return;
      settled = true;
      clearTimeout(timer);
      child.kill('SIGKILL');
      reject(new Error(`${message}\n${output()}`));
    };
    const timer = setTimeout(() => fail(`modal serve printed no URL within ${timeoutMs} ms`), timeoutMs);
    child.on('error', (error) => fail(`cannot start ${MODAL_BIN}: ${error.message}`));
    child.on('exit', (code, signal) => fail(`modal serve exited (${code ?? signal}) before listening`));
    child.stderr.on('data', (data) => (stderr += data));
    child.stdout.on('data', (data) => {
      stdout += data;
      const match = stdout.match(/modal serve: (http:\/\/\S+)/);
      if (match && !settled) {
        settled = true;
        clearTimeout(timer);
        resolve({ url: match[1], child, output, stop: () => stopProcess(child) });
      }
    });
  });
}

/** Ends a child process: SIGTERM, then SIGKILL after 3 s. */
export function stopProcess(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null || child.signalCode !== null) return resolve();
    const force = setTimeout(() => child.kill('SIGKILL'), 3000);
    child.once('exit', () => {
      clearTimeout(force);
      resolve();
    });
    child.kill('SIGTERM');
  });
}

/** GET `url` + `route` as JSON. */
export async function getJson(url, route) {
  const response = await fetch(new URL(route, url));
  if (!response.ok) throw new Error(`GET ${route}: ${response.status} ${await response.text()}`);
  return response.json();
}

/** Waits until /api/status says "ready" (throws on "failed" or after `timeoutMs`). */
export async function waitServerReady(url, timeoutMs = 300_000) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const status = await getJson(url, '/api/status');
    if (status.state === 'ready') return status;
    if (status.state === 'failed') throw new Error(`the preprocess failed: ${status.error}`);
    if (Date.now() > deadline) throw new Error(`not ready after ${timeoutMs} ms: ${JSON.stringify(status)}`);
    await new Promise((resolve) => setTimeout(resolve, 200));
  }
}

// ---------------------------------------------------------------------------------------------
// The browser
// ---------------------------------------------------------------------------------------------

/** The page's view background (sRGB bytes; the page tells it as window.modalEditor.background). */
export const BACKGROUND = [0xdf, 0xe4, 0xea];

/** Chromium's flags: headless, no sandbox (root in CI), software WebGL, no network chatter. */
export const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
];

/** Launches Chromium headless (a fresh temporary profile each time). */
export async function launchBrowser() {
  const { chromium } = playwright();
  return chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true });
}

/**
 * Opens the editor at `url` in a new page of `width`×`height` and collects what goes wrong:
 * `problems` gets the page's uncaught errors and console errors, `updates` every
 * `POST /api/update` request the page sends.
 */
export async function openEditor(browser, url, { width = 1280, height = 800 } = {}) {
  const context = await browser.newContext({ viewport: { width, height }, acceptDownloads: true });
  const page = await context.newPage();
  const problems = [];
  const updates = [];
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  page.on('console', (message) => {
    if (message.type() === 'error') problems.push(`console error: ${message.text()}`);
  });
  page.on('request', (request) => {
    if (request.method() === 'POST' && new URL(request.url()).pathname === '/api/update') {
      updates.push(request.postData());
    }
  });
  await page.goto(url);
  return { page, context, problems, updates };
}

/** Waits until `window.modalEditor.ready` (the mesh drawn at least once). */
export async function waitDrawn(page, timeoutMs = 20_000) {
  await page.waitForFunction(() => window.modalEditor && window.modalEditor.ready, null, {
    timeout: timeoutMs,
    polling: 50,
  });
}

/** Waits until the page uses and has drawn frames of serial ≥ `serial`. */
export async function waitSerialDrawn(page, serial, timeoutMs = 30_000) {
  await page.waitForFunction(
    (s) => window.modalEditor.serial >= s && window.modalEditor.drawnSerial >= s,
    serial,
    { timeout: timeoutMs, polling: 10 },
  );
}

/** Waits two animation frames (a draw reaches the screen before a screenshot). */
export async function settle(page) {
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

/** A screenshot of the view's canvas only, decoded. */
export async function canvasShot(page) {
  return decodePng(await page.locator('#view canvas').screenshot());
}

// ---------------------------------------------------------------------------------------------
// PNG decoding (8-bit greyscale, grey+alpha, RGB or RGBA, not interlaced: what Chromium writes)
// ---------------------------------------------------------------------------------------------

/**
 * Decodes a PNG into `{width, height, data}` with `data` RGBA bytes (4 per pixel).
 */
export function decodePng(buffer) {
  const signature = [137, 80, 78, 71, 13, 10, 26, 10];
  if (!signature.every((b, i) => buffer[i] === b)) throw new Error('not a PNG');
  let width = 0;
  let height = 0;
  let colorType = 0;
  const idat = [];
  for (let offset = 8; offset < buffer.length;) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString('latin1', offset + 4, offset + 8);
    const data = buffer.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      const depth = data[8];
      colorType = data[9];
      if (depth !== 8 || data[12] !== 0 || ![0, 2, 4, 6].includes(colorType)) {
        throw new Error(`unsupported PNG: depth ${depth}, colour type ${colorType}, interlace ${data[12]}`);
      }
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    offset += 12 + length;
  }
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[colorType];
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = y * stride;
    for (let x = 0; x < stride; x++) {
      const left = x >= channels ? pixels[row + x - channels] : 0;
      const up = y > 0 ? pixels[row - stride + x] : 0;
      const upLeft = y > 0 && x >= channels ? pixels[row - stride + x - channels] : 0;
      let predicted;
      switch (filter) {
        case 0: predicted = 0; break;
        case 1: predicted = left; break;
        case 2: predicted = up; break;
        case 3: predicted = (left + up) >> 1; break;
        case 4: predicted = paeth(left, up, upLeft); break;
        default: throw new Error(`bad PNG filter ${filter} on row ${y}`);
      }
      pixels[row + x] = (line[x] + predicted) & 0xff;
    }
  }
  const rgba = Buffer.alloc(width * height * 4);
  for (let i = 0; i < width * height; i++) {
    const p = i * channels;
    const grey = channels <= 2;
    rgba[4 * i] = pixels[p];
    rgba[4 * i + 1] = grey ? pixels[p] : pixels[p + 1];
    rgba[4 * i + 2] = grey ? pixels[p] : pixels[p + 2];
    rgba[4 * i + 3] = channels === 4 ? pixels[p + 3] : channels === 2 ? pixels[p + 1] : 255;
  }
  return { width, height, data: rgba };
}

/** The Paeth predictor of the PNG specification. */
function paeth(a, b, c) {
  const p = a + b - c;
  const pa = Math.abs(p - a);
  const pb = Math.abs(p - b);
  const pc = Math.abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

/** The mask (Uint8Array, 1 = differs) of the pixels further than `tolerance` from `rgb`. */
export function maskNotColour(image, rgb, tolerance = 8) {
  const count = image.width * image.height;
  const mask = new Uint8Array(count);
  for (let i = 0; i < count; i++) {
    const d = Math.max(
      Math.abs(image.data[4 * i] - rgb[0]),
      Math.abs(image.data[4 * i + 1] - rgb[1]),
      Math.abs(image.data[4 * i + 2] - rgb[2]),
    );
    mask[i] = d > tolerance ? 1 : 0;
  }
  return mask;
}

/** The fraction of ones in a mask. */
export const fractionSet = (mask) => mask.reduce((sum, v) => sum + v, 0) / mask.length;

/** The fraction of pixels where two masks of the same size differ. */
export function fractionDiffering(a, b) {
  if (a.length !== b.length) throw new Error('masks of different sizes');
  let differ = 0;
  for (let i = 0; i < a.length; i++) differ += a[i] !== b[i] ? 1 : 0;
  return differ / a.length;
}

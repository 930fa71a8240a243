// editor.test.mjs — the `modal serve` page in a real browser: Debian's Chromium, headless, with
// software WebGL (SwiftShader), driven by playwright-core (harness.mjs). Run by check.sh:
//   node --test crates/editor/browser/editor.test.mjs
//
// Each scene gets its own server (`modal serve SCENE --port 0`) and page; the tests of a scene
// run in order on the same page, since edits change the server's state:
// - the preprocess progress: a page opened as the server starts shows the stage and count;
// - block_jump.json (a shell in a full space, three pieces): drawing, silhouettes at two
//   times, the stiffness slider (exactly one update), a dragged keyframe round-tripping into
//   the downloaded scene JSON, bad values, a velocity edit, the downloads, a vanished server;
// - walker_blend.json (reduced spaces blended, morph targets): drawing, silhouettes,
//   non-editable velocity fields, one damping edit;
// - rod_swing.json (segments, positions): drawing, silhouettes, one stiffness edit;
// - luxo_jump_light.json (a soft keyframe): its weight slider.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import { after, before, describe, test } from 'node:test';

import * as h from './harness.mjs';

/** Fractions the issue asks for: the mesh covers ≥ 2 % of the canvas; two times differ ≥ 0.5 %. */
const MIN_COVERAGE = 0.02;
const MIN_SILHOUETTE_CHANGE = 0.005;

let browser;
before(async () => {
  browser = await h.launchBrowser();
});
after(async () => {
  await browser?.close();
});

/**
 * Starts a server on `scene`, waits for its preprocess, and opens the page; returns
 * `{server, tab, page, info}` (`info` = GET /api/scene). `after` closes both.
 */
function editorOn(scene) {
  const it = {};
  before(async () => {
    it.server = await h.startServer(h.scenePath(scene));
    await h.waitServerReady(it.server.url);
    it.info = await h.getJson(it.server.url, '/api/scene');
  });
  after(async () => {
    await it.tab?.context.close();
    await it.server?.stop();
  });
  return it;
}

/** The editor's hooks (`window.modalEditor`) as plain data. */
const hooks = (page) => page.evaluate(() => JSON.parse(JSON.stringify(window.modalEditor)));

/** The page's uncaught errors and console errors, less the browser's notes on 4xx answers. */
const realProblems = (tab) => tab.problems.filter((p) => !p.includes('Failed to load resource'));

/** Opens the page and checks that it draws the mesh, alone, within 20 s; returns the coverage. */
async function checkDrawnAlone(it, minCoverage = MIN_COVERAGE) {
  const started = Date.now();
  it.tab = await h.openEditor(browser, it.server.url);
  it.page = it.tab.page;
  await h.waitDrawn(it.page, 20_000);
  const seconds = (Date.now() - started) / 1000;
  assert.ok(seconds < 20, `drawn after ${seconds} s`);
  await h.settle(it.page);
  const shot = await h.canvasShot(it.page);
  const { background } = await hooks(it.page);
  // The framing leaves the corners empty: they are the background the masks compare with
  // (12 px in: the view's rounded corners show the page behind it).
  const at = (12 * shot.width + 12) * 4;
  const corner = [...shot.data.subarray(at, at + 3)];
  assert.ok(corner.every((c, i) => Math.abs(c - background[i]) <= 8),
    `corner pixel ${corner} is not the background ${background}`);
  const coverage = h.fractionSet(h.maskNotColour(shot, background));
  assert.ok(coverage >= minCoverage,
    `only ${(coverage * 100).toFixed(2)} % of the canvas is not background`);
  assert.deepEqual(realProblems(it.tab), []);
  console.log(`# drawn after ${seconds.toFixed(1)} s; ${(coverage * 100).toFixed(1)} % of the canvas not background`);
  return coverage;
}

/** Pauses at times `a` and `b` and checks that the silhouettes differ enough. */
async function checkSilhouettesDiffer(page, a, b) {
  const masks = [];
  const { background } = await hooks(page);
  for (const t of [a, b]) {
    await page.evaluate((time) => window.modalEditor.setTime(time), t);
    await h.settle(page);
    const state = await hooks(page);
    assert.equal(state.playing, false);
    assert.ok(Math.abs(state.time - t) < 1e-9, `time ${state.time}, wanted ${t}`);
    masks.push(h.maskNotColour(await h.canvasShot(page), background));
  }
  const change = h.fractionDiffering(masks[0], masks[1]);
  console.log(`# silhouettes at ${a} s and ${b} s: ${(change * 100).toFixed(2)} % of the pixels differ`);
  assert.ok(change >= MIN_SILHOUETTE_CHANGE,
    `the silhouettes at ${a} s and ${b} s differ in ${(change * 100).toFixed(2)} % of the pixels`);
}

/**
 * Does `edit` (a function of the page acting as a user), then checks that exactly one
 * `POST /api/update` went out (seen by the browser and counted by the server), with body
 * `expectedBody`, and that new frames (serial + 1, other values) are drawn.
 */
async function checkOneUpdate(it, edit, expectedBody) {
  const { page, tab, server } = it;
  const before = await hooks(page);
  const statusBefore = await h.getJson(server.url, '/api/status');
  const requestsBefore = tab.updates.length;
  await edit();
  await h.waitSerialDrawn(page, before.serial + 1);
  await page.waitForTimeout(600); // a second request would have gone out by now
  const afterEdit = await hooks(page);
  const statusAfter = await h.getJson(server.url, '/api/status');
  const sent = tab.updates.slice(requestsBefore);
  assert.equal(sent.length, 1, `requests sent: ${JSON.stringify(sent)}`);
  if (expectedBody) assert.deepEqual(JSON.parse(sent[0]), expectedBody);
  assert.equal(statusAfter.updates, statusBefore.updates + 1, 'the server counted one update');
  assert.equal(afterEdit.serial, before.serial + 1);
  assert.equal(afterEdit.drawnSerial, afterEdit.serial);
  assert.notEqual(afterEdit.framesChecksum, before.framesChecksum, 'the frames did not change');
  assert.equal(afterEdit.latencies.length, before.latencies.length + 1);
  assert.ok(afterEdit.lastLatencyMs > 0 && afterEdit.lastLatencyMs < 30_000,
    `latency ${afterEdit.lastLatencyMs}`);
  assert.equal(afterEdit.error, null);
  assert.equal(await page.locator('#error').isVisible(), false);
  return afterEdit;
}

/** Sets a range input's value and fires `input` then `change`, as a user's move does. */
async function moveSlider(page, selector, value) {
  await page.locator(selector).evaluate((slider, v) => {
    slider.value = String(v);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
    slider.dispatchEvent(new Event('change', { bubbles: true }));
  }, value);
}

/** Types `text` into a text box and presses Enter, as a user does. */
async function typeValue(page, selector, text) {
  const box = page.locator(selector);
  await box.fill(text);
  await box.press('Enter');
}

/**
 * Does `edit`, which the server must reject with 422: checks that #error shows the server's
 * own text and says the previous animation was kept, and that the frames did not change.
 */
async function checkRejected(it, edit) {
  const { page } = it;
  const before = await hooks(page);
  const answer = page.waitForResponse((r) => new URL(r.url()).pathname === '/api/update');
  await edit();
  const response = await answer;
  assert.equal(response.status(), 422);
  const serverText = (await response.json()).error;
  assert.ok(typeof serverText === 'string' && serverText.length > 0);
  await page.locator('#error').waitFor({ state: 'visible', timeout: 10_000 });
  const shown = await page.locator('#error').textContent();
  // The server's text, verbatim (less a closing full stop: the page's sentence goes on).
  assert.ok(shown.includes(serverText.replace(/\.$/, '')), `#error says ${JSON.stringify(shown)}, the server ${JSON.stringify(serverText)}`);
  assert.match(shown, /kept the previous animation/);
  const color = await page.locator('#error').evaluate((e) => getComputedStyle(e).color);
  const [r, g, b] = color.match(/\d+/g).map(Number);
  assert.ok(r > 120 && g < 80 && b < 80, `#error is not red: ${color}`);
  await page.waitForTimeout(300);
  const afterEdit = await hooks(page);
  assert.equal(afterEdit.serial, before.serial, 'the serial changed');
  assert.equal(afterEdit.framesChecksum, before.framesChecksum, 'the frames changed');
  assert.equal(afterEdit.error, shown);
  return { serverText, shown };
}

/** The time of keyframe `info` ({piece, index}) in a scene file. */
function timeInSceneFile(file, keyframe) {
  const list = Array.isArray(file.pieces) ? file.pieces[keyframe.piece].keyframes : file.keyframes;
  return list[keyframe.index].time;
}

// ---------------------------------------------------------------------------------------------

describe('the preprocess progress', () => {
  test('the page opened at once shows the stage and count, then draws', async (t) => {
    const server = await h.startServer(h.scenePath('block_jump.json'));
    const tab = await h.openEditor(browser, server.url);
    try {
      const seen = new Set();
      for (;;) {
        const [state, text, ready] = await tab.page.evaluate(() => [
          window.modalEditor.state,
          document.querySelector('#progress').textContent.trim(),
          window.modalEditor.ready,
        ]);
        if (state === 'preprocessing' && text.startsWith('Preprocessing')) seen.add(text);
        if (ready) break;
        await tab.page.waitForTimeout(100);
      }
      if (seen.size === 0) {
        t.skip('the preprocess was over before the page asked');
        return;
      }
      for (const text of seen) assert.match(text, /^Preprocessing: \S.* \d+\/\d+ — \d+\.\d s/);
      assert.equal(await tab.page.locator('#progress').isVisible(), false, 'hidden once drawn');
      assert.deepEqual(realProblems(tab), []);
    } finally {
      await tab.context.close();
      await server.stop();
    }
  });
});

describe('block_jump.json: a shell in a full space, three pieces', () => {
  const it = editorOn('block_jump.json');

  test('the page draws the mesh within 20 s, with no user action', async () => {
    await checkDrawnAlone(it);
    const state = await hooks(it.page);
    assert.equal(state.state, 'ready');
    assert.equal(state.serial, 0);
    assert.equal(state.playing, true, 'it plays on its own');
    assert.equal(await it.page.locator('.marker').count(), it.info.keyframes.length);
  });

  test('it plays in a loop, and the play button pauses', async () => {
    const { page } = it;
    const first = await hooks(page);
    await page.waitForTimeout(1000);
    const later = await hooks(page);
    assert.ok(later.framesRendered > first.framesRendered + 3, 'no frames drawn while playing');
    assert.ok(later.fps > 0);
    await page.locator('#play').click();
    const paused = await hooks(page);
    assert.equal(paused.playing, false);
    await page.waitForTimeout(300);
    assert.equal((await hooks(page)).time, paused.time, 'the time moved while paused');
    await page.locator('#play').click();
    assert.equal((await hooks(page)).playing, true);
  });

  test('the silhouettes at two times differ', async () => {
    // The crouch (keyframe 1) and the flight (keyframe 3): far apart poses.
    await checkSilhouettesDiffer(it.page, it.info.keyframes[1].time, it.info.keyframes[3].time);
  });

  test('the time scrubber moves the time', async () => {
    await moveSlider(it.page, '#time', 0.9);
    const state = await hooks(it.page);
    assert.equal(state.playing, false);
    assert.ok(Math.abs(state.time - 0.9) < 1e-6);
    assert.match(await it.page.locator('#time-value').textContent(), /0\.900/);
  });

  test('the stiffness slider sends exactly one update and changes the frames', async () => {
    await checkOneUpdate(it, () => moveSlider(it.page, '#stiffness', 0.3), { stiffness_scale: 2 });
    assert.equal(await it.page.locator('#stiffness-value').inputValue(), '2');
  });

  test('a dragged keyframe marker round-trips into the downloaded scene JSON', async () => {
    const { page, server } = it;
    const id = 1; // 0.4 s, between 0 and 0.7
    const marker = page.locator(`.marker[data-id="${id}"]`);
    const original = Number(await marker.getAttribute('data-time'));
    const box = await marker.boundingBox();
    const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
    await checkOneUpdate(it, async () => {
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x + 25, y, { steps: 5 });
      await page.mouse.move(x + 45, y + 3, { steps: 5 });
      await page.mouse.up();
    });
    const shown = Number(await marker.getAttribute('data-time'));
    assert.notEqual(shown, original, 'the marker did not move');
    assert.ok(shown > original && shown < it.info.keyframes[id + 1].time);
    const label = await page.locator(`.keyframe[data-id="${id}"] .kf-time`).textContent();
    assert.equal(label, `${shown.toFixed(3)} s`);
    const file = await h.getJson(server.url, '/api/scene.json');
    const saved = timeInSceneFile(file, it.info.keyframes[id]);
    assert.equal(typeof saved, 'number');
    assert.ok(Math.abs(saved - shown) <= 1e-9, `the file says ${saved}, the page ${shown}`);
    const scene = await h.getJson(server.url, '/api/scene');
    assert.ok(Math.abs(scene.keyframes[id].time - shown) <= 1e-9);
  });

  test('a marker cannot be dragged past its neighbour', async () => {
    const { page } = it;
    const id = 2; // 0.7 s, its neighbour 3 at 1.1 s
    const marker = page.locator(`.marker[data-id="${id}"]`);
    const next = Number(await page.locator(`.marker[data-id="${id + 1}"]`).getAttribute('data-time'));
    const box = await marker.boundingBox();
    const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
    await checkOneUpdate(it, async () => {
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x + 600, y, { steps: 10 });
      await page.mouse.up();
    });
    const shown = Number(await marker.getAttribute('data-time'));
    assert.ok(shown < next && shown > next - 0.05, `dragged to ${shown}, the neighbour at ${next}`);
  });

  test('a bad value shows the server\'s message; the next good edit clears it', async () => {
    const { page } = it;
    // A negative stiffness typed into the box next to the slider.
    const negative = await checkRejected(it, () => typeValue(page, '#stiffness-value', '-1'));
    assert.match(negative.serverText, /stiffness_scale/);
    assert.equal(await page.locator('#stiffness-value').inputValue(), '-1', 'the box keeps what was typed');
    // A velocity component that is not a number (JSON null: the server names the field; the
    // page adds which box).
    const text = await checkRejected(it, () => typeValue(page, 'input.velocity[data-id="2"][data-axis="1"]', 'abc'));
    assert.match(text.shown, /velocity y of keyframe 2: "abc" is not a finite number/);
    // A value out of range: 1e999 is Infinity.
    await checkRejected(it, () => typeValue(page, 'input.velocity[data-id="2"][data-axis="1"]', '1e999'));
    const status = await h.getJson(it.server.url, '/api/status');
    assert.ok(status.rejected >= 3, `rejected: ${status.rejected}`);
    // A good edit (damping α) clears the message.
    await checkOneUpdate(it, () => moveSlider(page, '#alpha', 0.5), { alpha: 0.5 });
  });

  test('a velocity typed in the boxes is sent; clear sends null', async () => {
    const { page } = it;
    await checkOneUpdate(it, () => typeValue(page, 'input.velocity[data-id="2"][data-axis="1"]', '4'),
      { keyframes: [{ id: 2, velocity: [0, 4, 0] }] });
    await checkOneUpdate(it, () => page.locator('button.clear-velocity[data-id="4"]').click(),
      { keyframes: [{ id: 4, velocity: null }] });
    const scene = await h.getJson(it.server.url, '/api/scene');
    assert.deepEqual(scene.keyframes[2].velocity.uniform, [0, 4, 0]);
    assert.equal(scene.keyframes[4].velocity, null);
  });

  test('edits made while one is in flight go out merged, newest values winning', async () => {
    const { page, tab } = it;
    const before = await hooks(page);
    const requestsBefore = tab.updates.length;
    // Ten input events at once: the first goes out, the other nine merge into one.
    await page.locator('#stiffness').evaluate((slider) => {
      for (let i = 1; i <= 10; i++) {
        slider.value = String(-0.5 + i * 0.05);
        slider.dispatchEvent(new Event('input', { bubbles: true }));
      }
    });
    await h.waitSerialDrawn(page, before.serial + 2);
    await page.waitForTimeout(600);
    const sent = tab.updates.slice(requestsBefore).map((b) => JSON.parse(b));
    assert.equal(sent.length, 2, JSON.stringify(sent));
    assert.deepEqual(sent[1], { stiffness_scale: Number((10 ** 0).toPrecision(3)) });
    assert.equal((await hooks(page)).serial, before.serial + 2);
  });

  test('the download buttons give the glTF and the scene JSON', async () => {
    const { page } = it;
    for (const [selector, check] of [
      ['#download-glb', (bytes) => assert.equal(bytes.subarray(0, 4).toString('latin1'), 'glTF')],
      ['#download-scene', (bytes) => {
        const file = JSON.parse(bytes.toString('utf8'));
        assert.equal(file.version, 1);
        assert.equal(file.stiffness_scale, 1); // the last edit set it back to 1
      }],
    ]) {
      const link = page.locator(selector);
      assert.notEqual(await link.getAttribute('download'), null, `${selector} has no download attribute`);
      const href = await link.getAttribute('href');
      const response = await page.request.get(new URL(href, it.server.url).href);
      assert.equal(response.status(), 200, `${href}: ${response.status()}`);
      check(Buffer.from(await response.body()));
      // And as a user gets it: a click saves a file.
      const [download] = await Promise.all([page.waitForEvent('download'), link.click()]);
      check(fs.readFileSync(await download.path()));
    }
  });

  test('a server that went away shows "server not reachable"', async () => {
    await it.server.stop();
    await it.page.locator('#error').waitFor({ state: 'visible', timeout: 8000 });
    assert.match(await it.page.locator('#error').textContent(), /not reachable/i);
    assert.match((await hooks(it.page)).error, /not reachable/i);
  });
});

describe('walker_blend.json: reduced spaces blended, morph targets', () => {
  const it = editorOn('walker_blend.json');

  test('the page draws the mesh within 20 s, with no user action', async () => {
    assert.equal(it.info.representation, 'targets');
    await checkDrawnAlone(it);
    assert.equal(await it.page.locator('.marker').count(), it.info.keyframes.length);
  });

  test('the silhouettes at two times differ', async () => {
    const k = it.info.keyframes;
    await checkSilhouettesDiffer(it.page, k[1].time, k[Math.min(4, k.length - 1)].time);
  });

  test('morph targets on the GPU draw what the CPU forms', async () => {
    // Under SwiftShader the page forms x = base + Σ w_k T_k in JavaScript (morph "auto");
    // `?morph=gpu` uses three.js morph targets. Same time, same framing: same silhouette.
    assert.equal((await hooks(it.page)).morph, 'cpu');
    const gpu = await h.openEditor(browser, `${it.server.url}?morph=gpu`);
    try {
      await h.waitDrawn(gpu.page);
      assert.equal((await hooks(gpu.page)).morph, 'gpu');
      const t = it.info.keyframes[2].time + 0.13;
      const masks = [];
      for (const page of [it.page, gpu.page]) {
        await page.evaluate((time) => window.modalEditor.setTime(time), t);
        await h.settle(page);
        masks.push(h.maskNotColour(await h.canvasShot(page), h.BACKGROUND));
      }
      const change = h.fractionDiffering(masks[0], masks[1]);
      console.log(`# CPU and GPU morphs: ${(change * 100).toFixed(3)} % of the pixels differ`);
      assert.ok(change < 0.002, `CPU and GPU silhouettes differ in ${(change * 100).toFixed(3)} %`);
      assert.ok(h.fractionSet(masks[1]) >= MIN_COVERAGE);
      assert.deepEqual(realProblems(gpu), []);
    } finally {
      await gpu.context.close();
    }
  });

  test('velocities from files are shown, not editable', async () => {
    const fields = it.info.keyframes.filter((k) => k.velocity === 'field');
    assert.ok(fields.length > 0);
    for (const k of fields) {
      assert.equal(await it.page.locator(`input.velocity[data-id="${k.id}"]`).count(), 0);
      assert.match(await it.page.locator(`.keyframe[data-id="${k.id}"]`).textContent(), /field/);
    }
  });

  test('damping β sends one update and changes the weights', async () => {
    await checkOneUpdate(it, () => moveSlider(it.page, '#beta', 0.02), { beta: 0.02 });
  });
});

describe('rod_swing.json: segments, positions per frame', () => {
  const it = editorOn('rod_swing.json');

  test('the page draws the rod within 20 s, with no user action', async () => {
    assert.equal(it.info.drawing, 'segments');
    assert.equal(it.info.representation, 'positions');
    await checkDrawnAlone(it, 0.005);
  });

  test('the silhouettes at two times differ', async () => {
    await checkSilhouettesDiffer(it.page, it.info.start, it.info.end);
  });

  test('the stiffness slider sends one update and changes the positions', async () => {
    await checkOneUpdate(it, () => moveSlider(it.page, '#stiffness', -0.3), { stiffness_scale: 0.501 });
  });
});

describe('luxo_jump_light.json: a soft keyframe', () => {
  const it = editorOn('luxo_jump_light.json');

  test('the soft weight slider sends one update', async () => {
    await checkDrawnAlone(it, 0.005);
    const soft = it.info.keyframes.find((k) => k.kind === 'soft' || k.kind === 'partial');
    assert.ok(soft, 'the scene has a soft keyframe');
    const slider = `input.weight[data-id="${soft.id}"]`;
    assert.equal(await it.page.locator(slider).count(), 1);
    await checkOneUpdate(it, () => moveSlider(it.page, slider, 1),
      { keyframes: [{ id: soft.id, weight: 10 }] });
    assert.equal(await it.page.locator(`input.weight-value[data-id="${soft.id}"]`).inputValue(), '10');
    const scene = await h.getJson(it.server.url, '/api/scene');
    assert.equal(scene.keyframes[soft.id].weight, 10);
  });
});

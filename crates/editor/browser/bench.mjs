// bench.mjs — the editor's interaction latency and playback rate in headless Chromium with
// software WebGL, on a server already running (`cargo xtask bench editor` starts
// `modal serve` on the big scene and calls this):
//
//   node crates/editor/browser/bench.mjs URL
//
// Waits for the page to draw (up to 300 s: the server may still be preprocessing), measures
// the playback rate over 5 s of playback with no edits, then makes 20 edits of the stiffness
// slider (alternating two values; each waits for its frames to be drawn, then 200 ms) while the
// animation plays. The latency of an edit is the page's own (window.modalEditor.latencies): from
// the slider's input event to the first frame drawn with the new frames, the GPU finished.
// Prints one JSON line on stdout:
//   {"latency_ms": [20 numbers], "median_ms": x, "playback_fps": y, "vertices": N,
//    "targets": K, "request_median_ms": r, "answer_median_ms": a, "draw_median_ms": d,
//    "morph": "cpu" | "gpu" | "none", "renderer": "..."}
// The parts, medians over the 20 edits: `request_median_ms`, the POST /api/update requests
// alone (the browser's resource timing: the server's share); `answer_median_ms`, from the
// input event to the new frames in the page's hands; `draw_median_ms`, from there to the
// frame drawn and the GPU done. `morph`: where the page forms x = base + Σ w_k T_k.
// Needs what check.sh installs; see harness.mjs.

import * as h from './harness.mjs';

const EDITS = 20;
const PLAYBACK_SECONDS = 5;

const url = process.argv[2];
if (!url) {
  console.error('usage: node bench.mjs URL   (URL of a running modal serve)');
  process.exit(2);
}

const median = (values) => {
  const sorted = [...values].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return sorted.length % 2 ? sorted[mid] : (sorted[mid - 1] + sorted[mid]) / 2;
};
const round = (x) => Math.round(x * 100) / 100;

const browser = await h.launchBrowser();
try {
  const { page, problems } = await h.openEditor(browser, url, { width: 1280, height: 800 });
  await h.waitDrawn(page, 300_000);
  await page.evaluate(() => window.modalEditor.play());

  // Playback alone.
  await page.waitForTimeout(1000);
  const a = await page.evaluate(() => [performance.now(), window.modalEditor.framesRendered]);
  await page.waitForTimeout(PLAYBACK_SECONDS * 1000);
  const b = await page.evaluate(() => [performance.now(), window.modalEditor.framesRendered]);
  const playbackFps = ((b[1] - a[1]) * 1000) / (b[0] - a[0]);

  // Edits while playing: the stiffness slider between log10 s = 0.1 and -0.1.
  const before = await page.evaluate(() => window.modalEditor.latencies.length);
  for (let i = 0; i < EDITS; i++) {
    const serial = await page.evaluate(() => window.modalEditor.serial);
    await page.locator('#stiffness').evaluate((slider, value) => {
      slider.value = String(value);
      slider.dispatchEvent(new Event('input', { bubbles: true }));
    }, i % 2 === 0 ? 0.1 : -0.1);
    await h.waitSerialDrawn(page, serial + 1, 120_000);
    await page.waitForFunction((n) => window.modalEditor.latencies.length >= n, before + i + 1);
    await page.waitForTimeout(200);
  }
  const state = await page.evaluate(() => ({
    latencies: window.modalEditor.latencies,
    parts: window.modalEditor.latencyParts,
    morph: window.modalEditor.morph,
    renderer: window.modalEditor.renderer,
    error: window.modalEditor.error,
    requests: performance
      .getEntriesByType('resource')
      .filter((e) => new URL(e.name).pathname === '/api/update')
      .map((e) => e.duration),
  }));
  if (state.error) throw new Error(`the page shows an error: ${state.error}`);
  const realProblems = problems.filter((p) => !p.includes('Failed to load resource'));
  if (realProblems.length) throw new Error(`the page had errors: ${realProblems.join('; ')}`);
  const latencies = state.latencies.slice(before, before + EDITS).map(round);
  const parts = state.parts.slice(before, before + EDITS);
  const scene = await h.getJson(url, '/api/scene');
  console.log(JSON.stringify({
    latency_ms: latencies,
    median_ms: round(median(latencies)),
    playback_fps: round(playbackFps),
    vertices: scene.vertices,
    targets: scene.targets,
    request_median_ms: state.requests.length ? round(median(state.requests)) : null,
    answer_median_ms: round(median(parts.map((p) => p.answered))),
    draw_median_ms: round(median(parts.map((p) => p.finished - p.answered))),
    morph: state.morph,
    renderer: state.renderer,
  }));
} finally {
  await browser.close();
}

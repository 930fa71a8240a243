// screenshots.mjs — the pictures of the `modal serve` page kept in docs/editor/ (whole page,
// 1280×800, headless Chromium with software WebGL, like the tests):
// - editor_block_jump.png: the editor on examples/scenes/block_jump.json after load;
// - editor_error.png: the same page after a rejected edit (a negative stiffness typed in),
//   with the server's message shown;
// - editor_walker_blend.png: the editor on examples/scenes/walker_blend.json.
//
//   node crates/editor/browser/screenshots.mjs [OUT_DIR]     (default docs/editor)
//
// Needs what check.sh installs (playwright-core under $TARGET/ci/browser, Chromium, the binary;
// see harness.mjs for MODAL_BIN and MODAL_BROWSER_MODULES).

import fs from 'node:fs';
import path from 'node:path';

import * as h from './harness.mjs';

const out = path.resolve(process.argv[2] ?? path.join(h.ROOT, 'docs/editor'));
fs.mkdirSync(out, { recursive: true });

/** Opens the editor on `scene`, paused at time `t`, then runs `pose(page)` and saves `name`. */
async function shoot(browser, scene, t, name, pose = async () => {}) {
  const server = await h.startServer(h.scenePath(scene));
  try {
    await h.waitServerReady(server.url);
    const { page, context } = await h.openEditor(browser, server.url, { width: 1280, height: 800 });
    await h.waitDrawn(page);
    await page.evaluate((time) => window.modalEditor.setTime(time), t);
    await pose(page);
    await h.settle(page);
    const file = path.join(out, name);
    await page.screenshot({ path: file });
    console.log(`${file}: ${fs.statSync(file).size} bytes`);
    await context.close();
  } finally {
    await server.stop();
  }
}

const browser = await h.launchBrowser();
try {
  await shoot(browser, 'block_jump.json', 0.62, 'editor_block_jump.png');
  await shoot(browser, 'block_jump.json', 0.62, 'editor_error.png', async (page) => {
    const box = page.locator('#stiffness-value');
    await box.fill('-1');
    await box.press('Enter');
    await page.locator('#error').waitFor({ state: 'visible' });
    await box.blur();
  });
  await shoot(browser, 'walker_blend.json', 2.2, 'editor_walker_blend.png');
} finally {
  await browser.close();
}

// Browser test of a built replay page, in headless Chromium (WebGL by SwiftShader).
//
// usage: node test/browser_test.mjs PAGE.html REPLAY1.json [REPLAY2.json] [SCREENSHOT.png]
//
// Opens the page by its file:// URL and fails (exit 1, with the reason) on any console error or
// warning or page error, or unless: the viewer becomes ready; the replays embedded in the page
// are the given replay files (in order; a page may embed more than were given); for every
// embedded replay the scene has one arm mesh per link and the viewer the replay's frame count,
// and at the contact frame (the last frame when there is no contact) every box mesh sits at its
// recorded position within 1e-6 m; playback advances; the screenshot (at replay 1's contact
// frame, 1280x720) is not blank: each 3D view (less its text bands) and the whole page show at
// least 500 distinct colours. Prints "browser test passed: ..." and exits 0 otherwise.

import { readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromiumArgs, launchChromium, openViewer } from '../chromium.mjs';
import { decodePng, distinctColours } from './png.mjs';

const usage = 'usage: node test/browser_test.mjs PAGE.html REPLAY1.json [REPLAY2.json] [SCREENSHOT.png]';
const POSITION_TOLERANCE = 1e-6; // m
const MIN_COLOURS = 500;
const TEXT_BAND = 32; // px, at the top and bottom of a 3D view: its title and readout

function check(condition, message) {
  if (!condition) throw new Error(message);
}

function parseArguments(argv) {
  const page = argv[0];
  const replays = argv.slice(1).filter((a) => a.endsWith('.json'));
  const screenshots = argv.slice(1).filter((a) => a.endsWith('.png'));
  const known = replays.length + screenshots.length === argv.length - 1;
  if (!page?.endsWith('.html') || replays.length < 1 || replays.length > 2 || screenshots.length > 1 || !known) {
    throw new Error(`bad arguments\n${usage}`);
  }
  return { page, replays, screenshot: screenshots[0] ?? join(tmpdir(), 'hitflux-viewer-browser-test.png') };
}

// Checks the scene of embedded replay i against the replay; returns the largest box position error.
async function checkReplay(page, i, replay) {
  const name = `replay ${i + 1} ("${replay.title ?? ''}")`;
  const api = (method, ...args) => page.evaluate(([m, a]) => window.hitfluxViewer[m](...a), [method, args]);

  const links = await api('linkCount', i);
  check(links === replay.links.length, `${name}: the scene has ${links} arm link meshes, the replay ${replay.links.length} links`);
  const frames = await api('frameCount', i);
  check(frames === replay.frames.time.length, `${name}: the viewer counts ${frames} frames, the replay ${replay.frames.time.length}`);
  const contact = await api('contactFrame', i);
  const expectedContact = replay.contact ? replay.contact.frame : null;
  check(contact === expectedContact, `${name}: contactFrame is ${contact}, the replay says ${expectedContact}`);

  const k = expectedContact ?? frames - 1;
  await api('seekFrame', i, k);
  const current = await api('currentFrame', i);
  check(current === k, `${name}: after seekFrame(${i}, ${k}) the viewer shows frame ${current}`);
  let maxError = 0;
  for (let b = 0; b < replay.boxes.length; ++b) {
    const shown = await api('boxPosition', i, b);
    const recorded = replay.frames.boxes[k][b].slice(0, 3);
    const error = Math.max(...recorded.map((v, j) => Math.abs(v - shown[j])));
    check(error <= POSITION_TOLERANCE,
      `${name}: box ${b} at frame ${k} is shown at [${shown}], recorded at [${recorded}] (error ${error} m)`);
    maxError = Math.max(maxError, error);
  }
  return { frame: k, maxError };
}

async function run(options) {
  const files = options.replays.map((file) => ({ file, replay: JSON.parse(readFileSync(file, 'utf8')) }));
  const browser = await launchChromium();
  try {
    const { page, problems } = await openViewer(browser, options.page, { width: 1280, height: 720 });
    const failOnProblems = () => check(problems.length === 0, `the page reported:\n  ${problems.join('\n  ')}`);
    failOnProblems();

    const embedded = await page.evaluate(() => JSON.parse(document.getElementById('replays').textContent));
    const replayCount = await page.evaluate(() => window.hitfluxViewer.replayCount);
    check(replayCount === embedded.length, `replayCount is ${replayCount}, the page embeds ${embedded.length} replays`);
    check(files.length <= embedded.length, `${files.length} replay files given, the page embeds ${embedded.length}`);
    files.forEach(({ file, replay }, i) => check(JSON.stringify(replay) === JSON.stringify(embedded[i]),
      `${file} is not the replay embedded in the page as replay ${i + 1}`));

    const results = [];
    for (let i = 0; i < embedded.length; ++i) results.push(await checkReplay(page, i, embedded[i]));

    // Playback: from frame 0, playing must advance the shown frame.
    await page.evaluate(() => window.hitfluxViewer.seekFrame(0, 0));
    await page.click('#controls button');
    await page.waitForFunction(() => window.hitfluxViewer.currentFrame(0) > 0, null, { timeout: 10000 })
      .catch(() => { throw new Error('playback did not advance the frame within 10 s'); });
    await page.evaluate(() => window.hitfluxViewer.seekFrame(0, 0)); // also pauses

    // Screenshot at replay 1's contact frame; the views and the page must not be blank.
    await page.evaluate((k) => window.hitfluxViewer.seekFrame(0, k), results[0].frame);
    const png = await page.screenshot({ type: 'png' });
    writeFileSync(options.screenshot, png);
    const image = decodePng(png);
    const pageColours = distinctColours(image, { x: 0, y: 0, width: image.width, height: image.height });
    check(pageColours >= MIN_COLOURS, `the screenshot has only ${pageColours} distinct colours (blank page?)`);
    // Each 3D view without its top and bottom bands, where the title and readout text lie (text
    // alone gives hundreds of colours): what remains is WebGL's drawing only.
    const viewColours = [];
    for (const canvas of await page.locator('.view canvas').all()) {
      const box = await canvas.boundingBox();
      viewColours.push(distinctColours(image, { x: box.x, y: box.y + TEXT_BAND, width: box.width, height: box.height - 2 * TEXT_BAND }));
    }
    check(viewColours.length === embedded.length, `${viewColours.length} 3D views for ${embedded.length} replays`);
    viewColours.forEach((n, i) => check(n >= MIN_COLOURS,
      `3D view ${i + 1} shows only ${n} distinct colours (WebGL not drawing?)`));
    failOnProblems();

    const renderer = await page.evaluate(() => {
      const gl = document.createElement('canvas').getContext('webgl2');
      const info = gl?.getExtension('WEBGL_debug_renderer_info');
      return gl ? gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) : 'none';
    });
    const perReplay = embedded.map((r, i) =>
      `${r.links.length} links, ${r.frames.time.length} frames, boxes at frame ${results[i].frame} within ` +
      `${results[i].maxError.toExponential(1)} m`).join('; ');
    console.log(`browser test passed: ${embedded.length} replay(s) [${perReplay}]; playback advances; ` +
      `screenshot ${options.screenshot} ${image.width}x${image.height}, ${viewColours.join('/')} colours in the 3D view(s), ` +
      `${pageColours} on the page; no console errors or warnings; ${browser.version()}, WebGL: ${renderer}, ` +
      `flags: ${chromiumArgs.join(' ')}`);
  } finally {
    await browser.close();
  }
}

try {
  await run(parseArguments(process.argv.slice(2)));
} catch (error) {
  console.error(`browser test FAILED: ${error.message}`);
  process.exit(1);
}

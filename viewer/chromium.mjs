// Headless Chromium for the viewer's browser test and screenshots (playwright-core driving the
// system's Chromium; no browser is downloaded).

import { chromium } from 'playwright-core';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

/** The Chromium binary: $CHROMIUM, else Debian's. */
export const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';

/**
 * Flags that give WebGL 2 (ANGLE on SwiftShader, software) in headless Chromium as root on a
 * GPU-less VM. --no-sandbox: root. --use-angle=swiftshader rather than --use-gl=swiftshader: with
 * the latter, Chromium 156 logs "GPU stall due to ReadPixels" as a console warning for every
 * WebGL canvas it composites, even a bare gl.clear().
 */
export const chromiumArgs = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'];

export function launchChromium() {
  return chromium.launch({ executablePath: chromiumPath, args: chromiumArgs });
}

/**
 * Opens `htmlPath` by its file:// URL in a new page of the given viewport size, waits until the
 * viewer is ready and returns { page, problems }: problems collects every console error or
 * warning and every uncaught page error, from before the page loaded on.
 */
export async function openViewer(browser, htmlPath, viewport, timeoutMs = 30000) {
  const page = await browser.newPage({ viewport });
  const problems = [];
  page.on('console', (message) => {
    if (message.type() === 'error' || message.type() === 'warning') {
      problems.push(`console ${message.type()}: ${message.text()}`);
    }
  });
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  await page.goto(pathToFileURL(resolve(htmlPath)).href);
  // Ready, or failed: the page's loader shows the error in #error.
  const failedOrReady = () => window.hitfluxViewer?.ready === true || document.getElementById('error')?.textContent !== '';
  const settled = await page.waitForFunction(failedOrReady, null, { timeout: timeoutMs }).then(() => true, () => false);
  const ready = await page.evaluate(() => window.hitfluxViewer?.ready === true);
  if (!ready) {
    const shown = await page.locator('#error').textContent();
    throw new Error((settled ? `the viewer failed: ${shown}` : `the viewer did not become ready within ${timeoutMs} ms`) +
      (problems.length ? `\n  ${problems.map((p) => p.split('\n')[0]).join('\n  ')}` : ''));
  }
  return { page, problems };
}

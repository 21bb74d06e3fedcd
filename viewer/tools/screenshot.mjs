// Renders a playback page headless (Debian's Chromium) and saves a PNG screenshot:
//   node viewer/tools/screenshot.mjs out/demo/plan.html docs/images/plan.png [frame]
// The frame defaults to the middle of the plan. Used for the README's image.
import { chromium } from 'playwright-core';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [page_path, png_path, frame] = process.argv.slice(2);
if (!page_path || !png_path) {
  console.error('usage: node screenshot.mjs PAGE.html OUT.png [FRAME]');
  process.exit(2);
}
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const page = await browser.newPage({ viewport: { width: 1000, height: 900 } });
await page.goto(pathToFileURL(resolve(page_path)).href);
await page.waitForFunction(() => window.contactplanViewer !== undefined);
await page.evaluate((f) => {
  const viewer = window.contactplanViewer;
  viewer.setFrame(f === null ? Math.floor(viewer.frameCount / 2) : f);
}, frame === undefined ? null : Number(frame));
await page.screenshot({ path: png_path });
await browser.close();

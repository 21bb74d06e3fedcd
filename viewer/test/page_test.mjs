// Browser test of the playback page: generates a result with a short plan run, writes the page
// with `contactplan view`, opens it headless in Debian's Chromium from file:// and checks that the
// canvas is drawn, that the page has the plan's frame count, that the slider moves the object to
// the pose of the result, and that the page made no network request.
// Environment: CONTACTPLAN_CLI (the contactplan binary), CONTACTPLAN_SOURCE_DIR (the repository).
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { after, before, test } from 'node:test';
import { chromium } from 'playwright-core';

const cli = process.env.CONTACTPLAN_CLI;
const source = process.env.CONTACTPLAN_SOURCE_DIR;
const BACKGROUND = [0xf4, 0xf5, 0xf7];  // viewer/src/scene.js

function run(args, allowed) {
  const r = spawnSync(cli, args, { encoding: 'utf8' });
  assert.ok(allowed.includes(r.status), `contactplan ${args.join(' ')} exited ${r.status}:\n` +
            `${r.stdout}${r.stderr}`);
}

let dir, result, browser, page;
const requests = [];
const errors = [];

before(async () => {
  assert.ok(cli && source, 'CONTACTPLAN_CLI and CONTACTPLAN_SOURCE_DIR must be set');
  dir = mkdtempSync(join(tmpdir(), 'contactplan_page_test_'));
  // Trajopt on the pusher: a fraction of a second; exit 1 (MuJoCo misses the goal) still writes it.
  run(['plan', join(source, 'tasks/planar_pusher_box.yaml'), '--planner', 'trajopt',
       '--no-html', '--no-plots', '--out', dir], [0, 1]);
  run(['view', join(dir, 'result.json'), '-o', join(dir, 'plan.html')], [0]);
  result = JSON.parse(readFileSync(join(dir, 'result.json'), 'utf8'));

  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  page = await browser.newPage({ viewport: { width: 1000, height: 900 } });
  page.on('request', (r) => requests.push(r.url()));
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(pathToFileURL(join(dir, 'plan.html')).href);
  await page.waitForFunction(() => window.contactplanViewer !== undefined, null,
                             { timeout: 10000 });
});

after(async () => {
  await browser?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

// Fraction of the 3D canvas's pixels that differ from the background colour.
async function drawnFraction() {
  return page.evaluate((background) => {
    const canvas = document.querySelector('#view canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const context = copy.getContext('2d');
    context.drawImage(canvas, 0, 0);
    const pixels = context.getImageData(0, 0, copy.width, copy.height).data;
    let drawn = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      const d = Math.abs(pixels[i] - background[0]) + Math.abs(pixels[i + 1] - background[1]) +
                Math.abs(pixels[i + 2] - background[2]);
      if (d > 24) ++drawn;
    }
    return drawn / (pixels.length / 4);
  }, BACKGROUND);
}

async function moveSlider(index) {
  await page.evaluate((i) => {
    const slider = document.getElementById('slider');
    slider.value = String(i);
    slider.dispatchEvent(new Event('input'));
  }, index);
  return page.evaluate(() => window.contactplanViewer.objectWorldPosition());
}

test('the page loads without errors', () => {
  assert.deepEqual(errors, []);
});

test('the canvas is drawn', async () => {
  const fraction = await drawnFraction();
  assert.ok(fraction > 0.05, `only ${(100 * fraction).toFixed(2)}% of the canvas is drawn`);
});

test('the frame count is the plan\'s', async () => {
  const frameCount = await page.evaluate(() => window.contactplanViewer.frameCount);
  assert.equal(frameCount, result.frames.predicted.length);
  const sliderMax = await page.evaluate(() => Number(document.getElementById('slider').max));
  assert.equal(sliderMax, result.frames.predicted.length - 1);
});

test('the slider moves the object to the result\'s poses', async () => {
  const row = result.frames.bodies.indexOf(result.object.body);
  const last = result.frames.predicted.length - 1;
  const first = await moveSlider(0);
  const end = await moveSlider(last);
  for (const [shown, k] of [[first, 0], [end, last]]) {
    const expected = result.frames.predicted[k].poses[row].slice(0, 3);
    for (let i = 0; i < 3; ++i) {
      assert.ok(Math.abs(shown[i] - expected[i]) < 1e-9,
                `frame ${k}: object drawn at ${shown}, result says ${expected}`);
    }
  }
  const moved = Math.hypot(end[0] - first[0], end[1] - first[1], end[2] - first[2]);
  assert.ok(moved > 0.01, `the object moved only ${moved} m between the first and last frame`);
  assert.equal(await page.evaluate(() => window.contactplanViewer.frame), last);
});

test('the page made no network request', () => {
  const external = requests.filter((url) => !/^(file|data|blob):/.test(url));
  assert.deepEqual(external, []);
});

// Opens the results page from the file system in headless Chromium, as a person would: it must
// render without console errors or requests off the file, the slider must move the drawn arm to
// where the log says the end effector was, and a screenshot is saved for the README.
//
// node page.test.mjs RESULTS_DIR SCREENSHOT [IDENTIFICATION_PAGE]
import { chromium } from 'playwright-core';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import assert from 'node:assert/strict';

const [resultsDir, screenshot, identificationPage] = process.argv.slice(2);
assert.ok(resultsDir && screenshot, 'usage: node page.test.mjs RESULTS_DIR SCREENSHOT [IDENTIFICATION_PAGE]');
const TOLERANCE = 2e-6; // m: the page keeps micrometres

// A scenario log as columns by name.
function readLog(path) {
  const [header, ...rows] = readFileSync(path, 'utf8').trim().split('\n');
  const names = header.split(',');
  const values = rows.map((r) => r.split(',').map(Number));
  return Object.fromEntries(names.map((n, i) => [n, values.map((v) => v[i])]));
}

// The page, with every console error, page error and request that is not to the file itself.
async function open(browser, path) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
  const problems = [];
  page.on('console', (m) => m.type() === 'error' && problems.push(`console error: ${m.text()}`));
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  const url = pathToFileURL(resolve(path)).href;
  page.on('request', (r) => r.url() !== url && !/^(blob|data):/.test(r.url()) && problems.push(`request: ${r.url()}`));
  await page.goto(url);
  await page.waitForFunction(() => window.viewer && window.viewer.ready, null, { timeout: 30000 });
  return { page, problems };
}

// How many different colours the 3D canvas shows: a blank or failed WebGL canvas has one.
async function canvasColours(page) {
  return page.evaluate(() => {
    window.viewer.render();
    const source = document.getElementById('view');
    const copy = Object.assign(document.createElement('canvas'), { width: 200, height: 120 });
    const ctx = copy.getContext('2d');
    ctx.drawImage(source, 0, 0, copy.width, copy.height);
    const pixels = ctx.getImageData(0, 0, copy.width, copy.height).data;
    const colours = new Set();
    for (let i = 0; i < pixels.length; i += 4) colours.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
    return colours.size;
  });
}

// Moves the slider as a user does (the input event) and reads what the page drew.
async function drawnAt(page, t) {
  await page.locator('#slider').fill(String(t));
  return page.evaluate(() => ({ time: window.viewer.time(), tip: window.viewer.endEffectorPosition(), clock: document.getElementById('clock').textContent }));
}

function logged(log, time) {
  let best = 0;
  log.t.forEach((t, i) => { if (Math.abs(t - time) < Math.abs(log.t[best] - time)) best = i; });
  assert.ok(Math.abs(log.t[best] - time) < 1e-9, `no log row at t = ${time}`);
  return [log.x[best], log.y[best], log.z[best]];
}

async function checkScenario(page, name, log, [t1, t2]) {
  await page.locator(`#scenarios button[data-name="${name}"]`).click();
  const a = await drawnAt(page, t1);
  const b = await drawnAt(page, t2);
  for (const [target, drawn] of [[t1, a], [t2, b]]) {
    assert.ok(Math.abs(drawn.time - target) < 0.01, `${name}: slider at ${target} s shows t = ${drawn.time}`);
    assert.ok(drawn.clock.includes(drawn.time.toFixed(3)), `${name}: the clock says ${drawn.clock}`);
    const expected = logged(log, drawn.time);
    drawn.tip.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) < TOLERANCE, `${name} t = ${drawn.time}: drawn ${drawn.tip}, logged ${expected}`));
  }
  const moved = Math.hypot(...a.tip.map((v, i) => v - b.tip[i]));
  assert.ok(moved > 0.01, `${name}: the end effector moved only ${moved} m between ${t1} s and ${t2} s`);
  console.log(`ok ${name}: t = ${a.time} s -> ${b.time} s, the drawn end effector moved ${(moved * 1000).toFixed(1)} mm, as logged`);
}

// Play advances the replay at the chosen speed; pause stops it.
async function checkPlayback(page) {
  // Half speed from the start, so that a slow machine does not reach the run's end (where play
  // stops, and the next click would start it again) before the pause.
  await page.locator('#speed').selectOption('0.5');
  const before = (await drawnAt(page, 0)).time;
  await page.locator('#play').click();
  await page.waitForFunction((t) => window.viewer.time() > t + 0.05, before, { timeout: 10000 });
  assert.ok(await page.evaluate(() => window.viewer.playing()), 'still playing before the pause');
  await page.locator('#play').click();
  assert.ok(!(await page.evaluate(() => window.viewer.playing())), 'the second click pauses');
  const paused = await page.evaluate(() => window.viewer.time());
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.viewer.time()), paused, 'pause stops the replay');
  console.log(`ok playback: play ran from ${before} s to ${paused} s at 0.5x, pause holds`);
}

async function checkIdentification(browser, path) {
  const { page, problems } = await open(browser, path);
  const joints = await page.evaluate(() => !document.getElementById('identification').hidden && document.querySelectorAll('#identification canvas').length);
  assert.equal(joints, 2, 'the identification section shows a chart per joint');
  assert.deepEqual(problems, []);
  console.log('ok identification: the synthetic fit renders');
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const { page, problems } = await open(browser, `${resultsDir}/index.html`);
  assert.deepEqual(await page.evaluate(() => window.viewer.replays()), ['motion', 'force']);
  const colours = await canvasColours(page);
  assert.ok(colours > 20, `the 3D view shows ${colours} colours: nothing drawn`);
  await checkScenario(page, 'motion', readLog(`${resultsDir}/motion.csv`), [0.5, 2.0]);
  await checkPlayback(page);
  await checkScenario(page, 'force', readLog(`${resultsDir}/force.csv`), [0.5, 3.0]);
  const tables = await page.locator('#comparisons table').count();
  const plots = await page.locator('#plot-list img').evaluateAll((imgs) => imgs.filter((i) => i.complete && i.naturalWidth > 0).length);
  // Motion, robustness, force and identification; each scenario's plots (identification: two).
  assert.ok(tables === 4 && plots === 6, `${tables} tables and ${plots} plots shown`);
  const joints = await page.evaluate(() => !document.getElementById('identification').hidden && document.querySelectorAll('#identification canvas').length);
  assert.equal(joints, 6, 'the identification scenario shows a torque chart per joint');
  await page.evaluate(() => window.viewer.render());
  await page.screenshot({ path: screenshot });
  assert.deepEqual(problems, [], 'the page had errors or made requests');
  console.log(`ok page: ${tables} tables, ${plots} plots, ${colours} colours in the 3D view, no errors, no requests; screenshot ${screenshot}`);
  if (identificationPage) await checkIdentification(browser, identificationPage);
  console.log('browser: 1 passed, 0 failed');
} finally {
  await browser.close();
}

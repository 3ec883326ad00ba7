// SPDX-License-Identifier: MIT
// The viewer page in a real browser: Debian's headless Chromium (WebGL on its SwiftShader) opens the
// pages `vmp view` and `vmp capture --html` write, from disk, with the network closed; the test steps
// each to a few frames and takes screenshots, and fails on any console error or warning, an uncaught
// exception, a screenshot without the body in it (too few pixels of the body's colour against the
// background), or frames that look the same. The screenshots stay in WORK_DIR/screens.
//   node view_in_chromium.mjs --vmp VMP_BINARY --out WORK_DIR
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import pngjs from 'pngjs';
import { Browser } from './chromium_pipe.mjs';
import { WALK, makeMotions, parseArgs, run } from './vmp_outputs.mjs';

const WIDTH = 960, HEIGHT = 600;
const args = parseArgs(process.argv.slice(2));
const screens = join(args.out, 'screens');
mkdirSync(screens, { recursive: true });

const motions = makeMotions(args.vmp, args.out, ['--html']);
const threePage = join(args.out, 'noisy-rectified-reference.html');
run(args.vmp, ['view', motions.noisy, motions.rectified, '--reference', WALK, '-o', threePage]);
const overlayPage = join(args.out, 'overlay.html');
run(args.vmp, ['view', motions.rectified, '--reference', WALK, '--overlay', '-o', overlayPage]);

// Pixels of a body: its colour is far from the grey-blue background and the grid (both have blue above
// red by less than 40), and far from the legend's text (grey). Orange: red above blue; blue: blue well
// above red with green up too.
const BODY_COLOURS = {
  orange: (r, g, b) => r > b + 50 && r > 90,
  blue: (r, g, b) => b > r + 70 && g > 90,
};

function decode(png) { return pngjs.PNG.sync.read(png); }

// Counts over the canvas below the legend and above the controls (the page's chrome left out).
function measure(image, previous) {
  const top = 110, bottom = image.height - 50;
  const counts = Object.fromEntries(Object.keys(BODY_COLOURS).map((k) => [k, 0]));
  let changed = 0, total = 0;
  for (let y = top; y < bottom; ++y) {
    for (let x = 0; x < image.width; ++x) {
      const i = 4 * (y * image.width + x);
      const r = image.data[i], g = image.data[i + 1], b = image.data[i + 2];
      for (const [k, test] of Object.entries(BODY_COLOURS)) if (test(r, g, b)) ++counts[k];
      if (previous) {
        const d = Math.abs(r - previous.data[i]) + Math.abs(g - previous.data[i + 1]) + Math.abs(b - previous.data[i + 2]);
        if (d > 30) ++changed;
      }
      ++total;
    }
  }
  return { counts, total, changed };
}

const failures = [];
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures.push(what); };

// page: the file; colours: the body colours each screenshot must hold; errors: motions with errors shown.
async function testPage(browser, name, page, colours, errorsShown) {
  const tab = await browser.newPage();
  await tab.send('Emulation.setDeviceMetricsOverride', { width: WIDTH, height: HEIGHT, deviceScaleFactor: 1, mobile: false });
  const started = Date.now();
  await tab.goto(pathToFileURL(page).href);
  let ready = false;
  for (let i = 0; i < 200 && !ready; ++i) {
    ready = await tab.evaluate('!!(window.vmpView && window.vmpView.ready)');
    if (!ready) await new Promise((r) => setTimeout(r, 100));
  }
  check(ready, `${name}: the page is ready (${Date.now() - started} ms)`);
  if (!ready) { console.log(tab.messages); return; }
  const frames = await tab.evaluate('window.vmpView.frames');
  let previous = null;
  for (const f of [0, Math.floor(frames / 3), Math.floor((2 * frames) / 3)]) {
    const state = await tab.evaluate(`window.vmpView.setFrame(${f})`);
    const png = await tab.screenshot();
    const file = join(screens, `${name}-frame${String(f).padStart(3, '0')}.png`);
    writeFileSync(file, png);
    const image = decode(png);
    const m = measure(image, previous);
    const share = (k) => (100 * m.counts[k]) / m.total;
    console.log(`${name} frame ${f}: ${state.text}; errors ${JSON.stringify(state.errors)}; ` +
                Object.keys(m.counts).map((k) => `${k} ${share(k).toFixed(2)}%`).join(', ') +
                (previous ? `, ${((100 * m.changed) / m.total).toFixed(2)}% of pixels changed` : '') + ` -> ${file}`);
    check(image.width === WIDTH && image.height === HEIGHT, `${name} frame ${f}: screenshot ${image.width}x${image.height}`);
    check(state.frame === f && state.text.startsWith(`frame ${f + 1} / ${frames}`), `${name} frame ${f}: the page shows frame ${f + 1}`);
    for (const c of colours) check(share(c) > 0.3, `${name} frame ${f}: a ${c} body covers ${share(c).toFixed(2)}% (> 0.3%) of the view`);
    const shown = state.errors.filter((e) => e && / mm$/.test(e)).length;
    check(shown === errorsShown, `${name} frame ${f}: ${shown} per-frame errors shown (want ${errorsShown})`);
    if (previous) check(m.changed > 0.002 * m.total, `${name} frame ${f}: the picture changed from the previous frame`);
    previous = image;
  }
  // Playback runs: play moves the frame on. Waited for (up to 20 s), not timed: on a loaded 2-core
  // machine SwiftShader drew no new frame within a fixed 1.5 s.
  await tab.evaluate('window.vmpView.setFrame(0), window.vmpView.play()');
  let playing = await tab.evaluate('window.vmpView.state()');
  for (const t0 = Date.now(); playing.frame === 0 && Date.now() - t0 < 20000;) {
    await new Promise((r) => setTimeout(r, 250));
    playing = await tab.evaluate('window.vmpView.state()');
  }
  await tab.evaluate('window.vmpView.pause()');
  check(playing.playing && playing.frame > 0, `${name}: playing moved to frame ${playing.frame + 1}`);
  const bad = tab.messages.filter((m) => m.level === 'error' || m.level === 'warning');
  for (const m of tab.messages) console.log(`  console ${m.level}: ${m.text}`);
  check(bad.length === 0, `${name}: no console errors or warnings (${bad.length})`);
}

const browser = await Browser.launch({ width: WIDTH, height: HEIGHT });
try {
  await testPage(browser, 'three-motions', threePage, ['orange', 'blue'], 2);
  await testPage(browser, 'overlay', overlayPage, ['orange'], 1);
  await testPage(browser, 'capture', join(motions.captureDir, 'view.html'), ['orange'], 0);
} finally {
  await browser.close();
}
if (failures.length) {
  console.log(`FAILED: ${failures.length} check(s)`);
  process.exit(1);
}
console.log('viewer pages pass in Chromium');

// SPDX-License-Identifier: MIT
// node browser_test.mjs --poselod BIN --dir DIR --out OUTDIR [--morph MORPHDIR] [--shared SHAREDDIR]
// The viewer page in a real browser: headless Chromium (/usr/bin/chromium, or $CHROMIUM) driven
// by Playwright (playwright-core from tools/viewer's npm packages). DIR holds the demo's outputs
// (figure.glb, figure_lods.glb, figure.plod, figure_dsd.glb). For each of three `poselod view`
// sessions (an LOD chain with its stream, a stream alone read at 1 MB/s to watch it refine as the
// bytes arrive, a single-level bake) it loads the page,
// moves the level slider and checks the triangle counts and errors against the files themselves,
// lets the camera choose the level and zooms out with the mouse wheel (fewer triangles, the
// chain's level the one the file's errors give),
// plays a clip and checks that the picture moves, checks that the canvas is drawn in both panes
// (also in wireframe, face-area colouring and overlay), that nothing was logged as an error, and
// saves screenshots into OUTDIR. The stream at full detail must draw the same pixels as the
// original beside it. With --morph (leg_morph.glb and its stream leg_morph.plod), the stream's
// morph target must follow the clip as the original's does, and two broken copies of that stream
// must give an error or a warning that names the problem. With --shared, a session shows a real textured character
// (SHAREDDIR: Soldier.glb, its LOD chain Soldier_lods.glb and stream Soldier.plod). Exit code 0 when all holds, 1 on a failure, 77 when Chromium or
// playwright-core is missing (the test then skips).
import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const viewerDir = resolve(here, '../../tools/viewer');
const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []));
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
const playwrightEntry = join(viewerDir, 'node_modules/playwright-core/index.mjs');
if (!existsSync(chromium)) {
  console.log(`skipped: no Chromium at ${chromium} (Debian package chromium; scripts/install-deps --tests installs it)`);
  process.exit(77);
}
if (!existsSync(playwrightEntry)) {
  console.log('skipped: playwright-core is not installed (npm ci --prefix tools/viewer)');
  process.exit(77);
}
if (!args.poselod || !args.dir || !args.out) {
  console.error('usage: node browser_test.mjs --poselod BIN --dir DIR --out OUTDIR');
  process.exit(2);
}
mkdirSync(args.out, { recursive: true });
const { chromium: browserType } = await import(pathToFileURL(playwrightEntry).href);

let failures = 0;
function check(ok, message) {
  if (!ok) {
    console.error(`FAIL: ${message}`);
    ++failures;
  }
  return ok;
}

// ---- what the files say, read here independently of the page ----

function glbJson(path) {
  const b = readFileSync(path);
  if (b.readUInt32LE(0) !== 0x46546c67) throw new Error(`${path}: not a .glb`);
  return JSON.parse(b.subarray(20, 20 + b.readUInt32LE(12)).toString('utf8'));
}
function meshTriangles(json, mesh) {
  return json.meshes[mesh].primitives.reduce((n, p) => n + json.accessors[p.indices].count / 3, 0);
}
function sceneTriangles(json) {
  let n = 0;
  const visit = (i) => {
    const node = json.nodes[i];
    if (node.mesh !== undefined) n += meshTriangles(json, node.mesh);
    (node.children || []).forEach(visit);
  };
  json.scenes[json.scene ?? 0].nodes.forEach(visit);
  return n;
}
// Per level k (0 = full) the triangles drawn and the worst poselod_lod_errors entry, over every
// node with an MSFT_lod chain (a node with fewer levels shows its last).
function chainLevels(json) {
  const bases = json.nodes.filter((n) => n.extensions?.MSFT_lod);
  const count = 1 + Math.max(...bases.map((n) => n.extensions.MSFT_lod.ids.length));
  const full = sceneTriangles(json), levels = [];
  for (let k = 0; k < count; ++k) {
    let triangles = full, error = 0;
    for (const base of bases) {
      const ids = base.extensions.MSFT_lod.ids, j = Math.min(k, ids.length);
      if (j > 0) triangles += meshTriangles(json, json.nodes[ids[j - 1]].mesh) - meshTriangles(json, base.mesh);
      error = Math.max(error, base.extras.poselod_lod_errors[j]);
    }
    levels.push({ triangles, error });
  }
  return levels;
}

// ---- a `poselod view` session ----

function startView(viewArgs) {
  return new Promise((resolvePromise, reject) => {
    const child = spawn(args.poselod, ['view', ...viewArgs, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error(`poselod view printed no address: ${out} ${err}`)), 60000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /viewer at (http:\/\/127\.0\.0\.1:\d+\/[0-9a-f]{32}\/)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolvePromise({ child, url: m[1] });
      }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.on('exit', (code) => reject(new Error(`poselod view exited (${code}): ${err}`)));
  });
}

const browser = await browserType.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});

async function openPage(url, name) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} (${r.failure()?.errorText})`));
  await page.goto(url);
  await page.waitForFunction(() => window.poselodViewer && ['ready', 'error', 'empty'].includes(window.poselodViewer.status), null, { timeout: 90000 });
  const status = await page.evaluate(() => [window.poselodViewer.status, window.poselodViewer.error]);
  check(status[0] === 'ready', `${name}: the page is ${status[0]}: ${status[1]}`);
  return { page, problems };
}

const info = (page) => page.evaluate(() => window.poselodViewer.info());
const coverage = (page) => page.evaluate(() => window.poselodViewer.coverage());
const number = async (page, id) => Number((await page.textContent(id)).replace(/,/g, ''));
async function slide(page, value) {
  await page.locator('#level').fill(String(value));  // a real input event, as a user's drag gives
}
async function pixels(page) {
  return page.locator('#view').screenshot();
}

const dir = args.dir;
const original = glbJson(join(dir, 'figure.glb')), lods = glbJson(join(dir, 'figure_lods.glb'));
const originalTriangles = sceneTriangles(original);

// 1. The LOD chain and its stream, with the original.
{
  const view = await startView([join(dir, 'figure_lods.glb'), '--original', join(dir, 'figure.glb'), '--stream', join(dir, 'figure.plod')]);
  const { page, problems } = await openPage(view.url, 'chain + stream');
  let s = await info(page);
  check(s.source === 'stream', `the stream is shown first (${s.source})`);
  check(s.clips.length >= 2 && s.clips[0] === original.animations[0].name, `clips ${s.clips}`);
  check(await number(page, '#tri-original') === originalTriangles, `original triangles ${await number(page, '#tri-original')} vs ${originalTriangles}`);
  // The stream at full detail is the original mesh; at the slider's left end its base mesh.
  check(await number(page, '#tri-baked') === originalTriangles, `full stream: ${await number(page, '#tri-baked')} triangles`);
  check((await page.textContent('#level-error')).startsWith('0'), 'full stream error is 0');
  // At full detail the stream is the original mesh: the two panes draw the same pixels, in any pose.
  await page.click('#play');  // pause
  for (const t of ['0', '333', '750']) {
    await page.locator('#time').fill(t);
    const d = await page.evaluate(() => window.poselodViewer.paneDifference());
    check(d < 1e-3, `full stream at clip time ${t}/1000: ${d} of the pixels differ from the original's`);
  }
  await page.click('#play');  // play again
  const drawnFull = await coverage(page);
  check(drawnFull.left > 0.02 && drawnFull.right > 0.02, `canvas drawn at full detail: ${JSON.stringify(drawnFull)}`);
  await page.screenshot({ path: join(args.out, 'viewer_stream_full.png') });
  let previous = -1;
  for (const position of [0, 250, 500, 750, 1000]) {
    await slide(page, position);
    const t = await number(page, '#tri-baked');
    s = await info(page);
    check(t === s.streamMeshes.reduce((n, m) => n + m.triangles, 0), `position ${position}: shown ${t} vs playback`);
    check(t > previous, `position ${position}: ${t} triangles, not more than ${previous}`);
    previous = t;
    const error = await page.textContent('#level-error');
    if (position < 1000) check(/^[0-9.e-]+ \(/.test(error) && !error.startsWith('0 '), `position ${position}: error '${error}'`);
  }
  await slide(page, 0);
  check(await number(page, '#tri-baked') < 100, `the stream's base mesh has few triangles (${await number(page, '#tri-baked')})`);
  const drawnBase = await coverage(page);
  check(drawnBase.right > 0.002, `canvas drawn at the base level: ${JSON.stringify(drawnBase)}`);
  await slide(page, 400);
  const dMid = await page.evaluate(() => window.poselodViewer.paneDifference());
  check(dMid > 0.005, `a coarse level draws differently from the original (${dMid} of the pixels)`);
  await page.screenshot({ path: join(args.out, 'viewer_stream_mid.png') });

  // The glTF LOD chain: every level, triangles and errors as the file gives them.
  await page.selectOption('#source', 'glb');
  s = await info(page);
  const expected = chainLevels(lods);
  check(s.maxPosition === expected.length - 1, `the slider has ${s.maxPosition + 1} positions for ${expected.length} levels`);
  for (let position = 0; position <= s.maxPosition; ++position) {
    await slide(page, position);
    const level = expected[expected.length - 1 - position];
    const t = await number(page, '#tri-baked');
    check(t === level.triangles, `LOD chain position ${position}: ${t} triangles, the file has ${level.triangles}`);
    const error = await page.textContent('#level-error');
    check(level.error === 0 ? error.startsWith('0') : error.startsWith(level.error.toPrecision(3)), `LOD chain position ${position}: error '${error}', file ${level.error}`);
  }
  await slide(page, 1);  // LOD 3 (10%)
  check(await number(page, '#tri-baked') < originalTriangles / 5, 'a coarse level is shown');

  // The clip plays: time advances and the picture changes.
  await page.selectOption('#clip', s.clips[0]);
  const t0 = (await info(page)).time;
  const played = await page.waitForFunction((start) => window.poselodViewer.info().time !== start, t0, { timeout: 30000 })
    .then(() => true, () => false);
  const t1 = (await info(page)).time;
  check(played && t1 !== t0, `the clip plays (time ${t0} -> ${t1})`);
  await page.click('#play');  // pause, then scrub
  await page.locator('#time').fill('0');
  const a = await pixels(page);
  await page.locator('#time').fill('450');
  const b = await pixels(page);
  check(!a.equals(b), 'the picture changes with the clip time');
  check((await info(page)).time > 0, 'scrubbing sets the time');
  await page.screenshot({ path: join(args.out, 'viewer_chain_walk.png') });

  // Wireframe, face-area colouring, overlay: still drawn.
  await page.check('#wireframe');
  let c = await coverage(page);
  check(c.left > 0.005 && c.right > 0.002, `wireframe drawn: ${JSON.stringify(c)}`);
  await page.uncheck('#wireframe');
  await page.selectOption('#colour', 'area');
  c = await coverage(page);
  check(c.left > 0.02 && c.right > 0.02, `face-area colouring drawn: ${JSON.stringify(c)}`);
  check(await number(page, '#tri-baked') === expected[expected.length - 2].triangles, 'face-area colouring keeps the level');
  await page.screenshot({ path: join(args.out, 'viewer_area.png') });
  await page.selectOption('#source', 'stream');
  await slide(page, 600);
  c = await coverage(page);
  check(c.right > 0.02, `stream in face-area colouring drawn: ${JSON.stringify(c)}`);
  await page.selectOption('#colour', 'material');
  await page.selectOption('#layout', 'overlay');
  c = await coverage(page);
  check(c.all > 0.02, `overlay drawn: ${JSON.stringify(c)}`);
  await page.screenshot({ path: join(args.out, 'viewer_overlay.png') });

  // The level from the camera: zooming out with the mouse wheel lowers the level; the chain's
  // choice is the coarsest level whose error in the file is within the allowed error.
  await page.selectOption('#layout', 'side');
  await page.check('#auto-level');
  check(await page.locator('#level').isDisabled(), 'the slider is off while the camera chooses');
  const near = await info(page);
  check(near.auto && near.allowed > 0 && near.level.label.startsWith('camera:'), `camera choice: ${JSON.stringify(near.level)}`);
  check(near.level.error <= near.allowed * (1 + 1e-6), `camera choice within the allowed error: ${near.level.error} > ${near.allowed}`);
  const nearTriangles = await number(page, '#tri-baked');
  await page.mouse.move(640, 360);
  for (let k = 0; k < 12; ++k) await page.mouse.wheel(0, 400);
  // The level follows the camera at the next frame: wait until the allowed error is the one of
  // the camera's new distance (it is proportional to the distance).
  await page.waitForFunction((n) => {
    const i = window.poselodViewer.info();
    return i.distance > 1.01 * n.distance && Math.abs(i.allowed / i.distance - n.allowed / n.distance) <= 1e-3 * (n.allowed / n.distance);
  }, { distance: near.distance, allowed: near.allowed }, { timeout: 30000 }).catch(() => {});
  const far = await info(page);
  const farTriangles = await number(page, '#tri-baked');
  check(far.distance > 2 * near.distance, `the wheel moved the camera out (${near.distance} -> ${far.distance})`);
  check(far.allowed > near.allowed && farTriangles < nearTriangles, `farther, fewer triangles: ${nearTriangles} -> ${farTriangles}`);
  check(far.level.error <= far.allowed * (1 + 1e-6), `far camera choice within the allowed error: ${far.level.error} > ${far.allowed}`);
  await page.selectOption('#source', 'glb');
  const chosen = await info(page), errors = lods.nodes.find((n) => n.extensions?.MSFT_lod).extras.poselod_lod_errors;
  let want = 0;
  for (let k = errors.length - 1; k >= 0; --k) if (errors[k] <= chosen.allowed) { want = k; break; }
  check(await number(page, '#tri-baked') === expected[want].triangles,
        `chain from the camera: ${await number(page, '#tri-baked')} triangles, level ${want} of the file has ${expected[want].triangles}`);
  await page.screenshot({ path: join(args.out, 'viewer_camera_choice.png') });
  check(problems.length === 0, `chain + stream: ${problems.join('; ')}`);
  await page.close();
  view.child.kill('SIGTERM');
}

// 2. A stream alone (`poselod view figure.plod --original figure.glb`), read at 1 MB/s.
{
  const view = await startView([join(dir, 'figure.plod'), '--original', join(dir, 'figure.glb')]);
  // Read at 1 MB/s: drawn from its base on (the page holds the rest until the base is drawn),
  // refining chunk by chunk as the bytes arrive, to the full mesh. The page records each
  // refinement it drew, so nothing here depends on how fast the page runs.
  const { page, problems } = await openPage(`${view.url}?rate=1024`, 'stream alone');
  await page.waitForFunction(() => window.poselodViewer.info().stream?.complete, null, { timeout: 120000 });
  const steps = await page.evaluate(() => window.poselodViewer.refinements);
  const drawn = steps.map((r) => r.triangles);
  check(steps.length > 0 && !steps[0].complete && steps[0].splits < steps[steps.length - 1].splits,
        `stream alone: drawn before it is all in (${JSON.stringify(steps[0])})`);
  check(drawn.every((t, k) => k === 0 || t >= drawn[k - 1]) && drawn[drawn.length - 1] > drawn[0],
        `stream alone: the triangles grow as the bytes arrive (${drawn.join(' ')})`);
  check(steps.length > 10, `stream alone: refined in ${steps.length} steps`);
  check(steps[steps.length - 1].complete && drawn[drawn.length - 1] === originalTriangles,
        `stream alone: complete at ${drawn[drawn.length - 1]} triangles`);
  check(await number(page, '#tri-baked') === originalTriangles, `stream alone: shows ${await number(page, '#tri-baked')} triangles`);
  check((await page.textContent('#stream-state')).startsWith('stream complete'), 'stream alone: the page says the stream is complete');
  const s = await info(page);
  check(s.source === 'stream' && s.streamMeshes.length === 1, `stream alone: ${JSON.stringify(s.streamMeshes)}`);
  await slide(page, 300);
  const t = await number(page, '#tri-baked');
  check(t > 12 && t < originalTriangles, `stream alone at 300: ${t} triangles`);
  const c = await coverage(page);
  check(c.left > 0.02 && c.right > 0.02, `stream alone drawn: ${JSON.stringify(c)}`);
  check(problems.length === 0, `stream alone: ${problems.join('; ')}`);
  await page.close();
  view.child.kill('SIGTERM');
}

// 3. A single-level bake: no levels to slide through, its own triangle count.
{
  const view = await startView([join(dir, 'figure_dsd.glb'), '--original', join(dir, 'figure.glb')]);
  const { page, problems } = await openPage(view.url, 'single level');
  const s = await info(page);
  check(s.source === 'glb' && s.maxPosition === 0, `single level: ${s.source} ${s.maxPosition}`);
  check(await page.locator('#level').isDisabled(), 'single level: the slider is disabled');
  const t = await number(page, '#tri-baked'), want = sceneTriangles(glbJson(join(dir, 'figure_dsd.glb')));
  check(t === want, `single level: ${t} triangles, the file has ${want}`);
  const c = await coverage(page);
  check(c.left > 0.02 && c.right > 0.02, `single level drawn: ${JSON.stringify(c)}`);
  await page.screenshot({ path: join(args.out, 'viewer_single.png') });
  check(problems.length === 0, `single level: ${problems.join('; ')}`);
  await page.close();
  view.child.kill('SIGTERM');
}

// 3b. A compressed LOD chain (bake --compress: KHR_mesh_quantization and EXT_meshopt_compression),
// read through three.js's MeshoptDecoder: every level as the file gives it, and at full detail the
// picture of the original in every pose (the quantization moves vertices by far less than a pixel;
// positions come back through the skin's inverse bind matrices).
{
  const file = join(dir, 'figure_lods_cc.glb');
  const json = glbJson(file);
  check(['EXT_meshopt_compression', 'KHR_mesh_quantization'].every((e) => (json.extensionsRequired || []).includes(e)),
        `compressed chain: extensions required ${json.extensionsRequired}`);
  const view = await startView([file, '--original', join(dir, 'figure.glb')]);
  const { page, problems } = await openPage(view.url, 'compressed chain');
  const s = await info(page);
  const expected = chainLevels(json);
  check(s.source === 'glb' && s.maxPosition === expected.length - 1,
        `compressed chain: ${s.source}, ${s.maxPosition + 1} slider positions for ${expected.length} levels`);
  for (let position = 0; position <= s.maxPosition; ++position) {
    await slide(page, position);
    const t = await number(page, '#tri-baked'), want = expected[expected.length - 1 - position].triangles;
    check(t === want, `compressed chain position ${position}: ${t} triangles, the file has ${want}`);
  }
  await slide(page, s.maxPosition);
  await page.click('#play');  // pause
  for (const t of ['0', '333', '750']) {
    await page.locator('#time').fill(t);
    const d = await page.evaluate(() => window.poselodViewer.paneDifference());
    check(d < 0.01, `compressed chain at full detail, clip time ${t}/1000: ${d} of the pixels differ from the original's`);
  }
  const c = await coverage(page);
  check(c.left > 0.02 && c.right > 0.02, `compressed chain drawn: ${JSON.stringify(c)}`);
  await page.screenshot({ path: join(args.out, 'viewer_compressed.png') });
  check(problems.length === 0, `compressed chain: ${problems.join('; ')}`);
  await page.close();
  view.child.kill('SIGTERM');
}

// 4. Morph targets: the leg's "Swell" clip animates a target's weight from 0 to 1; the stream's
// mesh follows it exactly as the original does (full detail, same pixels), and the swelling shows.
if (args.morph) {
  const view = await startView([join(args.morph, 'leg_morph.plod'), '--original', join(args.morph, 'leg_morph.glb')]);
  // Read at 2 KB/s: the base is drawn first and the splits follow, so the morph targets must
  // follow the refinement too (the GPU's copy of them is refreshed when splits change vertices).
  const { page, problems } = await openPage(`${view.url}?rate=2`, 'morph');
  const s = await info(page);
  check(s.clips.includes('Swell'), `morph: clips ${s.clips}`);
  await page.waitForFunction(() => window.poselodViewer.info().stream?.complete, null, { timeout: 120000 });
  const refinements = await page.evaluate(() => window.poselodViewer.refinements.length);
  check(refinements > 2, `morph: the stream was drawn at ${refinements} levels as it arrived`);
  await page.click('#play');
  await page.locator('#time').fill('0');
  const flat = await pixels(page);
  const d0 = await page.evaluate(() => window.poselodViewer.paneDifference());
  await page.locator('#time').fill('990');
  const swollen = await pixels(page);
  const d1 = await page.evaluate(() => window.poselodViewer.paneDifference());
  check(!flat.equals(swollen), 'morph: the clip changes the picture');
  check(d0 < 1e-3 && d1 < 1e-3, `morph: the stream draws like the original with the target at 0 (${d0}) and at 1 (${d1})`);
  await page.screenshot({ path: join(args.out, 'viewer_morph.png') });
  check(problems.length === 0, `morph: ${problems.join('; ')}`);
  await page.close();
  view.child.kill('SIGTERM');

  // Bad streams: a wrong magic is an error that names it; a flipped byte in the last SPLITS
  // chunk leaves the mesh at the last good level with a warning that names the chunk.
  const good = readFileSync(join(args.morph, 'leg_morph.plod'));
  const cases = [
    { name: 'bad_magic.plod', edit: (b) => { b[0] = 0x58; }, status: 'error', text: /^bad_magic\.plod: not a \.plod stream \(bad magic\)/ },
    { name: 'bad_chunk.plod', edit: (b) => { b[b.length - 40] ^= 0x10; }, status: 'ready', text: /checksum mismatch; the meshes stay at the last good level/ },
  ];
  for (const c of cases) {
    const bytes = Buffer.from(good);
    c.edit(bytes);
    writeFileSync(join(args.out, c.name), bytes);
    const bad = await startView([join(args.out, c.name), '--original', join(args.morph, 'leg_morph.glb')]);
    const badPage = await browser.newPage({ viewport: { width: 800, height: 480 } });
    await badPage.goto(bad.url);
    await badPage.waitForFunction(() => window.poselodViewer && ['ready', 'error'].includes(window.poselodViewer.status), null, { timeout: 60000 });
    if (c.status === 'ready') await badPage.waitForFunction(() => window.poselodViewer.warnings.length > 0, null, { timeout: 60000 }).catch(() => {});
    const state = await badPage.evaluate(() => ({ status: window.poselodViewer.status, error: window.poselodViewer.error, warnings: window.poselodViewer.warnings }));
    const said = `${state.error || ''} ${state.warnings.join(' ')} ${await badPage.textContent('#status')} ${await badPage.textContent('#warnings')}`;
    check(state.status === c.status && c.text.test(said), `${c.name}: ${JSON.stringify(state)}`);
    await badPage.close();
    bad.child.kill('SIGTERM');
  }
}

// 5. A real character (the shared Soldier: two meshes, textures, four clips), when present.
if (args.shared) {
  const shared = args.shared;
  const view = await startView([join(shared, 'Soldier_lods.glb'), '--original', join(shared, 'Soldier.glb'), '--stream', join(shared, 'Soldier.plod')]);
  const { page, problems } = await openPage(view.url, 'Soldier');
  const s = await info(page);
  const soldier = glbJson(join(shared, 'Soldier.glb')), chain = chainLevels(glbJson(join(shared, 'Soldier_lods.glb')));
  check(s.clips.length === soldier.animations.length && s.streamMeshes.length === 2, `Soldier: clips ${s.clips}, meshes ${s.streamMeshes.length}`);
  check(await number(page, '#tri-original') === sceneTriangles(soldier), 'Soldier: original triangles');
  // The stream's full level drops only faces with no area, if any.
  const full = await number(page, '#tri-baked');
  check(full <= sceneTriangles(soldier) && full > 0.95 * sceneTriangles(soldier), `Soldier: full stream ${full} triangles`);
  const same = await page.evaluate(() => window.poselodViewer.paneDifference());
  check(same < 1e-3, `Soldier: the full stream draws like the original (${same} of the pixels differ)`);
  await slide(page, 500);
  const mid = await number(page, '#tri-baked');
  check(mid < full / 2, `Soldier: stream at 500: ${mid} triangles`);
  let c = await coverage(page);
  check(c.left > 0.02 && c.right > 0.02, `Soldier drawn: ${JSON.stringify(c)}`);
  await page.screenshot({ path: join(args.out, 'viewer_soldier_stream.png') });
  await page.selectOption('#source', 'glb');
  for (let position = 0; position < chain.length; ++position) {
    await slide(page, position);
    const want = chain[chain.length - 1 - position].triangles;
    check(await number(page, '#tri-baked') === want, `Soldier chain position ${position}: ${await number(page, '#tri-baked')} vs ${want}`);
  }
  await slide(page, 1);
  c = await coverage(page);
  check(c.right > 0.02, `Soldier chain drawn: ${JSON.stringify(c)}`);
  await page.screenshot({ path: join(args.out, 'viewer_soldier_chain.png') });
  check(problems.length === 0, `Soldier: ${problems.join('; ')}`);
  await page.close();
  view.child.kill('SIGTERM');
}

await browser.close();
if (failures > 0) {
  console.error(`${failures} failures`);
  process.exit(1);
}
console.log(`browser test passed; screenshots in ${args.out}`);

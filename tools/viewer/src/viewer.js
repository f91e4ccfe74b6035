// SPDX-License-Identifier: MIT
// The poselod viewer page: an original character and its bake, side by side or overlaid, playing
// the same clip at the same time, with a level slider over the bake's levels (a glTF LOD chain's
// MSFT_lod levels, or every level of a .plod stream) or the level chosen from the camera (the
// coarsest whose measured error projects to at most N pixels), the triangle counts, the level's
// error measured at bake, wireframe and face-area colouring.
//
// Files come from `config.json` (written by `poselod view`), from the query string
// (?original=URL&baked=URL&stream=URL; &rate=KB/s reads the stream at that speed), from the file
// pickers or by dropping files on the page. A stream is drawn as soon as its base meshes are in
// and refines as its bytes arrive.
// `window.poselodViewer` exposes the state for scripts and tests: status ('loading', 'ready',
// 'error'), error, warnings, refinements (the stream's splits and drawn triangles at each
// refinement once drawn), info(), setLevel(position), coverage().
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PlodReader } from './plod.js';
import { LodChain } from './lod_chain.js';
import { PlodMesh } from './plod_mesh.js';
import { areaGeometry, areaScale } from './face_area.js';
import { bindBounds, drawnMeshes, sceneTriangles } from './scene_util.js';

const $ = (id) => document.getElementById(id);
const kClearHex = 0x2a2f37;
const kClear = new THREE.Color(kClearHex);
const kStreamSteps = 1000;  // slider positions over a stream's levels (log-uniform in triangles)

const api = { status: 'loading', error: null, warnings: [], refinements: [] };
window.poselodViewer = api;

const canvas = $('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
renderer.setClearColor(kClear);
const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
const timer = new THREE.Timer();
const loader = new GLTFLoader();

function makeScene() {
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xf2f4ff, 0x3a3530, 1.6));
  const key = new THREE.DirectionalLight(0xffffff, 2.2);
  key.position.set(1.5, 3, 4);
  const rim = new THREE.DirectionalLight(0xc8d8ff, 1.0);
  rim.position.set(-2, 1.5, -3);
  scene.add(key, rim);
  return scene;
}
const left = makeScene(), right = makeScene();
const ghost = new THREE.MeshBasicMaterial({ color: 0x8fd3ff, transparent: true, opacity: 0.4, depthWrite: false });
const areaMaterial = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });

// What is loaded. panes: { original, baked, stream }, each null or
// { name, gltf, root, mixer, bind } (stream: plus stream, meshes).
const view = {
  panes: { original: null, baked: null, stream: null },
  chain: null,
  source: 'glb',
  layout: 'side',
  clip: '',
  playing: true,
  time: 0,
  speed: 1,
  wireframe: false,
  colour: 'material',
  areaScale: null,
  diagonal: 1,
  position: 0,  // the level slider's position
  auto: false,  // the level chosen from the camera instead of the slider
  autoPixels: 1,
  allowed: null,  // the error the camera allows (model units), in auto mode
  center: new THREE.Vector3(),
  rate: 0,  // KB/s a stream is read at (0: as fast as it comes)
  onDrawn: null,  // called once after the next render (a stream at a set speed waits for it)
  generation: 0,  // loads started; a stream of an earlier load stops
};

function kindOf(name) {
  const m = /\.([a-z0-9]+)$/i.exec(name || '');
  return m ? m[1].toLowerCase() : '';
}

function setStatus(text, kind = '') {
  const s = $('status');
  s.textContent = text;
  s.className = kind;
}

function warn(text) {
  api.warnings.push(text);
  const li = document.createElement('li');
  li.textContent = text;
  $('warnings').appendChild(li);
}

// ---- loading ----

// A file's bytes, fetched once per load even when two panes parse it (the stream's host is a
// second copy of the original).
const fetched = new Map();
function fetchBytes(source) {
  if (source.file) return source.file.arrayBuffer();
  if (!fetched.has(source.url))
    fetched.set(source.url, fetch(source.url).then((r) => {
      if (!r.ok) throw new Error(`${source.name}: HTTP ${r.status}`);
      return r.arrayBuffer();
    }));
  return fetched.get(source.url);
}

async function loadGltf(source) {
  const bytes = await fetchBytes(source);
  // Relative URIs of a .gltf resolve against its folder (a picked or dropped file has none).
  const base = source.file ? '' : new URL('.', new URL(source.url, window.location.href)).href;
  try {
    return await loader.parseAsync(bytes, base);
  } catch (e) {
    throw new Error(`${source.name}: ${e.message || e}`);
  }
}

// Every node's bind transform, to go back to the bind pose when no clip plays.
function recordBind(root) {
  const bind = [];
  root.traverse((o) => bind.push([o, o.position.clone(), o.quaternion.clone(), o.scale.clone()]));
  return bind;
}

function pane(name, gltf) {
  return { name, gltf, root: gltf.scene, mixer: new THREE.AnimationMixer(gltf.scene), bind: recordBind(gltf.scene) };
}

function clearScenes() {
  for (const p of Object.values(view.panes)) if (p) p.root.removeFromParent();
  view.panes = { original: null, baked: null, stream: null };
  view.chain = null;
  view.areaScale = null;
  api.warnings = [];
  api.stream = null;
  api.refinements = [];
  if (view.onDrawn) view.onDrawn();  // a stream of the last load waiting for its base to be drawn ends
  view.onDrawn = null;
  $('warnings').textContent = '';
  $('stream-state').textContent = '';
  fetched.clear();
}

// Feeds a stream's bytes to `reader` as they arrive (at most view.rate KB/s when set, to watch it
// refine). `based` resolves once every mesh's base is in (or the stream ended); `done` when the
// stream ended. At a set speed the rest of the stream waits, once the bases are in, until the
// caller calls `drawn()` (so the refinement is watched from the base mesh on, however long the
// page took to draw it), and the speed is counted from then. A corrupt chunk stops it with a
// warning: the meshes keep the last good level.
function streamBytes(source, reader, generation) {
  let markBased, markDrawn, hasBases = false, held = false;
  const based = new Promise((resolve) => { markBased = resolve; });
  const drawn = new Promise((resolve) => { markDrawn = resolve; });
  const done = (async () => {
    try {
      let body;
      if (source.file) {
        body = source.file.stream().getReader();
      } else {
        const r = await fetch(source.url);
        if (!r.ok) throw new Error(`${source.name}: HTTP ${r.status}`);
        body = r.body.getReader();
      }
      let start = performance.now();
      let fed = 0;
      for (;;) {
        const { value, done: end } = await body.read();
        if (end || generation !== view.generation) break;
        // At a set speed, pieces of 1/16 s of it (64 B to 16 KB), so that even a small stream
        // arrives in steps.
        const step = view.rate > 0 ? Math.max(64, Math.min(16384, Math.round((view.rate * 1024) / 16))) : value.length;
        for (let at = 0; at < value.length; at += step) {
          const piece = value.subarray(at, Math.min(value.length, at + step));
          if (view.rate > 0) {
            const wait = ((fed + piece.length) / (view.rate * 1024)) * 1000 - (performance.now() - start);
            if (wait > 0) await new Promise((resolve) => setTimeout(resolve, wait));
          }
          fed += piece.length;
          if (reader.feed(piece) > 0) {
            const meshes = reader.result.meshes;
            if (meshes.length > 0 && meshes.every((m) => m && m.hasBase)) {
              hasBases = true;
              markBased();
            }
            if (generation === view.generation && api.status === 'ready') refined();
          }
          if (view.rate > 0 && hasBases && !held) {
            held = true;
            await drawn;
            if (generation !== view.generation) break;
            start = performance.now();
            fed = 0;
          }
        }
      }
    } catch (e) {
      if (generation === view.generation)
        warn(`${source.name}: ${e.message || e}${reader.result.chunks > 0 ? '; the meshes stay at the last good level' : ''}`);
    }
    markBased();
  })();
  return { based, done, drawn: markDrawn };
}

// New splits arrived: the levels move (a slider at its right end follows the finest level).
function refined() {
  const p = view.panes.stream;
  if (!p) return;
  applyLevel();
  const s = p.stream;
  let received = 0, total = 0;
  for (const m of s.meshes) if (m) { received += m.splitCount; total += m.declaredSplitCount; }
  const kb = (n) => `${(n / 1024).toFixed(0)} KB`;
  $('stream-state').textContent = s.complete ? `stream complete: ${kb(s.bytes)}, ${total.toLocaleString('en-US')} splits`
    : `stream: ${kb(s.bytes)} of ${kb(s.totalBytes)}, ${received.toLocaleString('en-US')} of ${total.toLocaleString('en-US')} splits`;
  api.stream = { bytes: s.bytes, totalBytes: s.totalBytes, complete: s.complete, splits: received, splitCount: total };
  api.refinements.push({ splits: received, triangles: api.triangles.baked, complete: s.complete });
}

async function loadAll(sources) {
  const generation = ++view.generation;
  api.status = 'loading';
  setStatus('loading');
  clearScenes();
  let streamDrawn = null;  // lets a stream read at a set speed go on past its base
  try {
    if (sources.baked && kindOf(sources.baked.name) === 'plod' && !sources.stream) {
      sources.stream = sources.baked;
      sources.baked = null;
    }
    const names = [];
    if (sources.original) {
      view.panes.original = pane(sources.original.name, await loadGltf(sources.original));
      left.add(view.panes.original.root);
      names.push(`original: ${sources.original.name}`);
    }
    if (sources.baked) {
      const gltf = await loadGltf(sources.baked);
      view.chain = await LodChain.load(gltf);
      view.panes.baked = pane(sources.baked.name, gltf);  // after the chain: its level nodes included
      right.add(view.panes.baked.root);
      names.push(`baked: ${sources.baked.name}`);
    }
    if (sources.stream) {
      const host = sources.original || sources.baked;
      if (!host) throw new Error('a .plod stream needs the original glTF (or a baked one) for its skeleton and clips');
      const hostGltf = await loadGltf(host);
      // The stream refines as its bytes arrive: drawn once every mesh's base is in.
      const reader = new PlodReader();
      const loading = streamBytes(sources.stream, reader, generation);
      streamDrawn = loading.drawn;
      await loading.based;
      const stream = reader.result;
      const meshes = [];
      for (let k = 0; k < stream.meshes.length; ++k) {
        if (!stream.meshes[k] || !stream.meshes[k].hasBase) continue;
        const mesh = await PlodMesh.create(stream, k, hostGltf);
        mesh.warnings.forEach(warn);
        meshes.push(mesh);
      }
      if (meshes.length === 0)
        throw new Error(`${sources.stream.name}: ${reader.error ? reader.error.message : 'no mesh of the stream can be drawn'}`);
      const p = Object.assign(pane(sources.stream.name, hostGltf), { stream, meshes });
      view.panes.stream = p;
      right.add(p.root);
      names.push(`stream: ${sources.stream.name}`);
      loading.done.then(() => {
        if (generation !== view.generation) return;
        if (!stream.complete && !reader.error) warn(`${sources.stream.name}: the stream ended before its END chunk; showing the levels received`);
        refined();
      });
    }
    if (!view.panes.original && !view.panes.baked && !view.panes.stream) throw new Error('no file to show');
    $('file-names').textContent = names.join(' \u00b7 ');
    setupSource();
    setupClips();
    frameCamera();
    applyLevel();
    applyTime();
    api.status = 'ready';
    setStatus('ready', 'ready');
    if (view.panes.stream) refined();
    view.onDrawn = streamDrawn;  // called after the next render
  } catch (e) {
    if (streamDrawn) streamDrawn();
    api.status = 'error';
    api.error = String(e.message || e);
    setStatus(`error: ${api.error}`, 'error');
    console.error(e);
  }
}

// ---- level ----

function setupSource() {
  const select = $('source');
  select.textContent = '';
  const add = (value, text) => {
    const o = document.createElement('option');
    o.value = value;
    o.textContent = text;
    select.appendChild(o);
  };
  if (view.panes.stream) add('stream', `stream (${view.panes.stream.name}, every level)`);
  if (view.panes.baked) add('glb', view.chain.levelCount > 1 ? `LOD chain (${view.panes.baked.name}, ${view.chain.levelCount} levels)`
                                                         : `single level (${view.panes.baked.name})`);
  view.source = view.panes.stream ? 'stream' : 'glb';
  select.value = view.source;
  select.disabled = select.options.length < 2;
  setupSlider();
}

function setupSlider() {
  const s = $('level');
  if (view.source === 'stream') {
    s.max = String(kStreamSteps);
    s.disabled = false;
  } else {
    const levels = view.chain ? view.chain.levelCount : 1;
    s.max = String(levels - 1);
    s.disabled = levels < 2;
  }
  if (view.auto) s.disabled = true;
  view.position = Number(s.max);  // full detail first
  s.value = String(view.position);
  if (view.panes.baked) view.panes.baked.root.visible = view.source === 'glb';
  if (view.panes.stream) view.panes.stream.root.visible = view.source === 'stream';
}

// Splits of a stream mesh at a slider position: triangles log-uniform from the base to the full mesh.
function streamSplits(mesh, position) {
  const p = mesh.playback, n = p.splitCount;
  if (position >= kStreamSteps) return n;
  const base = Math.max(1, p.trianglesAt(0)), full = Math.max(base, p.trianglesAt(n));
  return p.splitsForTriangles(Math.round(base * (full / base) ** (position / kStreamSteps)));
}

function formatError(e) {
  if (e === null || e === undefined || Number.isNaN(e)) return 'not recorded';
  if (e === 0) return '0 (full mesh)';
  return `${e.toPrecision(3)} (${((100 * e) / view.diagonal).toFixed(3)}% of the diagonal)`;
}

// The error (model units) that projects to `autoPixels` pixels at the character's distance, as
// allowed_error in lod_select.h: e * H / (2 d tan(fov / 2)) <= pixels.
function allowedError() {
  const d = Math.max(1e-6, camera.position.distanceTo(view.center));
  return (view.autoPixels * 2 * d * Math.tan(THREE.MathUtils.degToRad(camera.fov / 2))) / Math.max(1, canvas.clientHeight);
}

function applyLevel() {
  let label = '-', error = null;
  view.allowed = view.auto ? allowedError() : null;
  if (view.source === 'stream' && view.panes.stream) {
    let splits = 0, total = 0;
    for (const m of view.panes.stream.meshes) {
      m.setSplits(view.auto ? m.playback.splitsForLevelError(view.allowed) : streamSplits(m, view.position));
      splits += m.splits;
      total += m.playback.splitCount;
      const e = m.playback.levelErrorAt(m.splits);
      if (e !== null) error = Math.max(error ?? 0, e);
    }
    label = `${splits.toLocaleString('en-US')} of ${total.toLocaleString('en-US')} splits`;
  } else if (view.chain) {
    const last = view.chain.levelCount - 1;
    if (view.auto && last > 0) {
      const chosen = [...new Set(view.chain.setLevelForError(view.allowed))];
      label = `LOD ${chosen.join(', ')} of ${last}`;
    } else {
      view.chain.setLevel(last - view.position);
      const k = view.chain.level;
      label = last === 0 ? 'single level' : k === 0 ? `LOD 0 of ${last} (full)` : `LOD ${k} of ${last}`;
    }
    error = view.chain.error();
  }
  if (view.auto) label = `camera: ${label}`;
  $('level-label').textContent = label;
  $('level-error').textContent = formatError(error);
  api.level = { label, error };
  applyDisplay();
  updateCounts();
}

function updateCounts() {
  const o = view.panes.original, b = view.source === 'stream' ? view.panes.stream : view.panes.baked;
  const to = o ? sceneTriangles(o.root) : 0, tb = b ? sceneTriangles(b.root) : 0;
  $('tri-original').textContent = o ? to.toLocaleString('en-US') : '-';
  $('tri-baked').textContent = b ? tb.toLocaleString('en-US') : '-';
  api.triangles = { original: to, baked: tb };
  $('label-left').textContent = o ? `original \u00b7 ${o.name} \u00b7 ${to.toLocaleString('en-US')} triangles` : '';
  $('label-right').textContent = b ? `baked \u00b7 ${b.name} \u00b7 ${tb.toLocaleString('en-US')} triangles \u00b7 ${$('level-label').textContent}` : '';
}

// ---- display: wireframe and face-area colouring ----

function forEachMesh(fn) {
  for (const p of Object.values(view.panes)) if (p) p.root.traverse((o) => { if (o.isMesh) fn(o, p); });
}

function setWireframe(material, on) {
  for (const m of Array.isArray(material) ? material : [material]) m.wireframe = on;
}

function applyDisplay() {
  const area = view.colour === 'area';
  if (area && !view.areaScale) {
    const reference = view.panes.original || view.panes.baked || view.panes.stream;
    view.areaScale = areaScale(drawnMeshes(reference.root));
  }
  const drawn = new Set();
  for (const p of Object.values(view.panes)) if (p) drawnMeshes(p.root).forEach((m) => drawn.add(m));
  const streamMeshes = new Map((view.panes.stream?.meshes || []).map((m) => [m.object, m]));
  forEachMesh((mesh) => {
    const u = mesh.userData;
    if (area && drawn.has(mesh)) {
      if (!u.plainGeometry) {
        u.plainGeometry = mesh.geometry;
        u.plainMaterial = mesh.material;
      }
      const live = streamMeshes.get(mesh);
      const key = live ? live.splits : 0;
      if (!u.areaGeometry || u.areaKey !== key) {
        if (u.areaGeometry) u.areaGeometry.dispose();
        u.areaGeometry = areaGeometry(u.plainGeometry, view.areaScale);
        u.areaKey = key;
      }
      mesh.geometry = u.areaGeometry;
      mesh.material = Array.isArray(u.plainMaterial) ? u.plainMaterial.map(() => areaMaterial) : areaMaterial;
    } else if (u.plainGeometry) {
      mesh.geometry = u.plainGeometry;
      mesh.material = u.plainMaterial;
      u.plainGeometry = null;
    }
    setWireframe(mesh.material, view.wireframe);
  });
  areaMaterial.wireframe = view.wireframe;
  ghost.wireframe = view.wireframe;
}

// ---- animation ----

function clipNames() {
  const names = [];
  for (const p of Object.values(view.panes))
    if (p) for (const c of p.gltf.animations) if (!names.includes(c.name)) names.push(c.name);
  return names;
}

function setupClips() {
  const select = $('clip');
  select.textContent = '';
  const none = document.createElement('option');
  none.value = '';
  none.textContent = '(bind pose)';
  select.appendChild(none);
  for (const name of clipNames()) {
    const o = document.createElement('option');
    o.value = name;
    o.textContent = name;
    select.appendChild(o);
  }
  view.clip = clipNames()[0] || '';
  select.value = view.clip;
  view.time = 0;
  startClip();
}

function clipDuration() {
  let d = 0;
  for (const p of Object.values(view.panes)) {
    const c = p && p.gltf.animations.find((a) => a.name === view.clip);
    if (c) d = Math.max(d, c.duration);
  }
  return d;
}

function startClip() {
  for (const p of Object.values(view.panes)) {
    if (!p) continue;
    p.mixer.stopAllAction();
    for (const [o, position, quaternion, scale] of p.bind) {
      o.position.copy(position);
      o.quaternion.copy(quaternion);
      o.scale.copy(scale);
    }
    const c = p.gltf.animations.find((a) => a.name === view.clip);
    if (c) p.mixer.clipAction(c).play();
  }
}

function applyTime() {
  const d = clipDuration();
  if (d > 0) view.time = ((view.time % d) + d) % d;
  else view.time = 0;
  for (const p of Object.values(view.panes)) if (p && view.clip) p.mixer.setTime(view.time);
  $('time-label').textContent = view.clip ? `${view.time.toFixed(2)} s of ${d.toFixed(2)} s` : '-';
  if (d > 0 && document.activeElement !== $('time')) $('time').value = String(Math.round((1000 * view.time) / d));
}

// ---- camera and rendering ----

function frameCamera() {
  const reference = view.panes.original || view.panes.baked || view.panes.stream;
  const box = bindBounds(reference.root);
  if (box.isEmpty()) return;
  const center = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
  view.diagonal = size.length() || 1;
  view.center.copy(center);
  const radius = 0.5 * view.diagonal;
  const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.05;
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.position.copy(center).add(new THREE.Vector3(0.35, 0.18, 1).normalize().multiplyScalar(distance));
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
}

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const size = renderer.getSize(new THREE.Vector2());
  if (size.x !== w || size.y !== h) renderer.setSize(w, h, false);
  return [w, h];
}

function drawPane(scene, x, w, h) {
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  renderer.setViewport(x, 0, w, h);
  renderer.setScissor(x, 0, w, h);
  renderer.render(scene, camera);
}

function render() {
  const [w, h] = resize();
  renderer.setScissorTest(true);
  const side = view.layout === 'side' && view.panes.original && (view.panes.baked || view.panes.stream);
  $('label-left').hidden = !side && view.layout !== 'overlay';
  $('label-right').style.left = side ? 'calc(50% + 8px)' : '8px';
  $('label-right').style.top = side ? '8px' : '34px';
  if (side) {
    drawPane(left, 0, Math.floor(w / 2), h);
    drawPane(right, Math.floor(w / 2), w - Math.floor(w / 2), h);
  } else if (view.layout === 'overlay' && view.panes.original) {
    drawPane(right, 0, w, h);
    renderer.autoClear = false;
    left.overrideMaterial = ghost;
    renderer.clearDepth();
    drawPane(left, 0, w, h);
    left.overrideMaterial = null;
    renderer.autoClear = true;
  } else {
    drawPane(view.panes.baked || view.panes.stream ? right : left, 0, w, h);
  }
  renderer.setScissorTest(false);
}

function frame(timestamp) {
  timer.update(timestamp);
  const dt = Math.min(0.1, timer.getDelta());
  if (api.status === 'ready') {
    if (view.playing && view.clip) {
      view.time += dt * view.speed;
      applyTime();
    }
    if (view.auto && Math.abs(allowedError() - view.allowed) > 1e-3 * view.allowed) applyLevel();  // the camera moved
    render();
    if (view.onDrawn) {
      const drawn = view.onDrawn;
      view.onDrawn = null;
      drawn();
    }
  }
  requestAnimationFrame(frame);
}

// ---- scripting and tests ----

// Share of the canvas (per half in side-by-side layout) that is not the background colour, read
// right after a render (so no preserved drawing buffer is needed).
api.coverage = () => {
  render();
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const pixels = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const clear = [(kClearHex >> 16) & 255, (kClearHex >> 8) & 255, kClearHex & 255];  // sRGB, as the canvas holds it
  const drawn = [0, 0];
  for (let y = 0; y < h; ++y)
    for (let x = 0; x < w; ++x) {
      const i = (y * w + x) * 4;
      const d = Math.abs(pixels[i] - clear[0]) + Math.abs(pixels[i + 1] - clear[1]) + Math.abs(pixels[i + 2] - clear[2]);
      if (d > 12) ++drawn[x < w / 2 ? 0 : 1];
    }
  const half = (w * h) / 2;
  return { left: drawn[0] / half, right: drawn[1] / half, all: (drawn[0] + drawn[1]) / (w * h) };
};
// Share of the pixels of the left pane that differ (by more than `tolerance` summed over RGB)
// from the same pixel of the right pane, in the side-by-side layout: 0 when both draw the same.
api.paneDifference = (tolerance = 24) => {
  render();
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight, half = Math.floor(w / 2);
  const pixels = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  let differ = 0;
  for (let y = 0; y < h; ++y)
    for (let x = 0; x < half; ++x) {
      const a = (y * w + x) * 4, b = (y * w + x + (w - half)) * 4;
      if (Math.abs(pixels[a] - pixels[b]) + Math.abs(pixels[a + 1] - pixels[b + 1]) + Math.abs(pixels[a + 2] - pixels[b + 2]) > tolerance) ++differ;
    }
  return differ / (half * h);
};
api.setLevel = (position) => {
  const s = $('level');
  s.value = String(position);
  s.dispatchEvent(new Event('input', { bubbles: true }));
};
api.info = () => ({
  status: api.status, source: view.source, layout: view.layout, clip: view.clip, time: view.time,
  position: view.position, maxPosition: Number($('level').max), level: api.level, triangles: api.triangles,
  auto: view.auto, allowed: view.allowed, distance: camera.position.distanceTo(view.center),
  clips: clipNames(), levels: view.chain ? view.chain.levelCount : 0,
  stream: api.stream || null,
  streamMeshes: view.panes.stream ? view.panes.stream.meshes.map((m) => ({ name: m.mesh.name, splits: m.splits, splitCount: m.playback.splitCount, triangles: m.playback.triangleCount })) : [],
});

// ---- controls ----

$('level').addEventListener('input', (e) => {
  view.position = Number(e.target.value);
  applyLevel();
});
$('auto-level').addEventListener('change', (e) => {
  view.auto = e.target.checked;
  setupSlider();
  applyLevel();
});
$('auto-pixels').addEventListener('input', (e) => {
  view.autoPixels = Math.max(0.01, Number(e.target.value) || 1);
  if (view.auto) applyLevel();
});
$('source').addEventListener('change', (e) => {
  view.source = e.target.value;
  setupSlider();
  applyLevel();
});
$('layout').addEventListener('change', (e) => { view.layout = e.target.value; });
$('rate').addEventListener('change', (e) => {
  view.rate = Number(e.target.value);
  if (current.stream) loadAll({ ...current });
});
$('clip').addEventListener('change', (e) => {
  view.clip = e.target.value;
  view.time = 0;
  startClip();
  applyTime();
});
$('play').addEventListener('click', () => {
  view.playing = !view.playing;
  $('play').textContent = view.playing ? 'pause' : 'play';
});
$('speed').addEventListener('input', (e) => { view.speed = Math.max(0, Number(e.target.value) || 0); });
$('time').addEventListener('input', (e) => {
  view.time = (Number(e.target.value) / 1000) * clipDuration();
  applyTime();
});
$('wireframe').addEventListener('change', (e) => {
  view.wireframe = e.target.checked;
  applyDisplay();
});
$('colour').addEventListener('change', (e) => {
  view.colour = e.target.value;
  applyDisplay();
});

// File pickers and drops replace one role each and reload.
let current = {};
function fromFile(file) { return { file, name: file.name }; }
for (const role of ['original', 'baked', 'stream'])
  $(`file-${role}`).addEventListener('change', (e) => {
    if (!e.target.files.length) return;
    current = { ...current, [role]: fromFile(e.target.files[0]) };
    loadAll({ ...current });
  });
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  const files = [...e.dataTransfer.files];
  const plod = files.find((f) => kindOf(f.name) === 'plod');
  const gltfs = files.filter((f) => ['glb', 'gltf'].includes(kindOf(f.name))).sort((a, b) => b.size - a.size);
  const next = { ...current };
  if (plod) next.stream = fromFile(plod);
  if (gltfs.length >= 2) {
    next.original = fromFile(gltfs[0]);  // the larger file: the original
    next.baked = fromFile(gltfs[1]);
  } else if (gltfs.length === 1) {
    if (next.original) next.baked = fromFile(gltfs[0]);
    else next.original = fromFile(gltfs[0]);
  }
  current = next;
  loadAll({ ...current });
});

// ---- start ----

async function initialSources() {
  const sources = {};
  try {
    const r = await fetch('config.json', { cache: 'no-cache' });
    if (r.ok) {
      const config = await r.json();
      for (const role of ['original', 'baked', 'stream']) if (config[role]) sources[role] = { url: config[role].url, name: config[role].name };
    }
  } catch (e) {
    // a page opened from a plain static server: no config
  }
  const query = new URLSearchParams(window.location.search);
  if (query.get('rate')) {
    view.rate = Math.max(0, Number(query.get('rate')) || 0);
    const select = $('rate');
    if (![...select.options].some((o) => Number(o.value) === view.rate)) {
      const o = document.createElement('option');
      o.value = String(view.rate);
      o.textContent = `${view.rate} KB/s`;
      select.appendChild(o);
    }
    select.value = String(view.rate);
  }
  for (const role of ['original', 'baked', 'stream']) {
    const url = query.get(role);
    if (url) sources[role] = { url, name: decodeURIComponent(url.split('/').pop()) };
  }
  return sources;
}

window.addEventListener('error', (e) => {
  api.status = 'error';
  api.error = String(e.message);
  setStatus(`error: ${api.error}`, 'error');
});

initialSources().then((sources) => {
  current = sources;
  if (Object.keys(sources).length === 0) {
    api.status = 'empty';
    setStatus('no files: choose them above or drop them on the page');
    return;
  }
  return loadAll({ ...sources });
});
requestAnimationFrame(frame);

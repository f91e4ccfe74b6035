// SPDX-License-Identifier: MIT
// Loading the files: where they come from (config.json, the query string), fetching and parsing
// the glTF files, reading a stream as its bytes arrive, and setting the page up for what loaded.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { PlodReader } from './plod.js';
import { LodChain } from './lod_chain.js';
import { PlodMesh } from './plod_mesh.js';
import { applyTime, setupClips } from './animation.js';
import { applyLevel, setupSource } from './level.js';
import { frameCamera, left, right } from './stage.js';
import { $, api, kindOf, setStatus, view, warn } from './viewer_state.js';

// MeshoptDecoder reads EXT_meshopt_compression (bake --compress, gltfpack -cc).
const loader = new GLTFLoader().setMeshoptDecoder(MeshoptDecoder);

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

export async function loadAll(sources) {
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

export async function initialSources() {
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

// SPDX-License-Identifier: MIT
// The page's controls: the level, source, layout and rate choices, the clip and its playback,
// the display options, and the file pickers and drops (each replaces one role and reloads).
import { applyTime, clipDuration, startClip } from './animation.js';
import { applyDisplay } from './display.js';
import { applyLevel, setupSlider } from './level.js';
import { loadAll } from './loading.js';
import { $, kindOf, view } from './viewer_state.js';

// The files of the last load (what a reload at another rate, a picker or a drop starts from).
let current = {};
export function setCurrent(sources) { current = sources; }

function fromFile(file) { return { file, name: file.name }; }

function wireViewControls() {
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
}

// File pickers and drops replace one role each and reload.
function wireFileInputs() {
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
}

export function wireControls() {
  wireViewControls();
  wireFileInputs();
}

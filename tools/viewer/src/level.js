// SPDX-License-Identifier: MIT
// The level shown: the source (a LOD chain or a stream), the level slider or the level chosen
// from the camera, the level's measured error and the triangle counts.
import * as THREE from 'three';
import { applyDisplay } from './display.js';
import { sceneTriangles } from './scene_util.js';
import { camera, canvas } from './stage.js';
import { $, api, kStreamSteps, view } from './viewer_state.js';

export function setupSource() {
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

export function setupSlider() {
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
export function allowedError() {
  const d = Math.max(1e-6, camera.position.distanceTo(view.center));
  return (view.autoPixels * 2 * d * Math.tan(THREE.MathUtils.degToRad(camera.fov / 2))) / Math.max(1, canvas.clientHeight);
}

export function applyLevel() {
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

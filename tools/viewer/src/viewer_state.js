// SPDX-License-Identifier: MIT
// What the viewer's modules share: the page's state (`view`), the scripting interface
// (`window.poselodViewer`), and the status line and warnings list.
import * as THREE from 'three';

export const $ = (id) => document.getElementById(id);
export const kClearHex = 0x2a2f37;
export const kStreamSteps = 1000;  // slider positions over a stream's levels (log-uniform in triangles)

export const api = { status: 'loading', error: null, warnings: [], refinements: [] };
window.poselodViewer = api;

// What is loaded. panes: { original, baked, stream }, each null or
// { name, gltf, root, mixer, bind } (stream: plus stream, meshes).
export const view = {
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

export function kindOf(name) {
  const m = /\.([a-z0-9]+)$/i.exec(name || '');
  return m ? m[1].toLowerCase() : '';
}

export function setStatus(text, kind = '') {
  const s = $('status');
  s.textContent = text;
  s.className = kind;
}

export function warn(text) {
  api.warnings.push(text);
  const li = document.createElement('li');
  li.textContent = text;
  $('warnings').appendChild(li);
}

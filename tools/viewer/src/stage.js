// SPDX-License-Identifier: MIT
// The two scenes (left: the original; right: the bake or the stream), the camera they share and
// drawing them: side by side, overlaid (the original as a ghost over the bake) or one alone.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { $, kClearHex, view } from './viewer_state.js';
import { bindBounds } from './scene_util.js';

const kClear = new THREE.Color(kClearHex);

export const canvas = $('view');
export const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
renderer.setClearColor(kClear);
export const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;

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
export const left = makeScene(), right = makeScene();
export const ghost = new THREE.MeshBasicMaterial({ color: 0x8fd3ff, transparent: true, opacity: 0.4, depthWrite: false });

export function frameCamera() {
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

export function render() {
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

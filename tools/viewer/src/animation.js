// SPDX-License-Identifier: MIT
// Playback of a clip: the clip list, every pane's mixer at the same time, the bind pose when no
// clip plays.
import { $, view } from './viewer_state.js';

export function clipNames() {
  const names = [];
  for (const p of Object.values(view.panes))
    if (p) for (const c of p.gltf.animations) if (!names.includes(c.name)) names.push(c.name);
  return names;
}

export function setupClips() {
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

export function clipDuration() {
  let d = 0;
  for (const p of Object.values(view.panes)) {
    const c = p && p.gltf.animations.find((a) => a.name === view.clip);
    if (c) d = Math.max(d, c.duration);
  }
  return d;
}

export function startClip() {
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

export function applyTime() {
  const d = clipDuration();
  if (d > 0) view.time = ((view.time % d) + d) % d;
  else view.time = 0;
  for (const p of Object.values(view.panes)) if (p && view.clip) p.mixer.setTime(view.time);
  $('time-label').textContent = view.clip ? `${view.time.toFixed(2)} s of ${d.toFixed(2)} s` : '-';
  if (d > 0 && document.activeElement !== $('time')) $('time').value = String(Math.round((1000 * view.time) / d));
}

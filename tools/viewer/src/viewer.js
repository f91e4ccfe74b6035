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
//
// This module sets the page up and runs the frame loop; the rest is one module each:
// viewer_state.js (the shared state and status), stage.js (scenes, camera, drawing the panes),
// loading.js (files in), level.js (the level shown and the counts), animation.js (the clip),
// display.js (wireframe, face-area colouring), controls.js (the page's inputs) and scripting.js
// (what window.poselodViewer offers tests).
import * as THREE from 'three';
import { applyTime } from './animation.js';
import { allowedError, applyLevel } from './level.js';
import { initialSources, loadAll } from './loading.js';
import { render } from './stage.js';
import { installScriptingApi } from './scripting.js';
import { setCurrent, wireControls } from './controls.js';
import { api, setStatus, view } from './viewer_state.js';

const timer = new THREE.Timer();

// Each frame: the clip advances, the level follows the camera in auto mode, the panes are drawn
// (and a stream waiting for its base to be drawn goes on).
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

installScriptingApi();
wireControls();

window.addEventListener('error', (e) => {
  api.status = 'error';
  api.error = String(e.message);
  setStatus(`error: ${api.error}`, 'error');
});

initialSources().then((sources) => {
  setCurrent(sources);
  if (Object.keys(sources).length === 0) {
    api.status = 'empty';
    setStatus('no files: choose them above or drop them on the page');
    return;
  }
  return loadAll({ ...sources });
});
requestAnimationFrame(frame);

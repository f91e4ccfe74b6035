// SPDX-License-Identifier: MIT
// What `window.poselodViewer` offers scripts and tests besides the state: the share of the canvas
// drawn, the difference between the panes, setting the level slider, and a summary of the page.
import { clipNames } from './animation.js';
import { camera, render, renderer } from './stage.js';
import { $, api, kClearHex, view } from './viewer_state.js';

export function installScriptingApi() {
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
}

// SPDX-License-Identifier: MIT
// Face-area colouring, as in the paper's figures and `poselod preview --color area`: each drawn
// triangle coloured by the log of its bind-pose area (mesh units), from blue at the original's
// median face area to red at 1000 times it (the most simplified), on one scale for both panes so
// the original and the bake compare. Three.js colours per vertex, so a coloured
// copy of a geometry is non-indexed: three corners per drawn triangle, with every attribute
// (skin influences included) copied, and the draw groups packed in order.
import * as THREE from 'three';
import { drawnRanges } from './scene_util.js';

function component(attr, v, c) {
  return c === 0 ? attr.getX(v) : c === 1 ? attr.getY(v) : c === 2 ? attr.getZ(v) : attr.getW(v);
}

function corner(g, k) { return g.index ? g.index.getX(k) : k; }

function triangleArea(p, a, b, c) {
  const ax = p.getX(a), ay = p.getY(a), az = p.getZ(a);
  const ux = p.getX(b) - ax, uy = p.getY(b) - ay, uz = p.getZ(b) - az;
  const vx = p.getX(c) - ax, vy = p.getY(c) - ay, vz = p.getZ(c) - az;
  const x = uy * vz - uz * vy, y = uz * vx - ux * vz, z = ux * vy - uy * vx;
  return 0.5 * Math.sqrt(x * x + y * y + z * z);
}

// log2 of every drawn triangle's area (zero-area faces left out).
export function logAreas(geometry) {
  const p = geometry.attributes.position, out = [];
  for (const r of drawnRanges(geometry))
    for (let k = r.start; k + 2 < r.start + r.count; k += 3) {
      const area = triangleArea(p, corner(geometry, k), corner(geometry, k + 1), corner(geometry, k + 2));
      if (area > 0) out.push(Math.log2(area));
    }
  return out;
}

// The colour scale, as `poselod preview --color area` has it: the median face area of the
// reference meshes (the original) is blue, 1000 times that (three decades) red.
export const kDecades = 3;
export function areaScale(meshes) {
  const all = [];
  for (const m of meshes) for (const v of logAreas(m.geometry)) all.push(v);
  if (all.length === 0) return { reference: 0 };
  all.sort((a, b) => a - b);
  return { reference: 2 ** all[Math.floor((all.length - 1) / 2)] };
}

// preview's ramp: blue, cyan, green, yellow, red at 0, 1/4, 1/2, 3/4, 1.
const kStops = [[0.0, 40, 70, 230], [0.25, 40, 200, 230], [0.5, 60, 200, 70], [0.75, 245, 225, 50], [1.0, 225, 40, 35]];
const color = new THREE.Color();
function rampColor(t) {
  t = Math.max(0, Math.min(1, t));
  let k = 1;
  while (k < kStops.length - 1 && kStops[k][0] < t) ++k;
  const [t0, r0, g0, b0] = kStops[k - 1], [t1, r1, g1, b1] = kStops[k];
  const f = (t - t0) / (t1 - t0);
  color.setRGB((r0 + f * (r1 - r0)) / 255, (g0 + f * (g1 - g0)) / 255, (b0 + f * (b1 - b0)) / 255, THREE.SRGBColorSpace);
  return color;
}

function areaValue(area, scale) {
  if (!(area > 0)) return 0;
  if (!(scale.reference > 0)) return 1;
  return Math.log10(area / scale.reference) / kDecades;
}

// A non-indexed copy of the drawn triangles with a per-face 'color' attribute.
export function areaGeometry(geometry, scale) {
  const ranges = drawnRanges(geometry);
  const corners = ranges.reduce((n, r) => n + r.count - (r.count % 3), 0);
  const out = new THREE.BufferGeometry();
  for (const [name, attr] of Object.entries(geometry.attributes)) {
    if (name === 'color') continue;
    const size = Math.min(attr.itemSize, 4);
    const data = new Float32Array(corners * size);  // getX..getW give the values (normalized ones mapped)
    let at = 0;
    for (const r of ranges)
      for (let k = r.start; k < r.start + r.count - (r.count % 3); ++k, ++at) {
        const v = corner(geometry, k);
        for (let c = 0; c < size; ++c) data[at * size + c] = component(attr, v, c);
      }
    out.setAttribute(name, new THREE.BufferAttribute(data, size));
  }
  const colors = new Float32Array(corners * 3), p = geometry.attributes.position;
  let at = 0;
  for (const r of ranges) {
    out.addGroup(at, r.count - (r.count % 3), r.materialIndex);
    for (let k = r.start; k + 2 < r.start + r.count; k += 3, at += 3) {
      const c = rampColor(areaValue(triangleArea(p, corner(geometry, k), corner(geometry, k + 1), corner(geometry, k + 2)), scale));
      for (let j = 0; j < 3; ++j) colors.set([c.r, c.g, c.b], (at + j) * 3);
    }
  }
  out.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  out.computeBoundingBox();
  out.computeBoundingSphere();
  return out;
}

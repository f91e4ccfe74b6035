// SPDX-License-Identifier: MIT
// Small three.js helpers the viewer shares: finding a glTF node's object and its primitive meshes,
// hiding a mesh without hiding the nodes below it, and counting the triangles a scene draws.
import * as THREE from 'three';

// Objects on this layer are never drawn (the cameras see layer 0 only). Unlike `visible`,
// layers are not inherited, so a hidden mesh's child nodes stay visible.
export const kHiddenLayer = 31;

export function setMeshShown(mesh, shown) {
  if (shown) mesh.layers.set(0);
  else mesh.layers.set(kHiddenLayer);
}

// The object GLTFLoader made for node `index` (cached by the parser: the one in the scene).
export function nodeObject(gltf, index) {
  return gltf.parser.getDependency('node', index);
}

// Index of the first glTF node called `name`, or -1.
export function nodeIndexByName(gltf, name) {
  const nodes = gltf.parser.json.nodes || [];
  return nodes.findIndex((n) => n.name === name);
}

// The meshes drawing a node's own glTF mesh: the node itself when it has one primitive, else the
// children the loader made for its primitives (not its child nodes).
export function primitiveMeshes(gltf, object) {
  if (object.isMesh) return [object];
  return object.children.filter((c) => c.isMesh && gltf.parser.associations.get(c)?.primitives !== undefined);
}

// What a geometry draws: its index (or vertex) positions, cut by the draw range and the groups,
// as { start, count, materialIndex } ranges (one when it has no groups).
export function drawnRanges(g) {
  const total = g.index ? g.index.count : g.attributes.position.count;
  const start = g.drawRange.start, end = Math.min(total, start + g.drawRange.count);
  if (g.groups.length === 0) return [{ start, count: Math.max(0, end - start), materialIndex: 0 }];
  return g.groups.map((group) => {
    const a = Math.max(start, group.start), b = Math.min(end, group.start + group.count);
    return { start: a, count: Math.max(0, b - a), materialIndex: group.materialIndex };
  });
}

// Triangles drawn by one mesh.
export function drawnTriangles(mesh) {
  return drawnRanges(mesh.geometry).reduce((n, r) => n + r.count, 0) / 3;
}

// Triangles a root draws: visible meshes on the drawn layer.
export function sceneTriangles(root) {
  let n = 0;
  root.traverseVisible((o) => {
    if (o.isMesh && o.layers.isEnabled(0)) n += drawnTriangles(o);
  });
  return Math.round(n);
}

// Every drawn mesh under a root.
export function drawnMeshes(root) {
  const out = [];
  root.traverseVisible((o) => {
    if (o.isMesh && o.layers.isEnabled(0)) out.push(o);
  });
  return out;
}

// Bounds of what a root draws in its current pose (world space, skinned vertices where they are
// drawn): before any clip plays, the bind pose, in the units the bake measured its errors in.
export function bindBounds(root) {
  root.updateMatrixWorld(true);
  const box = new THREE.Box3(), v = new THREE.Vector3();
  for (const mesh of drawnMeshes(root)) {
    const n = mesh.geometry.attributes.position.count;
    for (let i = 0; i < n; ++i) box.expandByPoint(mesh.getVertexPosition(i, v).applyMatrix4(mesh.matrixWorld));
  }
  return box;
}

// SPDX-License-Identifier: MIT
// glTF LOD chains (MSFT_lod): a node lists detached level nodes, finest first, in
// extensions.MSFT_lod.ids, with extras.MSFT_screencoverage and (written by poselod)
// extras.poselod_lod_errors, one value per level from the full mesh. three.js's GLTFLoader loads
// only the scene's nodes, so the levels are loaded here and placed next to their node (same
// parent: a level node carries its node's transform and skin), then one level is shown at a time.
import { nodeObject, primitiveMeshes, setMeshShown } from './scene_util.js';

export class LodChain {
  // Use LodChain.load(gltf); a file without MSFT_lod gives a chain of one level.
  constructor(entries) {
    this.entries = entries;  // [{ base, primitives, levels: [Object3D], errors: [number] | null }]
    this.levelCount = 1 + Math.max(0, ...entries.map((e) => e.levels.length));
    this.level = 0;
  }

  static async load(gltf) {
    const entries = [];
    const nodes = gltf.parser.json.nodes || [];
    for (let n = 0; n < nodes.length; ++n) {
      const ids = nodes[n].extensions?.MSFT_lod?.ids;
      if (!Array.isArray(ids) || ids.length === 0) continue;
      const base = await nodeObject(gltf, n);
      let inScene = false;
      base.traverseAncestors((a) => { if (a === gltf.scene) inScene = true; });
      if (!inScene) continue;  // a node outside the default scene
      const levels = [];
      for (const id of ids) {
        const level = await nodeObject(gltf, id);
        (base.parent || gltf.scene).add(level);
        levels.push(level);
      }
      const errors = nodes[n].extras?.poselod_lod_errors;
      const valid = Array.isArray(errors) && errors.length === ids.length + 1 && errors.every(Number.isFinite);
      entries.push({ base, primitives: primitiveMeshes(gltf, base), levels, errors: valid ? errors : null });
    }
    const chain = new LodChain(entries);
    chain.setLevel(0);
    return chain;
  }

  // Level k: 0 the full meshes, k the k-th level (nodes with fewer levels show their last).
  setLevel(k) {
    this.level = Math.max(0, Math.min(this.levelCount - 1, Math.round(k)));
    this.chosen = null;
    for (const e of this.entries) {
      const j = Math.min(this.level, e.levels.length);
      for (const m of e.primitives) setMeshShown(m, j === 0);
      e.levels.forEach((level, i) => { level.visible = i + 1 === j; });
    }
  }

  // Per node, the coarsest level whose measured error is at most `allowed` (model units): the
  // choice an engine makes from the camera. Nodes without recorded errors show the full mesh.
  // Returns the levels chosen, one per chained node.
  setLevelForError(allowed) {
    const chosen = [];
    for (const e of this.entries) {
      let j = 0;
      if (e.errors) for (let k = e.levels.length; k >= 0; --k) if (e.errors[k] <= allowed) { j = k; break; }
      for (const m of e.primitives) setMeshShown(m, j === 0);
      e.levels.forEach((level, i) => { level.visible = i + 1 === j; });
      chosen.push(j);
    }
    this.level = Math.max(0, ...chosen);
    this.chosen = chosen;
    return chosen;
  }

  // The worst measured error of the shown level over the chained nodes (model units), null if the
  // file does not say.
  error() {
    let worst = null;
    for (const e of this.entries) {
      if (!e.errors) return null;
      const j = this.chosen ? this.chosen[this.entries.indexOf(e)] : Math.min(this.level, e.levels.length);
      worst = Math.max(worst ?? 0, e.errors[j]);
    }
    return worst;
  }
}

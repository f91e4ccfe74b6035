// SPDX-License-Identifier: MIT
// A .plod mesh drawn by three.js: one geometry over a PlodPlayback's buffers (the vertex floats as
// one interleaved buffer: position, then the attributes; the index buffer with one draw group per
// material region), skinned to a host glTF's bones by the stream's joint names and inverse bind
// matrices. The host is a loaded glTF of the same character (the original): the stream carries no
// node hierarchy or animation. The host node's own meshes are hidden and this one drawn instead.
// three.js skins with four influences: with eight, each vertex uses its four strongest
// (renormalized), for display only. Morph targets (the stream's TARGETt/ attributes) are applied
// with the host mesh's weights, so the host's clips drive them.
import * as THREE from 'three';
import { PlodPlayback, AttributeKind } from './plod.js';
import { nodeIndexByName, nodeObject, primitiveMeshes, setMeshShown } from './scene_util.js';

const kAttributeNames = { NORMAL: 'normal', TANGENT: 'tangent', TEXCOORD_0: 'uv', TEXCOORD_1: 'uv1', COLOR_0: 'color' };

// The four strongest of eight influences per vertex, renormalized.
function strongestFour(joints8, weights8, joints4, weights4, vertices) {
  const order = [0, 1, 2, 3, 4, 5, 6, 7];
  for (let v = 0; v < vertices; ++v) {
    order.sort((a, b) => weights8[v * 8 + b] - weights8[v * 8 + a]);
    let sum = 0;
    for (let k = 0; k < 4; ++k) sum += weights8[v * 8 + order[k]];
    for (let k = 0; k < 4; ++k) {
      joints4[v * 4 + k] = joints8[v * 8 + order[k]];
      weights4[v * 4 + k] = sum > 0 ? weights8[v * 8 + order[k]] / sum : k === 0 ? 1 : 0;
    }
  }
}

export class PlodMesh {
  // Use PlodMesh.create(stream, meshIndex, host).
  constructor(mesh, playback, object, geometry, warnings) {
    this.mesh = mesh;
    this.playback = playback;
    this.object = object;
    this.geometry = geometry;
    this.warnings = warnings;
  }

  static async create(stream, meshIndex, host) {
    const mesh = stream.meshes[meshIndex];
    const playback = new PlodPlayback(mesh);
    const warnings = [];
    const geometry = new THREE.BufferGeometry();
    const interleaved = new THREE.InterleavedBuffer(playback.floats, mesh.floatStride);
    interleaved.setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('position', new THREE.InterleavedBufferAttribute(interleaved, 3, 0));
    for (const a of mesh.attributes) {
      const name = kAttributeNames[a.name];
      if (name === undefined || a.kind === AttributeKind.DISCRETE) continue;
      if (name === 'tangent' && a.componentCount !== 4) continue;
      geometry.setAttribute(name, new THREE.InterleavedBufferAttribute(interleaved, a.componentCount, a.offset));
    }
    // Morph targets (glTF's TARGETt/POSITION, /NORMAL, /TANGENT deltas, relative to the base).
    const targets = [];
    for (const a of mesh.attributes) {
      const m = /^TARGET(\d+)\/(POSITION|NORMAL|TANGENT)$/.exec(a.name);
      if (!m) continue;
      const t = Number(m[1]);
      targets[t] = targets[t] || {};
      targets[t][m[2]] = new THREE.InterleavedBufferAttribute(interleaved, Math.min(3, a.componentCount), a.offset);
    }
    const morphs = targets.length;
    if (morphs > 0) {
      if ([...targets].every((t) => t && t.POSITION)) {
        geometry.morphAttributes.position = targets.map((t) => t.POSITION);
        if (targets.every((t) => t.NORMAL)) geometry.morphAttributes.normal = targets.map((t) => t.NORMAL);
        geometry.morphTargetsRelative = true;
      } else {
        warnings.push(`mesh '${mesh.name}': a morph target without positions; its morph targets are not shown`);
      }
    }
    const index = new THREE.BufferAttribute(playback.indices, 1);
    index.setUsage(THREE.DynamicDrawUsage);
    geometry.setIndex(index);

    // The host node: its materials (one per primitive, in order) and its place in the scene.
    const nodeIndex = nodeIndexByName(host, mesh.node);
    let node = null, materials = [], hostPrimitive = null;
    if (nodeIndex >= 0) {
      node = await nodeObject(host, nodeIndex);
      const prims = primitiveMeshes(host, node);
      materials = prims.map((p) => p.material);
      hostPrimitive = prims[0] || null;
      for (const p of prims) setMeshShown(p, false);
    } else {
      warnings.push(`the host file has no node '${mesh.node}'; mesh '${mesh.name}' is drawn at the scene root`);
    }
    if (materials.length !== mesh.materialCount)
      materials = Array.from({ length: mesh.materialCount }, (_, k) => materials[k] ||
        new THREE.MeshStandardMaterial({ color: 0xb8b0a8, roughness: 0.8, side: THREE.DoubleSide }));
    if (mesh.attributes.some((a) => a.name === 'COLOR_0'))
      materials = materials.map((m) => { const c = m.clone(); c.vertexColors = true; return c; });

    let object;
    if (mesh.skin >= 0 && mesh.influenceCount > 0) {
      const skin = stream.skins[mesh.skin];
      const bones = [], inverses = [];
      for (let j = 0; j < skin.joints.length; ++j) {
        const k = nodeIndexByName(host, skin.joints[j]);
        if (k < 0) throw new Error(`the host file has no joint '${skin.joints[j]}' that the stream's skin ${mesh.skin} uses`);
        bones.push(await nodeObject(host, k));
        inverses.push(new THREE.Matrix4().fromArray(skin.inverseBind, j * 16));
      }
      if (mesh.influenceCount === 4) {
        geometry.setAttribute('skinIndex', new THREE.BufferAttribute(playback.joints, 4).setUsage(THREE.DynamicDrawUsage));
        geometry.setAttribute('skinWeight', new THREE.BufferAttribute(playback.weights, 4).setUsage(THREE.DynamicDrawUsage));
      } else {
        geometry.setAttribute('skinIndex', new THREE.BufferAttribute(new Uint16Array(mesh.vertexCount * 4), 4).setUsage(THREE.DynamicDrawUsage));
        geometry.setAttribute('skinWeight', new THREE.BufferAttribute(new Float32Array(mesh.vertexCount * 4), 4).setUsage(THREE.DynamicDrawUsage));
      }
      object = new THREE.SkinnedMesh(geometry, materials);
      object.bind(new THREE.Skeleton(bones, inverses), new THREE.Matrix4());
    } else {
      object = new THREE.Mesh(geometry, materials);
    }
    object.name = `${mesh.name} (stream)`;
    if (geometry.morphAttributes.position) {
      object.updateMorphTargets();
      // The host's (hidden) mesh is what the clips animate: share its weights array.
      if (hostPrimitive && hostPrimitive.morphTargetInfluences && hostPrimitive.morphTargetInfluences.length === morphs) {
        object.morphTargetInfluences = hostPrimitive.morphTargetInfluences;
        object.morphTargetDictionary = hostPrimitive.morphTargetDictionary;
      }
    }
    object.frustumCulled = false;  // the bounds change with the level and the pose
    (node || host.scene).add(object);
    const result = new PlodMesh(mesh, playback, object, geometry, warnings);
    result.refresh();
    return result;
  }

  get splits() { return this.playback.splits; }

  // Moves to `splits` splits and updates what the GPU sees.
  setSplits(splits) {
    if (splits === this.playback.splits) return;
    this.playback.setSplits(splits);
    this.refresh();
  }

  refresh() {
    const p = this.playback, g = this.geometry, m = this.mesh;
    g.clearGroups();
    for (let k = 0; k < m.materialCount; ++k) g.addGroup(m.materialOffsets[k] * 3, p.materialTriangleCount(k) * 3, k);
    g.index.needsUpdate = true;
    g.attributes.position.data.needsUpdate = true;
    if (m.influenceCount === 8)
      strongestFour(p.joints, p.weights, g.attributes.skinIndex.array, g.attributes.skinWeight.array, p.vertexCount);
    if (m.influenceCount > 0) {
      g.attributes.skinIndex.needsUpdate = true;
      g.attributes.skinWeight.needsUpdate = true;
    }
    // three.js packs morph targets into a texture built once per geometry (WebGLMorphtargets) and
    // never refreshed when the data changes; a split adds vertices and moves others, so the
    // texture is dropped here (a geometry's 'dispose' event) and rebuilt at the next render.
    if (g.morphAttributes.position) g.dispose();
    g.computeBoundingSphere();
  }
}

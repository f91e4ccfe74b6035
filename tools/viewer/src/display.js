// SPDX-License-Identifier: MIT
// Display options over every pane's meshes: wireframe and face-area colouring.
import * as THREE from 'three';
import { areaGeometry, areaScale } from './face_area.js';
import { drawnMeshes } from './scene_util.js';
import { ghost } from './stage.js';
import { view } from './viewer_state.js';

const areaMaterial = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });

function forEachMesh(fn) {
  for (const p of Object.values(view.panes)) if (p) p.root.traverse((o) => { if (o.isMesh) fn(o, p); });
}

function setWireframe(material, on) {
  for (const m of Array.isArray(material) ? material : [material]) m.wireframe = on;
}

export function applyDisplay() {
  const area = view.colour === 'area';
  if (area && !view.areaScale) {
    const reference = view.panes.original || view.panes.baked || view.panes.stream;
    view.areaScale = areaScale(drawnMeshes(reference.root));
  }
  const drawn = new Set();
  for (const p of Object.values(view.panes)) if (p) drawnMeshes(p.root).forEach((m) => drawn.add(m));
  const streamMeshes = new Map((view.panes.stream?.meshes || []).map((m) => [m.object, m]));
  forEachMesh((mesh) => {
    const u = mesh.userData;
    if (area && drawn.has(mesh)) {
      if (!u.plainGeometry) {
        u.plainGeometry = mesh.geometry;
        u.plainMaterial = mesh.material;
      }
      const live = streamMeshes.get(mesh);
      const key = live ? live.splits : 0;
      if (!u.areaGeometry || u.areaKey !== key) {
        if (u.areaGeometry) u.areaGeometry.dispose();
        u.areaGeometry = areaGeometry(u.plainGeometry, view.areaScale);
        u.areaKey = key;
      }
      mesh.geometry = u.areaGeometry;
      mesh.material = Array.isArray(u.plainMaterial) ? u.plainMaterial.map(() => areaMaterial) : areaMaterial;
    } else if (u.plainGeometry) {
      mesh.geometry = u.plainGeometry;
      mesh.material = u.plainMaterial;
      u.plainGeometry = null;
    }
    setWireframe(mesh.material, view.wireframe);
  });
  areaMaterial.wireframe = view.wireframe;
  ghost.wireframe = view.wireframe;
}

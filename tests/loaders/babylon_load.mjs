// SPDX-License-Identifier: MIT
// node babylon_load.mjs PLAIN.glb COMPRESSED.glb
// Loads two bakes of one character in Babylon.js (NullEngine, @babylonjs/loaders): the plain file
// and the same bake written with --compress (KHR_mesh_quantization, EXT_meshopt_compression).
// Babylon decodes meshopt data through `_native.decodeMeshopt` when that exists (its Babylon
// Native path) and otherwise fetches a decoder script from its CDN; here the hook is
// meshoptimizer's own JavaScript decoder, so Babylon's glTF loader reads the extension's views,
// fallback buffer, filters and the quantized accessors itself. Both files must load without an
// error, give the same drawn triangle count, and skin, in the bind pose, to the same bounding box
// within `tolerance` (the position grid's step). Exit code 0 when all holds, 1 on a failure, 77
// when the packages are missing (npm ci --prefix tests/loaders).
import { existsSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
if (!existsSync(join(here, 'node_modules/@babylonjs/loaders/package.json'))) {
  console.log('skipped: @babylonjs/loaders is not installed (npm ci --prefix tests/loaders)');
  process.exit(77);
}
const [plainFile, compressedFile] = process.argv.slice(2);
if (!plainFile || !compressedFile) {
  console.error('usage: node babylon_load.mjs PLAIN.glb COMPRESSED.glb');
  process.exit(2);
}
const { NullEngine, Scene, LoadAssetContainerAsync, Logger } = await import('@babylonjs/core');
await import('@babylonjs/loaders/glTF/index.js');
const { MeshoptDecoder } = await import('meshoptimizer');
await MeshoptDecoder.ready;

let failures = 0;
const check = (ok, message) => {
  if (!ok) {
    console.error(`FAIL: ${message}`);
    ++failures;
  }
};
const errors = [];
Logger.OnNewCacheEntry = (entry) => { if (/error/i.test(entry)) errors.push(entry); };
Logger.LogLevels = Logger.ErrorLogLevel;

let decoded = 0;
globalThis._native = {
  decodeMeshopt: (source, count, stride, mode, filter) => {
    const out = new Uint8Array(count * stride);
    MeshoptDecoder.decodeGltfBuffer(out, count, stride, source, mode, filter);
    ++decoded;
    return out;
  },
};

const engine = new NullEngine();
const scene = new Scene(engine);
async function load(file) {
  const c = await LoadAssetContainerAsync(new Uint8Array(readFileSync(file)), scene, { pluginExtension: '.glb' });
  c.addAllToScene();
  let triangles = 0;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const m of c.meshes) {
    if (!m.getTotalVertices || m.getTotalVertices() === 0 || !m.isEnabled()) continue;
    triangles += m.getTotalIndices() / 3;
    m.refreshBoundingInfo({ applySkeleton: true, applyMorph: true });
    const b = m.getBoundingInfo().boundingBox;
    [b.minimumWorld.x, b.minimumWorld.y, b.minimumWorld.z].forEach((v, k) => { lo[k] = Math.min(lo[k], v); });
    [b.maximumWorld.x, b.maximumWorld.y, b.maximumWorld.z].forEach((v, k) => { hi[k] = Math.max(hi[k], v); });
  }
  c.removeAllFromScene();
  return { triangles, lo, hi, skeletons: c.skeletons.length, clips: c.animationGroups.length };
}

const plain = await load(plainFile);
const before = decoded;
const compressed = await load(compressedFile);
check(decoded > before, `the compressed file's views went through the meshopt decoder (${decoded - before} views)`);
check(plain.triangles > 0 && compressed.triangles === plain.triangles,
      `drawn triangles: ${compressed.triangles} compressed, ${plain.triangles} plain`);
check(compressed.skeletons === plain.skeletons && compressed.clips === plain.clips,
      `skeletons ${compressed.skeletons}/${plain.skeletons}, clips ${compressed.clips}/${plain.clips}`);
const size = Math.max(...plain.hi.map((h, k) => h - plain.lo[k]));
const tolerance = size / 16383;  // one step of the 14-bit grid over the longest side
for (let k = 0; k < 3; ++k)
  check(Math.abs(compressed.lo[k] - plain.lo[k]) <= tolerance && Math.abs(compressed.hi[k] - plain.hi[k]) <= tolerance,
        `axis ${k}: skinned box [${compressed.lo[k]}, ${compressed.hi[k]}] compressed, [${plain.lo[k]}, ${plain.hi[k]}] plain`);
check(errors.length === 0, `Babylon logged errors: ${errors.join('; ')}`);
console.log(`${compressedFile}: ${compressed.triangles} triangles, skinned box within ${tolerance.toPrecision(3)} of the plain file's; ` +
            `${decoded - before} meshopt views decoded`);
process.exit(failures ? 1 : 0);

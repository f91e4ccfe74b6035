// SPDX-License-Identifier: MIT
// node check_plod_decoder.mjs FILE.plod DUMPS
// Checks the viewer's JavaScript .plod reader and playback (tools/viewer/src/plod.js) against the
// C++ decoder's levels dumped by tests/tools/test_viewer_page.cpp into DUMPS (levels.txt lists
// "mesh splits file"): every listed level, visited finest first and then in a shuffled order,
// must give byte-identical packed indices and vertex data. Also: the level table's triangle
// counts and measured errors (interpolated as error_for_splits does), the stream fed in pieces of
// 1 byte to 64 KiB (the same meshes, a playback following the refinement), a stream cut at several places (meshes as far as the last complete chunk, never an
// exception), a flipped byte (a PlodError), and headers a version 3 reader refuses by name (versions 1 and 2, a
// chunk larger uncompressed than the header allows, reserved words set). Exit code 0 and "levels match" when all hold.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { crc32, parsePlod, PlodPlayback, PlodReader, PlodError } from '../../tools/viewer/src/plod.js';

const [file, dumps] = process.argv.slice(2);
if (!file || !dumps) {
  console.error('usage: node check_plod_decoder.mjs FILE.plod DUMPS');
  process.exit(2);
}
let failures = 0;
const fail = (message) => {
  console.error(`FAIL: ${message}`);
  ++failures;
};

const bytes = new Uint8Array(readFileSync(file));
const stream = parsePlod(bytes);
if (!stream.complete) fail('a whole stream is not complete');

function sameBytes(a, b) {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; ++i) if (a[i] !== b[i]) return false;
  return true;
}

// The playback's current level in the dump layout.
function levelBytes(p) {
  const m = p.mesh, vertices = p.vertexCount, stride = m.floatStride, slots = m.influenceCount;
  const indices = p.packedIndices();
  const jointBytes = (vertices * slots * 2 + 3) & ~3;
  const out = new Uint8Array(20 + indices.length * 4 + vertices * stride * 4 + jointBytes + vertices * slots * 4);
  const view = new DataView(out.buffer);
  [p.splits, p.triangleCount, vertices, stride, slots].forEach((v, k) => view.setUint32(k * 4, v, true));
  let at = 20;
  out.set(new Uint8Array(indices.buffer), at);
  at += indices.length * 4;
  out.set(new Uint8Array(p.floats.buffer, 0, vertices * stride * 4), at);
  at += vertices * stride * 4;
  out.set(new Uint8Array(p.joints.buffer, 0, vertices * slots * 2), at);
  at += jointBytes;
  out.set(new Uint8Array(p.weights.buffer, 0, vertices * slots * 4), at);
  return out;
}

const entries = readFileSync(join(dumps, 'levels.txt'), 'utf8').trim().split('\n').map((line) => {
  const [mesh, splits, name, error] = line.split(' ');
  return { mesh: Number(mesh), splits: Number(splits), error: Number(error), expected: new Uint8Array(readFileSync(join(dumps, name))) };
});
let compared = 0;
for (let mesh = 0; mesh < stream.meshes.length; ++mesh) {
  const m = stream.meshes[mesh];
  const playback = new PlodPlayback(m);
  const base = levelBytes(playback);
  const mine = entries.filter((e) => e.mesh === mesh);
  if (mine.length === 0) fail(`mesh ${mesh}: no dumped levels`);
  // Finest first, then a fixed shuffle (a small LCG), so both directions are crossed many times.
  const order = [...mine].sort((a, b) => b.splits - a.splits);
  let seed = 12345;
  const shuffled = [...mine];
  for (let i = shuffled.length - 1; i > 0; --i) {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    const j = seed % (i + 1);
    [shuffled[i], shuffled[j]] = [shuffled[j], shuffled[i]];
  }
  for (const e of [...order, ...shuffled]) {
    playback.setSplits(e.splits);
    ++compared;
    if (!sameBytes(levelBytes(playback), e.expected)) fail(`mesh ${mesh} '${m.name}': level ${e.splits} differs from the C++ playback`);
    if (playback.trianglesAt(e.splits) !== playback.triangleCount) fail(`mesh ${mesh}: trianglesAt(${e.splits})`);
  }
  playback.setSplits(0);
  if (!sameBytes(levelBytes(playback), base)) fail(`mesh ${mesh}: back at the base level, the data differs from the base`);
  for (const level of m.levels) {
    if (playback.trianglesAt(level.splits) !== level.triangles) fail(`mesh ${mesh}: level table entry at ${level.splits} splits`);
    if (playback.levelErrorAt(level.splits) !== level.error) fail(`mesh ${mesh}: measured error at ${level.splits} splits`);
  }
  for (const e of mine)
    if (Math.abs(playback.levelErrorAt(e.splits) - e.error) > 1e-5 * e.error + 1e-9)
      fail(`mesh ${mesh}: measured error at ${e.splits} splits is ${playback.levelErrorAt(e.splits)}, C++ ${e.error}`);
  if (playback.errorAt(m.splitCount) !== 0) fail(`mesh ${mesh}: the full mesh's error is not 0`);
  if (playback.splitsForTriangles(m.triangleCount) !== m.splitCount) fail(`mesh ${mesh}: splitsForTriangles(all)`);
  console.log(`mesh ${mesh} '${m.name}': ${m.vertexCount} vertices, ${m.triangleCount} triangles, ${m.materialCount} materials, ` +
              `${m.splitCount} splits, ${mine.length} levels compared in both directions`);
}

// Cut streams: never an exception, meshes only as far as the complete chunks, fewer splits.
const full = stream.meshes.map((m) => m.splitCount);
for (const fraction of [0.001, 0.01, 0.1, 0.37, 0.5, 0.99]) {
  const cut = Math.floor(bytes.length * fraction);
  try {
    const part = parsePlod(bytes.subarray(0, cut));
    if (part.complete) fail(`cut at ${cut} bytes: complete`);
    part.meshes.forEach((m, k) => {
      if (m !== null && m.splitCount > full[k]) fail(`cut at ${cut}: more splits than the whole stream`);
      if (m !== null && m.hasBase) {
        const p = new PlodPlayback(m);
        p.setSplits(m.splitCount);
        if (p.triangleCount !== p.trianglesAt(m.splitCount)) fail(`cut at ${cut}: triangle count`);
      }
    });
  } catch (e) {
    fail(`cut at ${cut} bytes: ${e.message}`);
  }
}
// Fed in pieces (PlodReader, as the viewer reads a download): the same stream in the end, splits
// never going back, and a playback made as soon as a mesh's base arrived, kept at the finest
// level received, ends on the full mesh byte for byte.
for (const pieceSize of [1, 7, 1000, 4096, 65537]) {
  if (pieceSize === 1 && bytes.length > 300000) continue;  // a byte at a time only for small streams
  const reader = new PlodReader();
  const followers = [];
  let last = stream.meshes.map(() => 0);
  for (let at = 0; at < bytes.length; at += pieceSize) {
    reader.feed(bytes.subarray(at, Math.min(bytes.length, at + pieceSize)));
    reader.result.meshes.forEach((m, k) => {
      if (!m) return;
      if (m.splitCount < last[k]) fail(`pieces of ${pieceSize}: mesh ${k} went back`);
      last[k] = m.splitCount;
      if (m.hasBase && !followers[k]) followers[k] = new PlodPlayback(m);
      if (followers[k]) followers[k].setSplits(m.splitCount);
    });
  }
  if (!reader.result.complete) fail(`pieces of ${pieceSize}: not complete`);
  stream.meshes.forEach((m, k) => {
    const whole = new PlodPlayback(m);
    whole.setSplits(m.splitCount);
    if (!followers[k] || !sameBytes(levelBytes(followers[k]), levelBytes(whole))) fail(`pieces of ${pieceSize}: mesh ${k} differs from the whole stream's`);
  });
  try {
    reader.feed(new Uint8Array([0]));
    fail(`pieces of ${pieceSize}: a byte after END was accepted`);
  } catch (e) {
    if (!(e instanceof PlodError)) fail(`pieces of ${pieceSize}: a byte after END gave ${e.message}`);
  }
}

// A flipped byte inside a chunk payload: a checksum error.
const corrupt = bytes.slice();
corrupt[Math.floor(bytes.length / 2)] ^= 0x40;
try {
  parsePlod(corrupt);
  fail('a flipped byte was not detected');
} catch (e) {
  if (!(e instanceof PlodError)) fail(`a flipped byte gave: ${e.message}`);
}

// The header edited (checksum fixed): a version 1 or 2 stream is named, with how to bake it again; a
// header whose largest uncompressed chunk is smaller than a chunk's declared size stops there.
const withHeader = (edit) => {
  const b = bytes.slice(), v = new DataView(b.buffer);
  edit(v);
  v.setUint32(44, crc32(b.subarray(0, 44)), true);
  return b;
};
const refusals = [
  [withHeader((v) => v.setUint16(4, 1, true)), 'a version 1 .plod stream', 'poselod bake IN.glb -o OUT.glb --stream OUT.plod'],
  [withHeader((v) => v.setUint16(4, 2, true)), 'a version 2 .plod stream', 'poselod bake IN.glb -o OUT.glb --stream OUT.plod'],
  [withHeader((v) => v.setUint16(4, 4, true)), 'unsupported .plod version 4', 'version 4'],
  [withHeader((v) => v.setUint32(32, 8, true)), "more than the header's largest chunk (8)", 'declares'],
  [withHeader((v) => v.setUint32(40, 1, true)), 'reserved header words', 'not 0'],
];
for (const [b, a, c] of refusals) {
  try {
    parsePlod(b);
    fail(`accepted: ${a}`);
  } catch (e) {
    if (!(e instanceof PlodError) || !e.message.includes(a) || !e.message.includes(c)) fail(`expected "${a}", got: ${e.message}`);
  }
}

if (failures > 0 || compared === 0) {
  console.error(`${failures} failures`);
  process.exit(1);
}
console.log(`${compared} levels match the C++ playback`);

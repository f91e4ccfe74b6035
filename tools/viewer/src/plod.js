// SPDX-License-Identifier: MIT
// The `.plod` progressive stream (runtime/docs/plod_format.md) in JavaScript: a reader and a
// playback, for the viewer page and for scripts (no three.js, no DOM; runs in browsers and Node).
//
// PlodReader takes a stream's bytes as they arrive, in pieces of any size; parsePlod(bytes) reads a
// whole or a truncated stream (ArrayBuffer or Uint8Array) at once. Both check the header and every
// chunk's CRC-32, size and counts the way PlodDecoder does, decompress each payload (a zstd frame,
// with fzstd) only after checking that its size is declared and within the header's largest, and
// check every split's indices and slots before the split is kept, so a PlodPlayback never reads or
// writes outside its arrays. (One difference: a frame followed by a skippable zstd frame is read
// here and refused by PlodDecoder; neither is ever written.) A
// truncated stream gives the meshes as far as the last complete chunk (`complete: false`);
// anything corrupt throws PlodError naming the chunk and the problem.
//
// PlodPlayback(mesh) holds one mesh's current level: an index buffer (material regions, as in
// ProgressivePlayback), vertex floats, joints and weights for all vertices. setSplits(n) moves
// there split by split, forwards by applying the splits' edits and backwards by undoing them with
// the coarse values recorded when they were applied (the same reconstruction the C++ decoder
// makes). Work is proportional to the splits crossed. Not thread-safe; one playback per mesh.

import { decompress } from 'fzstd';
import { CornerRings, Planes, Section, decodeError, decodeVertex, decodeWeight, finishVertexCode, kErrorStart,
         kTriangleExplicit, unzigzag16, unzigzag32 } from './plod_codec.js';

export class PlodError extends Error {
  constructor(message) {
    super(message);
    this.name = 'PlodError';
  }
}

const kMaxMeshes = 1024, kMaxSkins = 1024, kMaxJoints = 65536, kMaxString = 4096, kMaxCount = 2 ** 28;
const kAllMeshes = 0xffffffff;
export const ChunkType = Object.freeze({ SKINS: 1, MESH: 2, LEVELS: 3, BASE: 4, SPLITS: 5, END: 6 });
export const AttributeKind = Object.freeze({ GENERIC: 0, NORMAL: 1, TANGENT: 2, DISCRETE: 3 });

let crcTable = null;
// CRC-32 (IEEE, reflected 0xEDB88320, the zlib one) of a Uint8Array.
export function crc32(bytes) {
  if (crcTable === null) {
    crcTable = new Uint32Array(256);
    for (let i = 0; i < 256; ++i) {
      let c = i;
      for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[i] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; ++i) c = crcTable[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

const align4 = (n) => (n + 3) & ~3;
const textDecoder = new TextDecoder('utf-8');

// Little-endian reads inside one chunk payload; any read past its end throws.
class Reader {
  constructor(bytes, what) {
    this.bytes = bytes;
    this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    this.pos = 0;
    this.what = what;
  }
  need(n) {
    if (n > this.bytes.length - this.pos) throw new PlodError(`${this.what}: too short`);
  }
  u32() {
    this.need(4);
    const v = this.view.getUint32(this.pos, true);
    this.pos += 4;
    return v;
  }
  i32() {
    this.need(4);
    const v = this.view.getInt32(this.pos, true);
    this.pos += 4;
    return v;
  }
  string() {
    const n = this.u32();
    if (n > kMaxString) throw new PlodError(`${this.what}: string too long`);
    this.need(align4(n));
    const s = textDecoder.decode(this.bytes.subarray(this.pos, this.pos + n));
    this.pos += align4(n);
    return s;
  }
  // count u32 / f32 / u16 values into `out` at element `at` (u16 arrays padded to 4 bytes).
  words(out, at, count) {
    if (count > kMaxCount) throw new PlodError(`${this.what}: count out of range`);
    this.need(count * 4);
    const getter = out instanceof Float32Array ? 'getFloat32' : 'getUint32';
    for (let i = 0; i < count; ++i) out[at + i] = this.view[getter](this.pos + i * 4, true);
    this.pos += count * 4;
  }
  halves(out, at, count) {
    if (count > kMaxCount) throw new PlodError(`${this.what}: count out of range`);
    this.need(align4(count * 2));
    for (let i = 0; i < count; ++i) out[at + i] = this.view.getUint16(this.pos + i * 2, true);
    this.pos += align4(count * 2);
  }
  end() {
    if (this.pos !== this.bytes.length) throw new PlodError(`${this.what}: longer than its fields`);
  }
}

function allFinite(a, begin = 0, end = a.length) {
  for (let i = begin; i < end; ++i) if (!Number.isFinite(a[i])) return false;
  return true;
}

// The regions' material of a global triangle slot.
function materialOfSlot(offsets, slot) {
  let lo = 0, hi = offsets.length - 2;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (offsets[mid] <= slot) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

function readMesh(r, skins) {
  const m = { name: r.string(), node: r.string(), skin: r.i32() };
  m.vertexCount = r.u32();
  m.baseVertexCount = r.u32();
  m.triangleCount = r.u32();
  m.materialCount = r.u32();
  m.declaredSplitCount = r.u32();
  m.floatStride = r.u32();
  m.influenceCount = r.u32();
  m.jointCount = r.u32();
  const attributes = r.u32();
  if (attributes > 64) throw new PlodError(`${r.what}: bad attribute count`);
  m.attributes = [];
  let stride = 3;
  for (let a = 0; a < attributes; ++a) {
    const name = r.string();
    const packed = r.u32();
    const kind = packed & 0xff, components = (packed >>> 8) & 0xff;
    if (kind > 3 || components < 1 || components > 4) throw new PlodError(`${r.what}: bad attribute '${name}'`);
    m.attributes.push({ name, kind, componentCount: components, offset: stride });
    stride += components;
  }
  if (m.materialCount < 1 || m.materialCount > 256 || m.floatStride !== stride ||
      ![0, 4, 8].includes(m.influenceCount) || m.baseVertexCount > m.vertexCount || m.vertexCount > kMaxCount ||
      m.triangleCount > kMaxCount || m.declaredSplitCount > kMaxCount || m.skin < -1 || m.skin >= skins.length ||
      m.jointCount > kMaxJoints || (m.influenceCount > 0 && m.jointCount === 0) ||
      (m.skin >= 0 && m.jointCount > skins[m.skin].joints.length))
    throw new PlodError(`${r.what}: mesh counts out of range`);
  m.materialOffsets = new Uint32Array(m.materialCount + 1);
  r.words(m.materialOffsets, 0, m.materialCount + 1);
  if (m.materialOffsets[0] !== 0 || m.materialOffsets[m.materialCount] !== m.triangleCount)
    throw new PlodError(`${r.what}: bad material offsets`);
  for (let k = 0; k < m.materialCount; ++k)
    if (m.materialOffsets[k] > m.materialOffsets[k + 1]) throw new PlodError(`${r.what}: bad material offsets`);
  m.addedTriangles = r.u32();
  m.corners = r.u32();
  m.updates = r.u32();
  if (m.addedTriangles > m.triangleCount || m.corners > kMaxCount || m.updates > kMaxCount)
    throw new PlodError(`${r.what}: bad split totals`);
  // World units per model unit, and the bounding sphere over the sampled poses (centre, radius).
  const extra = new Float32Array(5);
  r.words(extra, 0, 5);
  if (!(extra[0] > 0) || !allFinite(extra) || !(extra[4] >= 0)) throw new PlodError(`${r.what}: bad world scale or bounding sphere`);
  m.worldScale = extra[0];
  m.boundsCenter = [extra[1], extra[2], extra[3]];
  m.boundsRadius = extra[4];
  // Version 3: the quantization error and the vertex code.
  const q = new Float32Array(1);
  r.words(q, 0, 1);
  m.quantizationError = q[0];
  const code = { positionBits: r.u32(), weightBits: r.u32(), origin: [0, 0, 0], step: 0, attributes: [] };
  const f = new Float32Array(4);
  r.words(f, 0, 4);
  code.origin = [f[0], f[1], f[2]];
  code.step = f[3];
  for (const a of m.attributes) {
    const packed = r.u32();
    if ((packed & 0xff) > 3 || packed >>> 16 !== 0) throw new PlodError(`${r.what}: bad attribute code`);
    const c = { encoding: packed & 0xff, bits: (packed >>> 8) & 0xff, components: a.componentCount, lo: [], step: [] };
    if (c.encoding === 0) {
      const g = new Float32Array(2 * c.components);
      r.words(g, 0, 2 * c.components);
      for (let k = 0; k < c.components; ++k) c.lo.push(g[2 * k]), c.step.push(g[2 * k + 1]);
    }
    code.attributes.push(c);
  }
  if (!(m.quantizationError >= 0) || !Number.isFinite(m.quantizationError) || finishVertexCode(code) === null ||
      code.floatStride !== m.floatStride)
    throw new PlodError(`${r.what}: bad vertex code`);
  m.vertexCode = code;
  r.end();
  const n = m.declaredSplitCount, slots = m.influenceCount, added = m.vertexCount - m.baseVertexCount;
  Object.assign(m, {
    levels: [],
    splitCount: 0,  // splits received so far
    baseTriangleCounts: new Uint32Array(m.materialCount),
    baseIndices: null,
    hasBase: false,
    vertexFloats: new Float32Array(m.vertexCount * stride),
    vertexJoints: new Uint16Array(m.vertexCount * slots),
    vertexWeights: new Float32Array(m.vertexCount * slots),
    splitVertexOffsets: new Uint32Array(n + 1),
    splitTriangleOffsets: new Uint32Array(n + 1),
    splitCornerOffsets: new Uint32Array(n + 1),
    splitUpdateOffsets: new Uint32Array(n + 1),
    vertexParent: new Uint32Array(added),
    addedTriangleSlots: new Uint32Array(m.addedTriangles),
    addedTriangleIndices: new Uint32Array(m.addedTriangles * 3),
    cornerIndex: new Uint32Array(m.corners),
    cornerFine: new Uint32Array(m.corners),
    updateVertex: new Uint32Array(m.updates),
    updateFineFloats: new Float32Array(m.updates * stride),
    updateFineJoints: new Uint16Array(m.updates * slots),
    updateFineWeights: new Float32Array(m.updates * slots),
    splitError: new Float32Array(n),
    regionCounts: new Uint32Array(m.materialCount),  // triangles per material after the received splits
    // The reader's state at the finest level received: what the next split is predicted from.
    lanes: new Uint16Array(m.vertexCount * code.lanes),
    curJoints: new Uint16Array(m.vertexCount * slots),
    curWeights: new Uint16Array(m.vertexCount * slots),
    stateIndices: new Uint32Array(m.triangleCount * 3),
    rings: new CornerRings(m.vertexCount, m.triangleCount * 3),
  });
  return m;
}

// Vertex v's lanes as residuals against those of `pred` (-1: against 0), decoded into floats[o..];
// false if a lane is out of range.
function readVertex(planes, m, v, pred, floats, o) {
  const n = m.vertexCode.lanes, lanes = m.lanes;
  for (let k = 0; k < n; ++k) lanes[v * n + k] = unzigzag16(planes.u16(), pred < 0 ? 0 : lanes[pred * n + k]);
  return decodeVertex(m.vertexCode, lanes, v * n, floats, o);
}

// Vertex v's influences as differences from `pred`'s (-1: from 0); joints below the skin's,
// weights summing to 2^weightBits - 1 (else false).
function readInfluences(js, ws, m, v, pred, joints, weights, o) {
  const slots = m.influenceCount, wide = m.jointCount > 256, w16 = m.vertexCode.weightBits > 8;
  const total = 2 ** m.vertexCode.weightBits - 1;
  let sum = 0;
  for (let k = 0; k < slots; ++k) {
    const pj = pred < 0 ? 0 : m.curJoints[pred * slots + k], pw = pred < 0 ? 0 : m.curWeights[pred * slots + k];
    const j = wide ? (js.u16() + pj) & 0xffff : (js.u8() + pj) & 0xff;
    const w = w16 ? (ws.u16() + pw) & 0xffff : (ws.u8() + pw) & 0xff;
    if (j >= m.jointCount) return false;
    m.curJoints[v * slots + k] = j;
    m.curWeights[v * slots + k] = w;
    joints[o + k] = j;
    weights[o + k] = decodeWeight(w, total);
    sum += w;
  }
  return sum === total;
}

// The next section of a payload: its u32 byte length, then its bytes.
function section(r) {
  const n = r.u32();
  r.need(n);
  const bytes = r.bytes.subarray(r.pos, r.pos + n);
  r.pos += n;
  return bytes;
}

function readLevels(r, m) {
  const count = r.u32();
  if (count > 65536) throw new PlodError(`${r.what}: bad level table`);
  const levels = [];
  for (let k = 0; k < count; ++k) {
    const splits = r.u32(), triangles = r.u32();
    r.need(4);
    const error = r.view.getFloat32(r.pos, true);
    r.pos += 4;
    if (splits > m.declaredSplitCount || triangles > m.triangleCount || !Number.isFinite(error) || error < 0 ||
        (k > 0 && (splits <= levels[k - 1].splits || error > levels[k - 1].error)))
      throw new PlodError(`${r.what}: bad level table entry ${k}`);
    levels.push({ splits, triangles, error });
  }
  r.end();
  m.levels = levels;
}

function readBase(r, m) {
  r.words(m.baseTriangleCounts, 0, m.materialCount);
  let triangles = 0;
  for (let k = 0; k < m.materialCount; ++k) {
    if (m.baseTriangleCounts[k] > m.materialOffsets[k + 1] - m.materialOffsets[k])
      throw new PlodError(`${r.what}: bad base triangle count`);
    triangles += m.baseTriangleCounts[k];
  }
  if (triangles + m.addedTriangles !== m.triangleCount) throw new PlodError(`${r.what}: triangle totals disagree`);
  const tooShort = () => { throw new PlodError(`${r.what}: base sections do not match the base mesh`); };
  const indices = new Section(section(r), tooShort), records = new Planes(section(r), tooShort);
  const joints = new Section(section(r), tooShort), weights = new Section(section(r), tooShort);
  r.end();
  const bv = m.baseVertexCount, slots = m.influenceCount, stride = m.floatStride;
  m.baseIndices = new Uint32Array(triangles * 3);
  let last = 0;
  for (let k = 0; k < triangles * 3; ++k) m.baseIndices[k] = last = (last + unzigzag32(indices.varint())) >>> 0;
  for (let v = 0; v < bv; ++v)
    if (!readVertex(records, m, v, v > 0 ? v - 1 : -1, m.vertexFloats, v * stride) ||
        (slots && !readInfluences(joints, weights, m, v, -1, m.vertexJoints, m.vertexWeights, v * slots)))
      throw new PlodError(`${r.what}: bad base vertex ${v}`);
  if (!indices.done() || !records.done() || !joints.done() || !weights.done()) tooShort();
  for (const i of m.baseIndices) if (i >= bv) throw new PlodError(`${r.what}: base index past the base vertices`);
  let t = 0;
  for (let k = 0; k < m.materialCount; ++k)
    for (let j = 0; j < m.baseTriangleCounts[k]; ++j, ++t)
      for (let c = 0; c < 3; ++c) {
        const corner = (m.materialOffsets[k] + j) * 3 + c;
        m.stateIndices[corner] = m.baseIndices[t * 3 + c];
        m.rings.add(m.baseIndices[t * 3 + c], corner);
      }
  m.regionCounts.set(m.baseTriangleCounts);
  m.hasBase = true;
}

function readSplits(r, m) {
  const first = r.u32(), count = r.u32();
  if (first !== m.splitCount || count === 0 || count > m.declaredSplitCount - first)
    throw new PlodError(`${r.what}: splits out of order`);
  const short = () => { throw new PlodError(`${r.what}: sections do not match the splits`); };
  const sec = () => new Section(section(r), short), planes = () => new Planes(section(r), short);
  const countsS = sec(), parentsS = sec(), recordsS = planes(), jointsS = sec(), weightsS = sec(), materialsS = sec();
  const trianglesS = sec(), triangleRefsS = sec(), cornersS = sec(), updateVerticesS = sec(), updateRecordsS = planes();
  const updateJointsS = sec(), updateWeightsS = sec(), errorsS = sec();
  r.end();
  const stride = m.floatStride, slots = m.influenceCount, bv = m.baseVertexCount;
  // Per-split counts become the CSR offsets.
  for (let s = first; s < first + count; ++s) {
    m.splitVertexOffsets[s + 1] = m.splitVertexOffsets[s] + countsS.varint();
    m.splitTriangleOffsets[s + 1] = m.splitTriangleOffsets[s] + countsS.varint();
    m.splitCornerOffsets[s + 1] = m.splitCornerOffsets[s] + countsS.varint();
    m.splitUpdateOffsets[s + 1] = m.splitUpdateOffsets[s] + countsS.varint();
    if (m.splitVertexOffsets[s + 1] > m.vertexCount - bv || m.splitTriangleOffsets[s + 1] > m.addedTriangles ||
        m.splitCornerOffsets[s + 1] > m.corners || m.splitUpdateOffsets[s + 1] > m.updates)
      throw new PlodError(`${r.what}: splits add more than the mesh declares`);
  }
  const e = first + count;
  const counts = m.regionCounts.slice();
  const triangleCorners = m.triangleCount * 3;
  const bad = (s, what) => { throw new PlodError(`${r.what}: split ${s}: ${what}`); };
  let error = kErrorStart;
  // Each split applied, in playback's order, to the finest level so far (as PlodDecoder does).
  for (let s = first; s < e; ++s) {
    const v0 = m.splitVertexOffsets[s], v1 = m.splitVertexOffsets[s + 1];
    const firstNew = bv + v0, endVertex = bv + v1;
    for (let k = v0; k < v1; ++k) {
      const vert = bv + k, back = parentsS.varint();
      if (back === 0 || back > vert || vert - back >= firstNew) bad(s, 'bad vertex parent');
      const parent = vert - back;
      m.vertexParent[k] = parent;
      if (!readVertex(recordsS, m, vert, parent, m.vertexFloats, vert * stride)) bad(s, 'bad vertex data');
      if (slots && !readInfluences(jointsS, weightsS, m, vert, parent, m.vertexJoints, m.vertexWeights, vert * slots)) bad(s, 'bad influences');
    }
    for (let k = m.splitTriangleOffsets[s]; k < m.splitTriangleOffsets[s + 1]; ++k) {
      const mat = m.materialCount > 1 ? materialsS.u8() : 0;
      if (mat >= m.materialCount) bad(s, 'bad triangle material');
      const slot = m.materialOffsets[mat] + counts[mat];
      if (slot >= m.materialOffsets[mat + 1]) bad(s, 'more triangles than the material holds');
      ++counts[mat];
      m.addedTriangleSlots[k] = slot;
      const form = trianglesS.u8(), t = k * 3, tri = m.addedTriangleIndices;
      if (form < kTriangleExplicit) {
        const cn = form >> 1, cp = (cn + 1 + (form & 1)) % 3, co = 3 - cn - cp;
        const offset = triangleRefsS.varint(), ref = triangleRefsS.varint();
        if (offset >= v1 - v0) bad(s, "triangle's new vertex out of range");
        tri[t + cn] = firstNew + offset;
        tri[t + cp] = m.vertexParent[v0 + offset];
        const corner = m.rings.at(tri[t + cp], Math.floor(ref / 2));
        if (corner < 0) bad(s, "triangle's third vertex past its ring");
        tri[t + co] = m.stateIndices[Math.floor(corner / 3) * 3 + ((corner % 3) + 1 + (ref % 2)) % 3];
      } else {
        if (form !== kTriangleExplicit) bad(s, 'bad triangle form');
        for (let c = 0; c < 3; ++c) {
          tri[t + c] = (firstNew + unzigzag32(triangleRefsS.varint())) >>> 0;
          if (tri[t + c] >= endVertex) bad(s, 'triangle index out of range');
        }
      }
      for (let c = 0; c < 3; ++c) {
        m.stateIndices[slot * 3 + c] = tri[t + c];
        m.rings.add(tri[t + c], slot * 3 + c);
      }
    }
    for (let k = m.splitCornerOffsets[s]; k < m.splitCornerOffsets[s + 1]; ++k) {
      const fine = (firstNew + unzigzag32(cornersS.varint())) >>> 0, place = cornersS.varint();
      if (fine >= endVertex) bad(s, "corner's vertex out of range");
      let corner;
      if (place > 0) {
        if (fine < bv) bad(s, "corner named in the ring of a base vertex's parent");
        corner = m.rings.at(m.vertexParent[fine - bv], place - 1);
        if (corner < 0) bad(s, "corner's place past its ring");
      } else {
        corner = cornersS.varint();
        if (corner >= triangleCorners) bad(s, 'corner out of range');
        const slot = Math.floor(corner / 3), mat = materialOfSlot(m.materialOffsets, slot);
        if (slot >= m.materialOffsets[mat] + counts[mat]) bad(s, 'corner of a triangle not drawn');
      }
      m.cornerIndex[k] = corner;
      m.cornerFine[k] = fine;
      m.rings.remove(m.stateIndices[corner], corner);
      m.stateIndices[corner] = fine;
      m.rings.add(fine, corner);
    }
    const parent0 = v1 > v0 ? m.vertexParent[v0] : -1;
    for (let k = m.splitUpdateOffsets[s]; k < m.splitUpdateOffsets[s + 1]; ++k) {
      const which = updateVerticesS.varint();
      if (which === 0 && parent0 < 0) bad(s, 'bad updated vertex');
      const w = which === 0 ? parent0 : (firstNew + unzigzag32(which - 1)) >>> 0;
      if (w >= endVertex) bad(s, 'updated vertex out of range');
      m.updateVertex[k] = w;
      if (!readVertex(updateRecordsS, m, w, w, m.updateFineFloats, k * stride)) bad(s, 'bad update data');
      if (slots && !readInfluences(updateJointsS, updateWeightsS, m, w, w, m.updateFineJoints, m.updateFineWeights, k * slots))
        bad(s, 'bad update influences');
    }
    const drop = errorsS.varint();
    if (drop > error) bad(s, 'bad error');
    error -= drop;
    m.splitError[s] = decodeError(error);
  }
  for (const x of [countsS, parentsS, recordsS, jointsS, weightsS, materialsS, trianglesS, triangleRefsS, cornersS, updateVerticesS,
                   updateRecordsS, updateJointsS, updateWeightsS, errorsS])
    if (!x.done()) short();
  m.regionCounts = counts;
  m.splitCount = e;
}

// Reads a stream as its bytes arrive: feed() takes pieces of any size and reads every chunk that
// is complete; `result` ({ version, flags, skins, meshes, complete, bytes, totalBytes, chunks,
// chunkCount }) holds what arrived so far, its meshes refined chunk by chunk (a PlodPlayback made
// before sees the new splits). A corrupt stream throws PlodError, and the reader keeps that error.
export class PlodReader {
  constructor() {
    this.pending = new Uint8Array(0);  // bytes received and not read yet
    this.header = null;
    this.error = null;
    this.result = { version: 0, flags: 0, skins: [], meshes: [], complete: false, bytes: 0, totalBytes: 0, chunks: 0, chunkCount: 0 };
  }

  // Returns the number of chunks the piece completed.
  feed(input) {
    if (this.error) throw this.error;
    try {
      return this.read(input instanceof Uint8Array ? input : new Uint8Array(input));
    } catch (e) {
      this.error = e;
      throw e;
    }
  }

  read(piece) {
    const result = this.result;
    if (piece.length > 0 && result.complete) throw new PlodError('bytes after the END chunk');
    result.bytes += piece.length;
    let bytes = piece;
    if (this.pending.length > 0) {
      bytes = new Uint8Array(this.pending.length + piece.length);
      bytes.set(this.pending);
      bytes.set(piece, this.pending.length);
    }
    if (this.header === null) {
      if (bytes.length >= 4 && textDecoder.decode(bytes.subarray(0, 4)) !== 'PLOD') throw new PlodError('not a .plod stream (bad magic)');
      if (bytes.length < 48) {
        this.pending = bytes.slice();
        return 0;
      }
      this.readHeader(bytes.subarray(0, 48));
      bytes = bytes.subarray(48);
    }
    const { meshCount, skinCount, chunkCount, maxChunk, total } = this.header;
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    let pos = 0, read = 0;
    while (pos + 16 <= bytes.length) {
      const type = view.getUint32(pos, true), mesh = view.getUint32(pos + 4, true);
      const size = view.getUint32(pos + 8, true), crc = view.getUint32(pos + 12, true);
      const what = `chunk ${result.chunks + 1}`;
      if (size > maxChunk) throw new PlodError(`${what}: larger than the header's max_chunk_bytes`);
      if (pos + 16 + align4(size) > bytes.length) break;  // not all here yet
      const payload = bytes.subarray(pos + 16, pos + 16 + size);
      if (++result.chunks > chunkCount) throw new PlodError('more chunks than the header declares');
      if (crc32(payload) !== crc) throw new PlodError(`${what}: checksum mismatch`);
      for (let k = pos + 16 + size; k < pos + 16 + align4(size); ++k) if (bytes[k] !== 0) throw new PlodError(`${what}: nonzero padding`);
      if (type < ChunkType.SKINS || type > ChunkType.END) throw new PlodError(`${what}: unknown type ${type}`);
      const fileLevel = type === ChunkType.SKINS || type === ChunkType.END;
      if (fileLevel ? mesh !== kAllMeshes : mesh >= meshCount) throw new PlodError(`${what}: bad mesh index`);
      if ((result.chunks === 1) !== (type === ChunkType.SKINS)) throw new PlodError('the SKINS chunk must come first, and only once');
      let body = payload;  // every payload but END's: its size, then one zstd frame of that size
      if (type !== ChunkType.END) {
        if (size < 4) throw new PlodError(`${what}: no compressed payload`);
        const raw = view.getUint32(pos + 16, true);
        if (raw > this.header.maxRaw)
          throw new PlodError(`${what}: declares ${raw} bytes uncompressed, more than the header's largest chunk (${this.header.maxRaw})`);
        if (frameContentSize(payload.subarray(4)) !== raw)
          throw new PlodError(`${what}: the compressed payload is not one zstd frame of its declared size`);
        try {
          body = decompress(payload.subarray(4));
        } catch (e) {
          throw new PlodError(`${what}: the compressed payload does not decompress`);
        }
        if (body.length !== raw) throw new PlodError(`${what}: the compressed payload is not one zstd frame of its declared size`);
      } else if (size !== 0) {
        throw new PlodError(`${what}: the END chunk has a payload`);
      }
      const r = new Reader(body, what);
      const m = fileLevel ? null : result.meshes[mesh];
      switch (type) {
        case ChunkType.SKINS:
          for (let s = 0; s < skinCount; ++s) {
            const joints = r.u32();
            if (joints > kMaxJoints) throw new PlodError(`${what}: bad skin joint count`);
            const names = [];
            for (let j = 0; j < joints; ++j) names.push(r.string());
            const inverseBind = new Float32Array(joints * 16);
            r.words(inverseBind, 0, joints * 16);
            if (!allFinite(inverseBind)) throw new PlodError(`${what}: bad inverse bind matrices`);
            result.skins.push({ joints: names, inverseBind });
          }
          r.end();
          break;
        case ChunkType.MESH:
          if (m !== null) throw new PlodError(`${what}: second MESH chunk for a mesh`);
          result.meshes[mesh] = readMesh(r, result.skins);
          break;
        case ChunkType.LEVELS:
          if (m === null || m.levelsRead) throw new PlodError(`${what}: LEVELS chunk out of order`);
          readLevels(r, m);
          m.levelsRead = true;
          break;
        case ChunkType.BASE:
          if (m === null || m.hasBase) throw new PlodError(`${what}: BASE chunk out of order`);
          readBase(r, m);
          break;
        case ChunkType.SPLITS:
          if (m === null || !m.hasBase) throw new PlodError(`${what}: SPLITS chunk before the mesh's base`);
          readSplits(r, m);
          break;
        case ChunkType.END:
          if (result.chunks !== chunkCount) throw new PlodError('END before all declared chunks');
          if (result.bytes - (bytes.length - pos - 16 - align4(size)) !== total) throw new PlodError("stream size differs from the header's total_bytes");
          result.complete = true;
          break;
      }
      pos += 16 + align4(size);
      ++read;
      if (result.complete && pos < bytes.length) throw new PlodError('bytes after the END chunk');
    }
    this.pending = bytes.slice(pos);
    return read;
  }

  readHeader(h) {
    const view = new DataView(h.buffer, h.byteOffset, 48);
    if (crc32(h.subarray(0, 44)) !== view.getUint32(44, true)) throw new PlodError('header checksum mismatch');
    const version = view.getUint16(4, true), flags = view.getUint16(6, true);
    if (version === 1 || version === 2)
      throw new PlodError(`a version ${version} .plod stream, which this reader no longer reads (version 3 quantizes and ` +
                          'compresses its chunks): bake it again with this poselod (poselod bake IN.glb -o OUT.glb --stream OUT.plod)');
    if (version !== 3) throw new PlodError(`unsupported .plod version ${version}`);
    if (view.getUint32(8, true) !== 48) throw new PlodError('bad header size');
    const header = {
      meshCount: view.getUint32(12, true), skinCount: view.getUint32(16, true), chunkCount: view.getUint32(20, true),
      maxChunk: view.getUint32(24, true), total: view.getUint32(28, true), maxRaw: view.getUint32(32, true),
    };
    if (header.meshCount > kMaxMeshes || header.skinCount > kMaxSkins || header.maxChunk > 2 ** 30 || header.maxRaw > 2 ** 30)
      throw new PlodError('header counts out of range');
    if (view.getUint32(36, true) !== 0 || view.getUint32(40, true) !== 0) throw new PlodError('reserved header words are not 0');
    this.header = header;
    Object.assign(this.result, { version, flags, meshes: new Array(header.meshCount).fill(null), totalBytes: header.total,
                                 chunkCount: header.chunkCount });
  }
}

// The content size a zstd frame's header declares (RFC 8878, 3.1.1.1), or -1 if the frame has none
// or is not a zstd frame.
function frameContentSize(f) {
  if (f.length < 6 || f[0] !== 0x28 || f[1] !== 0xb5 || f[2] !== 0x2f || f[3] !== 0xfd) return -1;
  const d = f[4], fcsFlag = d >> 6, single = (d >> 5) & 1, dictFlag = d & 3;
  let at = 5 + (single ? 0 : 1) + [0, 1, 2, 4][dictFlag];
  const n = fcsFlag === 0 ? (single ? 1 : 0) : [0, 2, 4, 8][fcsFlag];
  if (n === 0 || at + n > f.length) return -1;
  let v = 0;
  for (let k = n - 1; k >= 0; --k) v = v * 256 + f[at + k];
  return n === 2 ? v + 256 : v;
}

// Reads a whole or a cut stream at once (see PlodReader).
export function parsePlod(input) {
  const reader = new PlodReader();
  reader.feed(input);
  return reader.result;
}

// One mesh's level, played split by split (see the top of the file).
export class PlodPlayback {
  constructor(mesh) {
    if (!mesh || !mesh.hasBase) throw new PlodError('a mesh needs its MESH and BASE chunks before it can be played');
    this.mesh = mesh;
    const m = mesh;
    this.indices = new Uint32Array(m.triangleCount * 3);
    this.floats = m.vertexFloats.slice();
    this.joints = m.vertexJoints.slice();
    this.weights = m.vertexWeights.slice();
    this.counts = new Uint32Array(m.materialCount);
    let src = 0;
    for (let k = 0; k < m.materialCount; ++k) {
      const n = m.baseTriangleCounts[k] * 3;
      this.indices.set(m.baseIndices.subarray(src, src + n), m.materialOffsets[k] * 3);
      this.counts[k] = m.baseTriangleCounts[k];
      src += n;
    }
    // Coarse values, recorded as each split is applied (the level before it is unique).
    this.cornerCoarse = new Uint32Array(m.corners);
    this.updateCoarseFloats = new Float32Array(m.updates * m.floatStride);
    this.updateCoarseJoints = new Uint16Array(m.updates * m.influenceCount);
    this.updateCoarseWeights = new Float32Array(m.updates * m.influenceCount);
    this.splits = 0;
    this.triangles = m.baseIndices.length / 3;
  }

  get splitCount() { return this.mesh.splitCount; }  // splits received
  get vertexCount() { return this.mesh.baseVertexCount + this.mesh.splitVertexOffsets[this.splits]; }
  get triangleCount() { return this.triangles; }
  materialTriangleCount(material) { return this.counts[material]; }

  trianglesAt(splits) {
    const m = this.mesh;
    return m.baseIndices.length / 3 + m.splitTriangleOffsets[Math.min(splits, m.splitCount)];
  }
  // The collapse error of the level (split_error, model units; what splits_for_error uses): 0 at
  // full detail, unknown (NaN) at the last split received of a stream not yet complete.
  errorAt(splits) {
    const m = this.mesh;
    if (splits < m.splitCount) return m.splitError[splits];
    return m.splitCount === m.declaredSplitCount ? 0 : NaN;
  }
  // The pose-aware error of the level measured at bake (model units), interpolated linearly in
  // the mesh's LEVELS table as error_for_splits does (lod_select.h); null without a table.
  levelErrorAt(splits) {
    const t = this.mesh.levels, n = t.length;
    if (n === 0) return null;
    if (splits <= t[0].splits) return t[0].error;
    if (splits >= t[n - 1].splits) return t[n - 1].error;
    let lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (t[mid].splits < splits) lo = mid;
      else hi = mid;
    }
    const f = (splits - t[lo].splits) / (t[hi].splits - t[lo].splits);
    return t[lo].error + f * (t[hi].error - t[lo].error);
  }

  // Fewest splits whose measured error (levelErrorAt) is at most `allowed`: the level an engine
  // draws for that error budget (select_splits without hysteresis).
  splitsForLevelError(allowed) {
    if (this.mesh.levels.length === 0) return this.mesh.splitCount;
    let lo = 0, hi = this.mesh.splitCount;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.levelErrorAt(mid) <= allowed) hi = mid;
      else lo = mid + 1;
    }
    return lo;
  }

  // Most splits whose level has at most `triangles` triangles.
  splitsForTriangles(triangles) {
    let lo = 0, hi = this.mesh.splitCount;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.trianglesAt(mid) <= triangles) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  setSplits(target) {
    target = Math.max(0, Math.min(Math.floor(target), this.mesh.splitCount));
    while (this.splits < target) this.apply(this.splits++);
    while (this.splits > target) this.undo(--this.splits);
  }

  apply(s) {
    const m = this.mesh, stride = m.floatStride, slots = m.influenceCount, bv = m.baseVertexCount;
    const v0 = bv + m.splitVertexOffsets[s], v1 = bv + m.splitVertexOffsets[s + 1];
    this.floats.set(m.vertexFloats.subarray(v0 * stride, v1 * stride), v0 * stride);
    if (slots) {
      this.joints.set(m.vertexJoints.subarray(v0 * slots, v1 * slots), v0 * slots);
      this.weights.set(m.vertexWeights.subarray(v0 * slots, v1 * slots), v0 * slots);
    }
    for (let k = m.splitTriangleOffsets[s]; k < m.splitTriangleOffsets[s + 1]; ++k) {
      const slot = m.addedTriangleSlots[k];
      this.indices.set(m.addedTriangleIndices.subarray(k * 3, k * 3 + 3), slot * 3);
      ++this.counts[m.materialCount === 1 ? 0 : materialOfSlot(m.materialOffsets, slot)];
      ++this.triangles;
    }
    for (let k = m.splitCornerOffsets[s]; k < m.splitCornerOffsets[s + 1]; ++k) {
      this.cornerCoarse[k] = this.indices[m.cornerIndex[k]];
      this.indices[m.cornerIndex[k]] = m.cornerFine[k];
    }
    for (let k = m.splitUpdateOffsets[s]; k < m.splitUpdateOffsets[s + 1]; ++k) {
      const v = m.updateVertex[k];
      this.updateCoarseFloats.set(this.floats.subarray(v * stride, (v + 1) * stride), k * stride);
      this.floats.set(m.updateFineFloats.subarray(k * stride, (k + 1) * stride), v * stride);
      if (slots) {
        this.updateCoarseJoints.set(this.joints.subarray(v * slots, (v + 1) * slots), k * slots);
        this.updateCoarseWeights.set(this.weights.subarray(v * slots, (v + 1) * slots), k * slots);
        this.joints.set(m.updateFineJoints.subarray(k * slots, (k + 1) * slots), v * slots);
        this.weights.set(m.updateFineWeights.subarray(k * slots, (k + 1) * slots), v * slots);
      }
    }
  }

  undo(s) {
    const m = this.mesh, stride = m.floatStride, slots = m.influenceCount;
    for (let k = m.splitUpdateOffsets[s + 1]; k-- > m.splitUpdateOffsets[s];) {
      const v = m.updateVertex[k];
      this.floats.set(this.updateCoarseFloats.subarray(k * stride, (k + 1) * stride), v * stride);
      if (slots) {
        this.joints.set(this.updateCoarseJoints.subarray(k * slots, (k + 1) * slots), v * slots);
        this.weights.set(this.updateCoarseWeights.subarray(k * slots, (k + 1) * slots), v * slots);
      }
    }
    for (let k = m.splitCornerOffsets[s + 1]; k-- > m.splitCornerOffsets[s];) this.indices[m.cornerIndex[k]] = this.cornerCoarse[k];
    for (let k = m.splitTriangleOffsets[s + 1]; k-- > m.splitTriangleOffsets[s];) {
      --this.counts[m.materialCount === 1 ? 0 : materialOfSlot(m.materialOffsets, m.addedTriangleSlots[k])];
      --this.triangles;
    }
  }

  // The current level's triangles as one packed index array, material by material.
  packedIndices() {
    const out = new Uint32Array(this.triangles * 3);
    let at = 0;
    for (let k = 0; k < this.mesh.materialCount; ++k) {
      const begin = this.mesh.materialOffsets[k] * 3, n = this.counts[k] * 3;
      out.set(this.indices.subarray(begin, begin + n), at);
      at += n;
    }
    return out;
  }
}

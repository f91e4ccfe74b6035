// SPDX-License-Identifier: MIT
// How a `.plod` stream (version 3) stores vertex data and small integers: the JavaScript side of
// runtime/include/poselod/playback/impl/plod_codec.h, decoding to the same floats bit for bit
// (every value computed in double, as the C++ code does, and rounded once with Math.fround).

export const Encoding = Object.freeze({ GRID: 0, OCTAHEDRAL: 1, OCTAHEDRAL_SIGN: 2, RAW: 3 });
export const kRingPlaces = 256;
export const kTriangleExplicit = 6;
export const kErrorStart = 0x7f80;
const kNone = 0xffffffff;

const f32 = new Float32Array(1), u32 = new Uint32Array(f32.buffer);

// A vertex code read from a MESH chunk: { positionBits, weightBits, origin[3], step, attributes: [{ encoding,
// bits, components, lo[], step[] }] }. Returns null if a field is out of range, else the code
// with lanes, floatStride and laneMax filled in.
export function finishVertexCode(code) {
  const finite = Number.isFinite;
  const top = 2 ** code.positionBits - 1;
  if (code.positionBits < 1 || code.positionBits > 16 || !(code.step >= 0) || !finite(code.step)) return null;
  if (!(code.weightBits >= 8 && code.weightBits <= 16)) return null;
  for (const o of code.origin) if (!finite(o) || !finite(Math.fround(o + top * code.step))) return null;
  const laneMax = [top, top, top];
  let floatStride = 3;
  for (const a of code.attributes) {
    if (a.encoding === Encoding.GRID) {
      if (a.bits < 1 || a.bits > 16 || a.components < 1 || a.components > 4) return null;
      const t = 2 ** a.bits - 1;
      for (let k = 0; k < a.components; ++k) {
        if (!finite(a.lo[k]) || !(a.step[k] >= 0) || !finite(a.step[k]) || !finite(Math.fround(a.lo[k] + t * a.step[k]))) return null;
        laneMax.push(t);
      }
    } else if (a.encoding === Encoding.OCTAHEDRAL || a.encoding === Encoding.OCTAHEDRAL_SIGN) {
      const sign = a.encoding === Encoding.OCTAHEDRAL_SIGN;
      if (a.bits < 2 || a.bits > 16 || a.components !== (sign ? 4 : 3)) return null;
      const m = 2 * (2 ** (a.bits - 1) - 1);
      laneMax.push(m, m);
      if (sign) laneMax.push(1);
    } else if (a.encoding === Encoding.RAW) {
      if (a.bits !== 32 || a.components < 1 || a.components > 4) return null;
      for (let k = 0; k < 2 * a.components; ++k) laneMax.push(0xffff);
    } else {
      return null;
    }
    floatStride += a.components;
  }
  return Object.assign(code, { lanes: laneMax.length, floatStride, laneMax: Uint16Array.from(laneMax) });
}

const sign = (x) => (x >= 0 ? 1 : -1);

// One vertex: lanes (a Uint16Array at `at`) -> out (a Float32Array at `o`). Returns false if a lane
// is out of range or a raw float is not finite.
export function decodeVertex(code, lanes, at, out, o) {
  for (let k = 0; k < code.lanes; ++k) if (lanes[at + k] > code.laneMax[k]) return false;
  for (let k = 0; k < 3; ++k) out[o + k] = Math.fround(code.origin[k] + lanes[at + k] * code.step);
  let q = at + 3, c = o + 3;
  for (const a of code.attributes) {
    if (a.encoding === Encoding.GRID) {
      for (let k = 0; k < a.components; ++k) out[c + k] = Math.fround(a.lo[k] + lanes[q + k] * a.step[k]);
      q += a.components;
    } else if (a.encoding === Encoding.RAW) {
      for (let k = 0; k < a.components; ++k) {
        u32[0] = (lanes[q + 2 * k] | (lanes[q + 2 * k + 1] << 16)) >>> 0;
        if (!Number.isFinite(f32[0])) return false;
        out[c + k] = f32[0];
      }
      q += 2 * a.components;
    } else {
      const m = 2 ** (a.bits - 1) - 1;
      let x = (lanes[q] - m) / m, y = (lanes[q + 1] - m) / m;
      const z = 1 - Math.abs(x) - Math.abs(y);
      if (z < 0) {
        const t = x;
        x = (1 - Math.abs(y)) * sign(t);
        y = (1 - Math.abs(t)) * sign(y);
      }
      const len = Math.sqrt(x * x + y * y + z * z);
      out[c] = Math.fround(x / len);
      out[c + 1] = Math.fround(y / len);
      out[c + 2] = Math.fround(z / len);
      q += 2;
      if (a.encoding === Encoding.OCTAHEDRAL_SIGN) out[c + 3] = lanes[q++] ? 1 : -1;
    }
    c += a.components;
  }
  return true;
}

export const unzigzag16 = (code, predicted) => (predicted + ((code >>> 1) ^ -(code & 1))) & 0xffff;
export const unzigzag32 = (z) => (z >>> 1) ^ -(z & 1);
export const decodeWeight = (q, total) => Math.fround(q / total);
export function decodeError(q) {
  u32[0] = (q << 16) >>> 0;
  return f32[0];
}

// Bytes of one section, read in order; any read past its end throws (via `fail`).
export class Section {
  constructor(bytes, fail) {
    this.bytes = bytes;
    this.pos = 0;
    this.fail = fail;
  }
  u8() {
    if (this.pos >= this.bytes.length) this.fail();
    return this.bytes[this.pos++];
  }
  u16() {
    if (this.pos + 2 > this.bytes.length) this.fail();
    const v = this.bytes[this.pos] | (this.bytes[this.pos + 1] << 8);
    this.pos += 2;
    return v;
  }
  // LEB128, at most 5 bytes and 32 bits.
  varint() {
    const b = this.bytes;
    let p = this.pos, v = 0, scale = 1;
    for (let k = 0; k < 5; ++k) {
      if (p >= b.length) return this.fail();
      const x = b[p++];
      if (k === 4 && x > 0x0f) break;
      v += (x & 0x7f) * scale;
      if (x < 0x80) {
        this.pos = p;
        return v >>> 0;
      }
      scale *= 128;
    }
    return this.fail();
  }
  f32() {
    if (this.pos + 4 > this.bytes.length) this.fail();
    const v = new DataView(this.bytes.buffer, this.bytes.byteOffset + this.pos, 4).getFloat32(0, true);
    this.pos += 4;
    return v;
  }
  done() {
    return this.pos === this.bytes.length;
  }
}

// 16-bit values stored as two byte planes (low bytes, then high bytes), read in order.
export class Planes {
  constructor(bytes, fail) {
    if (bytes.length % 2) fail();
    this.bytes = bytes;
    this.n = bytes.length / 2;
    this.pos = 0;
    this.fail = fail;
  }
  u16() {
    if (this.pos >= this.n) this.fail();
    const v = this.bytes[this.pos] | (this.bytes[this.n + this.pos] << 8);
    ++this.pos;
    return v;
  }
  done() {
    return this.pos === this.n;
  }
}

// Per vertex, the corners of the live triangles that use it, newest first (PlodCornerRings).
export class CornerRings {
  constructor(vertexCount, cornerCount) {
    this.head = new Uint32Array(vertexCount).fill(kNone);
    this.next = new Uint32Array(cornerCount).fill(kNone);
    this.prev = new Uint32Array(cornerCount).fill(kNone);
  }
  add(vertex, corner) {
    const h = this.head[vertex];
    this.next[corner] = h;
    this.prev[corner] = kNone;
    if (h !== kNone) this.prev[h] = corner;
    this.head[vertex] = corner;
  }
  remove(vertex, corner) {
    const p = this.prev[corner], n = this.next[corner];
    if (p !== kNone) this.next[p] = n;
    else this.head[vertex] = n;
    if (n !== kNone) this.prev[n] = p;
    this.next[corner] = this.prev[corner] = kNone;
  }
  // The corner at `place`, or -1 if the ring is shorter.
  at(vertex, place) {
    if (place >= kRingPlaces) return -1;
    let c = this.head[vertex];
    for (let k = 0; k < place && c !== kNone; ++k) c = this.next[c];
    return c === kNone ? -1 : c;
  }
}

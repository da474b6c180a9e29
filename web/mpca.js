// mpca.js: an independent decoder of the mpca animated-mesh bitstream
// (versions 1.0 to 8.0), written from spec/mpca_format.md alone.
// ES module; runs in Node (>= 18) and in browsers. Dependencies: fzstd (zstd
// frames) and a Draco decoder module (draco3d, or the one three.js ships).
//
// Section numbers in comments refer to spec/mpca_format.md.

import { decompress as zstdDecompress } from 'fzstd';
import RECON_WASM_BASE64 from './kernel/recon.wasm.js';

// ---------------------------------------------------------------------------
// Status codes (include/mpca/mpca.h)

export const Status = Object.freeze({
  OK: 0,
  INVALID_ARGUMENT: 1,
  OUT_OF_RANGE: 2,
  BUFFER_TOO_SMALL: 3,
  NOT_YET_LOADED: 4,
  NOT_MPCA: 10,
  UNSUPPORTED_VERSION: 11,
  TRUNCATED: 12,
  CRC_MISMATCH: 13,
  UNKNOWN_CRITICAL_CHUNK: 14,
  MALFORMED: 15,
  MISSING_CHUNK: 16,
  DUPLICATE_CHUNK: 17,
  TRAILING_DATA: 18,
  ENTROPY: 20,
  TOPOLOGY: 21,
  LIMIT_EXCEEDED: 30,
  OUT_OF_MEMORY: 31,
});

const STATUS_NAMES = new Map(Object.entries(Status).map(([k, v]) => [v, k]));

/** The name of a status number ('CRC_MISMATCH'), or 'UNKNOWN(n)'. */
export function statusName(status) {
  return STATUS_NAMES.get(status) ?? `UNKNOWN(${status})`;
}

export class MpcaError extends Error {
  constructor(status, message) {
    const code = statusName(status);
    super(message ? `${code}: ${message}` : code);
    this.name = 'MpcaError';
    this.status = status;
    this.code = code;
  }
}

function fail(status, message) {
  throw new MpcaError(status, message);
}

// ---------------------------------------------------------------------------
// Limits (section 6)

const DEFAULT_LIMITS = Object.freeze({
  maxVertices: 2 ** 24,
  maxFrames: 2 ** 24,
  maxTriangles: 2 ** 25,
  maxTableBytes: 2 ** 31,
  maxMeshPredictionWork: 2 ** 32,
});

function resolveLimits(given) {
  const out = { ...DEFAULT_LIMITS };
  if (given == null) return out;
  if (typeof given !== 'object') fail(Status.INVALID_ARGUMENT, 'limits must be an object');
  for (const key of Object.keys(DEFAULT_LIMITS)) {
    const v = given[key];
    if (v === undefined || v === null || v === 0) continue; // 0 = default, as in mpca.h
    if (typeof v !== 'number' || !Number.isFinite(v) || v < 0 || Math.floor(v) !== v) {
      fail(Status.INVALID_ARGUMENT, `limits.${key} must be a non-negative integer`);
    }
    out[key] = Math.min(v, DEFAULT_LIMITS[key]); // the default is also the ceiling
  }
  return out;
}

// ---------------------------------------------------------------------------
// CRC-32 (ISO-HDLC), section 2.1

const CRC_TABLE = (() => {
  const t = new Int32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c;
  }
  return t;
})();

function crc32(bytes, start, end) {
  let c = -1;
  for (let i = start; i < end; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ -1) >>> 0;
}

// ---------------------------------------------------------------------------
// Bounded reader over one chunk payload: every read past its end is TRUNCATED.

class Reader {
  constructor(bytes, view, start, end) {
    this.bytes = bytes;
    this.view = view;
    this.pos = start;
    this.end = end;
  }
  need(n) {
    if (n > this.end - this.pos) fail(Status.TRUNCATED, 'field extends past the end of its chunk');
  }
  u8() {
    this.need(1);
    return this.bytes[this.pos++];
  }
  u16() {
    this.need(2);
    const v = this.view.getUint16(this.pos, true);
    this.pos += 2;
    return v;
  }
  u32() {
    this.need(4);
    const v = this.view.getUint32(this.pos, true);
    this.pos += 4;
    return v;
  }
  u64() {
    this.need(8);
    const lo = this.view.getUint32(this.pos, true);
    const hi = this.view.getUint32(this.pos + 4, true);
    this.pos += 8;
    return hi * 4294967296 + lo; // exact below 2^53; larger values never match anything
  }
  f32() {
    this.need(4);
    const v = this.view.getFloat32(this.pos, true);
    this.pos += 4;
    return v;
  }
  remaining() {
    return this.end - this.pos;
  }
  expectEnd(what) {
    if (this.pos !== this.end) fail(Status.MALFORMED, `bytes after the last field of ${what}`);
  }
}

// ---------------------------------------------------------------------------
// Container (sections 2, 2.1, 2.2)

const MAGIC = [0x89, 0x4d, 0x50, 0x43, 0x41, 0x0d, 0x0a, 0x1a];
// Known chunk types: WNDX and WIND exist only in version 3; in the other
// versions they are unknown types (the reference agrees).
const KNOWN_TYPES = new Set([
  'HEAD', 'TOPO', 'ALGN', 'MEAN', 'BASE', 'COEF', 'PART', 'PALN', 'META', 'MEND',
]);
const KNOWN_TYPES_V3 = new Set([...KNOWN_TYPES, 'WNDX', 'WIND']);

function fourcc(bytes, at) {
  return String.fromCharCode(bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]);
}

// Checks the file header of the stream bytes[start, end): returns the major
// version (NOT_MPCA, TRUNCATED, or UNSUPPORTED_VERSION otherwise).
function readFileHeader(bytes, view, start, end, supported) {
  const size = end - start;
  if (size === 0) fail(Status.NOT_MPCA, 'empty input');
  const n = Math.min(size, 8);
  for (let i = 0; i < n; i++) {
    if (bytes[start + i] !== MAGIC[i]) fail(Status.NOT_MPCA, 'signature missing');
  }
  if (size < 12) fail(Status.TRUNCATED, 'file header cut short');
  const major = view.getUint16(start + 8, true);
  const minor = view.getUint16(start + 10, true);
  if (!supported(major)) fail(Status.UNSUPPORTED_VERSION, `major version ${major}`);
  return { major, minor };
}

// Walks the chunks of bytes[pos, end) (section 2.1, 2.2, order of 7.1 step 2).
// onChunk(chunk) is called for each chunk as it is met (version 3 parses
// chunks as they come); returns the chunk list (MEND excluded).
function walkChunks(bytes, pos, end, knownTypes, allowRepeat, onChunk) {
  const chunks = [];
  const seen = new Set();
  let first = true;
  for (;;) {
    if (pos === end) fail(Status.TRUNCATED, 'file ends before MEND');
    if (end - pos < 9) fail(Status.TRUNCATED, 'chunk header cut short');
    const type = fourcc(bytes, pos);
    const length = (bytes[pos + 4] | (bytes[pos + 5] << 8) | (bytes[pos + 6] << 16) | (bytes[pos + 7] << 24)) >>> 0;
    const flags = bytes[pos + 8];
    if (length > end - pos - 13) fail(Status.TRUNCATED, `${type} chunk extends past the end`);
    const payload = pos + 9;
    const crcAt = payload + length;
    const stored = (bytes[crcAt] | (bytes[crcAt + 1] << 8) | (bytes[crcAt + 2] << 16) | (bytes[crcAt + 3] << 24)) >>> 0;
    if (crc32(bytes, pos, crcAt) !== stored) fail(Status.CRC_MISMATCH, `${type} chunk at ${pos}`);
    if (first && type !== 'HEAD') fail(Status.MISSING_CHUNK, 'the first chunk is not HEAD');
    first = false;
    const known = knownTypes.has(type);
    if (known) {
      if (seen.has(type) && !(allowRepeat && allowRepeat.has(type))) {
        fail(Status.DUPLICATE_CHUNK, `second ${type} chunk`);
      }
      seen.add(type);
    } else if (flags & 1) {
      fail(Status.UNKNOWN_CRITICAL_CHUNK, `chunk ${JSON.stringify(type)}`);
    }
    const next = crcAt + 4;
    const chunk = { type, known, flags, start: payload, end: crcAt, header: pos, next };
    if (type === 'MEND') {
      if (length !== 0) fail(Status.MALFORMED, 'MEND has a payload');
      if (next !== end) fail(Status.TRAILING_DATA, 'bytes after MEND');
      if (onChunk) onChunk(chunk);
      return chunks;
    }
    if (known) chunks.push(chunk);
    if (onChunk) onChunk(chunk);
    pos = next;
  }
}

// ---------------------------------------------------------------------------
// zstd frame checks (section 3): exactly one frame, declared content size.

function parseZstdFrame(bytes, start, end, expected) {
  const size = end - start;
  if (size < 4) fail(Status.ENTROPY, 'packed data is not a zstd frame');
  const magic = (bytes[start] | (bytes[start + 1] << 8) | (bytes[start + 2] << 16) | (bytes[start + 3] << 24)) >>> 0;
  if (magic >>> 4 === 0x184d2a5) fail(Status.MALFORMED, 'skippable zstd frame in packed');
  if (magic !== 0xfd2fb528) fail(Status.ENTROPY, 'packed data is not a zstd frame');
  let p = start + 4;
  if (p >= end) fail(Status.ENTROPY, 'zstd frame header cut short');
  const fhd = bytes[p++];
  const fcsFlag = fhd >> 6;
  const single = (fhd >> 5) & 1;
  const reserved = (fhd >> 3) & 1;
  const checksum = (fhd >> 2) & 1;
  const dictFlag = fhd & 3;
  if (reserved) fail(Status.ENTROPY, 'zstd frame header reserved bit set');
  let windowLog = 0;
  let wdAt = -1;
  if (!single) {
    if (p >= end) fail(Status.ENTROPY, 'zstd frame header cut short');
    wdAt = p;
    windowLog = 10 + (bytes[p++] >> 3);
    if (windowLog > 31) fail(Status.ENTROPY, 'zstd window too large'); // libzstd's ZSTD_WINDOWLOG_MAX
  }
  const dictSize = [0, 1, 2, 4][dictFlag];
  const fcsSize = fcsFlag === 0 ? (single ? 1 : 0) : [0, 2, 4, 8][fcsFlag];
  if (end - p < dictSize + fcsSize) fail(Status.ENTROPY, 'zstd frame header cut short');
  let dictId = 0;
  for (let i = 0; i < dictSize; i++) dictId += bytes[p + i] * 2 ** (8 * i);
  p += dictSize;
  if (fcsSize === 0) fail(Status.MALFORMED, 'zstd frame without content size');
  let content = 0;
  for (let i = 0; i < fcsSize; i++) content += bytes[p + i] * 2 ** (8 * i);
  if (fcsSize === 2) content += 256;
  p += fcsSize;
  if (content !== expected) fail(Status.MALFORMED, `zstd frame declares ${content} bytes, expected ${expected}`);
  if (dictId !== 0) fail(Status.ENTROPY, 'zstd frame needs a dictionary');
  let onlyEmptyBlocks = true;
  // Find the end of the frame: blocks, then the optional checksum.
  for (;;) {
    if (end - p < 3) fail(Status.ENTROPY, 'zstd block header cut short');
    const bh = bytes[p] | (bytes[p + 1] << 8) | (bytes[p + 2] << 16);
    p += 3;
    const last = bh & 1;
    const btype = (bh >> 1) & 3;
    const bsize = bh >>> 3;
    if (btype === 3) fail(Status.ENTROPY, 'reserved zstd block type');
    const csize = btype === 1 ? 1 : bsize;
    if (end - p < csize) fail(Status.ENTROPY, 'zstd block cut short');
    if (btype === 2 || bsize > 0) onlyEmptyBlocks = false;
    p += csize;
    if (last) break;
  }
  let checksumAt = -1;
  if (checksum) {
    if (end - p < 4) fail(Status.ENTROPY, 'zstd checksum cut short');
    checksumAt = p;
    p += 4;
  }
  return { end: p, checksumAt, wdAt, onlyEmptyBlocks };
}

// Decompresses the one frame bytes[start, end) that parseZstdFrame checked,
// to exactly `expected` bytes (ENTROPY otherwise), verifying its checksum.
function zstdFrame(bytes, start, end, expected, frame) {
  let src = bytes.subarray(start, end);
  if (expected === 0) {
    // fzstd would size its window buffer from the header for an empty frame
    if (!frame.onlyEmptyBlocks) fail(Status.ENTROPY, 'zstd frame holds data where none is declared');
    return new Uint8Array(0);
  }
  if (frame.wdAt >= 0) {
    // fzstd refuses windows over 2046 MB that libzstd takes (up to 2^31): the
    // whole output is one buffer of the declared size, so a smaller window
    // descriptor that still covers it decodes the same.
    const wd = bytes[frame.wdAt];
    const wlog = 10 + (wd >> 3);
    const wsize = 2 ** wlog + (2 ** wlog / 8) * (wd & 7);
    if (wsize > 2013265920) {
      src = src.slice();
      src[frame.wdAt - start] = 0xa7; // 2^30 * 1.875
    }
  }
  let out;
  try {
    out = zstdDecompress(src);
  } catch (e) {
    fail(Status.ENTROPY, `zstd: ${e && e.message}`);
  }
  if (out.length !== expected) fail(Status.ENTROPY, `zstd frame decompressed to ${out.length} bytes, expected ${expected}`);
  if (frame.checksumAt >= 0) {
    const stored = (bytes[frame.checksumAt] | (bytes[frame.checksumAt + 1] << 8) | (bytes[frame.checksumAt + 2] << 16) | (bytes[frame.checksumAt + 3] << 24)) >>> 0;
    if (xxh64Low32(out) !== stored) fail(Status.ENTROPY, 'zstd content checksum mismatch');
  }
  return out;
}

// XXH64 (seed 0) of data, low 32 bits: the zstd content checksum. BigInt;
// only frames that carry a checksum pay for it (the reference encoder writes none).
const XP1 = 0x9e3779b185ebca87n, XP2 = 0xc2b2ae3d27d4eb4fn, XP3 = 0x165667b19e3779f9n;
const XP4 = 0x85ebca77c2b2ae63n, XP5 = 0x27d4eb2f165667c5n, M64 = (1n << 64n) - 1n;
function xxh64Low32(data) {
  const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
  const len = data.length;
  const rotl = (x, r) => ((x << BigInt(r)) | (x >> BigInt(64 - r))) & M64;
  const round = (acc, input) => (rotl((acc + input * XP2) & M64, 31) * XP1) & M64;
  const u64 = (at) => dv.getBigUint64(at, true);
  let p = 0;
  let h;
  if (len >= 32) {
    let v1 = (XP1 + XP2) & M64, v2 = XP2, v3 = 0n, v4 = (0n - XP1) & M64;
    for (; p + 32 <= len; p += 32) {
      v1 = round(v1, u64(p)); v2 = round(v2, u64(p + 8)); v3 = round(v3, u64(p + 16)); v4 = round(v4, u64(p + 24));
    }
    h = (rotl(v1, 1) + rotl(v2, 7) + rotl(v3, 12) + rotl(v4, 18)) & M64;
    for (const v of [v1, v2, v3, v4]) h = (((h ^ round(0n, v)) * XP1) + XP4) & M64;
  } else {
    h = XP5;
  }
  h = (h + BigInt(len)) & M64;
  for (; p + 8 <= len; p += 8) h = ((rotl(h ^ round(0n, u64(p)), 27) * XP1) + XP4) & M64;
  if (p + 4 <= len) {
    h = ((rotl(h ^ ((BigInt(dv.getUint32(p, true)) * XP1) & M64), 23) * XP2) + XP3) & M64;
    p += 4;
  }
  for (; p < len; p++) h = (rotl(h ^ ((BigInt(data[p]) * XP5) & M64), 11) * XP1) & M64;
  h ^= h >> 33n; h = (h * XP2) & M64;
  h ^= h >> 29n; h = (h * XP3) & M64;
  h ^= h >> 32n;
  return Number(h & 0xffffffffn);
}

// ---------------------------------------------------------------------------
// Memory accounting (section 6, as far as practical in JS): every table is
// charged before it is allocated; scratch is charged while it lives.

class Budget {
  constructor(limits) {
    this.limits = limits;
    this.live = 0;
    this.work = 0;
  }
  charge(bytes) {
    if (bytes > this.limits.maxTableBytes - this.live) fail(Status.LIMIT_EXCEEDED, 'decoded tables over the memory limit');
    this.live += bytes;
  }
  release(bytes) {
    this.live -= bytes;
  }
  addWork(n) {
    this.work += n;
    if (this.work > this.limits.maxMeshPredictionWork) fail(Status.LIMIT_EXCEEDED, 'mesh prediction work over the limit');
  }
  f32(n) {
    this.charge(4 * n);
    return new Float32Array(n);
  }
}

// ---------------------------------------------------------------------------
// Quantized array (section 3)

// Version 7 (section 3.1, "Tables left for later arrays"): the token counts,
// per mode 2 context, of the last 16 width-8 arrays of one chunk.
const HISTORY_BYTES = 16 * 21 * 59 * 4;
export class TableHistory {
  constructor(budget) {
    this.budget = budget;
    this.count = 0; // width-8 arrays of the chunk so far
    this.ring = null;
  }
  reserve() {
    if (!this.ring) {
      this.budget.charge(HISTORY_BYTES);
      this.ring = new Array(16);
    }
  }
  push(counts) {
    this.ring[this.count % 16] = counts;
    this.count++;
  }
  release() {
    if (this.ring) this.budget.release(HISTORY_BYTES);
    this.ring = null;
  }
}

// floor(a / b) for integers a, b below 2^53 (a float quotient can round up
// to the next integer).
function floorDiv(a, b) {
  let q = Math.floor(a / b);
  if (q * b > a) q--;
  else if ((q + 1) * b <= a) q++;
  return q;
}

// The table for one context from the merged counts N (59 entries): w = 8N + 1
// normalised to 4096 as section 3.1 gives it.
function leftTable(N, out, at) {
  const w = new Array(59);
  let W = 0;
  for (let t = 0; t < 59; t++) W += (w[t] = 8 * N[t] + 1);
  let sum = 0;
  for (let t = 0; t < 59; t++) {
    const f = Math.max(1, floorDiv(w[t] * 4096, W));
    out[at + t] = f;
    sum += f;
  }
  const order = [];
  for (let t = 0; t < 59; t++) order.push(t);
  order.sort((a, b) => w[b] - w[a] || a - b);
  let r = 4096 - sum;
  if (r > 0) out[at + order[0]] += r;
  for (let i = 0; r < 0; i = (i + 1) % 59) {
    if (out[at + order[i]] > 1) out[at + order[i]]--, r++;
  }
}

// Width 8 (section 3.1): the R x L zigzag codes of the rANS payload
// bytes[start, end), as a Uint32Array; every defect is ENTROPY. `history`
// (a TableHistory, version 7): modes 3 to 5 allowed, and this array's
// counts added to it. Exported for web/test/rans.test.mjs only (not part of
// the API).
export function ransCodes(bytes, start, end, R, L, budget, history = null) {
  let p = start;
  const byte = () => {
    if (p >= end) fail(Status.ENTROPY, 'rANS payload cut short');
    return bytes[p++];
  };
  let mode = byte();
  const left = history !== null && mode >= 3 && mode <= 5;
  if (mode > 2 && !left) fail(Status.ENTROPY, `rANS mode ${mode}`);
  if (left) mode -= 3;
  const C = mode === 0 ? 1 : mode === 1 ? 7 : 21;
  budget.charge(4096 * C);
  const slots = new Uint8Array(4096 * C);
  const freq = new Uint16Array(59 * C), first = new Uint16Array(59 * C);
  const used = new Uint8Array(C);
  if (left) {
    const source = byte();
    if (source === 0 || source > 16 || source > history.count) fail(Status.ENTROPY, `rANS table source ${source}`);
    const counts = history.ring[(history.count - source) % 16];
    for (let d = 0; d < C; d++) {
      const N = new Array(59).fill(0);
      for (let c = 0; c < 21; c++) {
        if ((mode === 0 ? 0 : mode === 1 ? c % 7 : c) !== d) continue;
        for (let t = 0; t < 59; t++) N[t] += counts[59 * c + t];
      }
      leftTable(N, freq, 59 * d);
      let cum = 0;
      for (let t = 0; t < 59; t++) {
        first[59 * d + t] = cum;
        slots.fill(t, 4096 * d + cum, 4096 * d + cum + freq[59 * d + t]);
        cum += freq[59 * d + t];
      }
      used[d] = 1;
    }
  }
  for (let c = 0; c < C && !left; c++) {
    const n = byte();
    if (n === 255 && c > 0) { // context c shares context c - 1's table
      used[c] = used[c - 1];
      freq.copyWithin(59 * c, 59 * (c - 1), 59 * c);
      first.copyWithin(59 * c, 59 * (c - 1), 59 * c);
      slots.copyWithin(4096 * c, 4096 * (c - 1), 4096 * c);
      continue;
    }
    if (n > 59) fail(Status.ENTROPY, `rANS table of ${n} tokens`);
    used[c] = n > 0 ? 1 : 0;
    let cum = 0;
    for (let t = 0; t < n; t++) {
      let f = byte();
      if (f >= 128) {
        const hi = byte();
        if (hi >= 128) fail(Status.ENTROPY, 'rANS frequency over two bytes');
        f = (f - 128) + 128 * hi;
      }
      if (f > 4096 - cum) fail(Status.ENTROPY, 'rANS frequencies over 4096');
      freq[59 * c + t] = f;
      first[59 * c + t] = cum;
      slots.fill(t, 4096 * c + cum, 4096 * c + cum + f);
      cum += f;
    }
    if (n > 0 && cum !== 4096) fail(Status.ENTROPY, 'rANS frequencies do not sum to 4096');
  }
  const rawSize = (byte() | (byte() << 8) | (byte() << 16) | (byte() << 24)) >>> 0;
  if (rawSize > end - p) fail(Status.ENTROPY, 'rANS extra bits cut short');
  const raw = p;
  p += rawSize;
  let x = (byte() | (byte() << 8) | (byte() << 16) | (byte() << 24)) >>> 0;
  if (x < 0x800000 || x >= 0x80000000) fail(Status.ENTROPY, 'rANS state out of range');
  const rawBits = 8 * rawSize;
  let bit = 0;
  const codes = new Uint32Array(R * L);
  if (history) history.reserve();
  const counted = history ? new Uint32Array(21 * 59) : null; // per mode 2 context
  for (let run = 0; run < R; run++) {
    let t1 = 0, t2 = 0;
    for (let j = 0; j < L; j++) {
      // The mode 2 context; modes 1 and 0 use its first part, or none.
      const s = Math.min(t1, 15) + Math.min(t2, 15);
      const near = s <= 2 ? s : s <= 4 ? 3 : s <= 7 ? 4 : s <= 11 ? 5 : 6;
      let c2 = near;
      if ((mode === 2 || history) && run > 0) {
        // the token of the same element in the run before
        const za = codes[(run - 1) * L + j];
        const ta = za < 32 ? za : 26 + (32 - Math.clz32(za));
        c2 += ta === 0 ? 0 : ta <= 2 ? 7 : 14;
      }
      const c = mode === 0 ? 0 : mode === 1 ? near : c2;
      if (!used[c]) fail(Status.ENTROPY, `rANS context ${c} has no table`);
      const slot = x & 4095;
      const t = slots[4096 * c + slot];
      x = freq[59 * c + t] * (x >>> 12) + slot - first[59 * c + t]; // < 2^31
      while (x < 0x800000) {
        if (p >= end) fail(Status.ENTROPY, 'rANS stream cut short');
        x = (x << 8) | bytes[p++];
      }
      let z = t;
      if (t >= 32) {
        const n = t - 27;
        if (rawBits - bit < n) fail(Status.ENTROPY, 'rANS extra bits cut short');
        let extra = 0;
        for (let k = 0; k < n; k++, bit++) extra += ((bytes[raw + (bit >>> 3)] >>> (bit & 7)) & 1) * 2 ** k;
        z = 2 ** n + extra;
      }
      codes[run * L + j] = z;
      if (counted) counted[59 * c2 + t]++;
      t2 = t1;
      t1 = t;
    }
  }
  if (x !== 0x800000 || p !== end) fail(Status.ENTROPY, 'rANS stream does not end where its state does');
  if (rawSize !== Math.ceil(bit / 8)) fail(Status.ENTROPY, 'rANS extra bits of the wrong size');
  if (bit % 8 && (bytes[raw + (bit >>> 3)] >>> (bit % 8)) !== 0) fail(Status.ENTROPY, 'rANS padding bits not zero');
  if (history) history.push(counted);
  budget.release(4096 * C);
  return codes;
}

// Reads one quantized array of R runs of L values from reader r; returns the
// dequantized values (Float32Array, run-major) charged to budget. `mesh`:
// predictor 3 context ({lists: {offsets, entries}}) when allowed, else null.
// `reference` (version 6 PALN, section 4.9): {values, steps, mask}, the
// source part's integers and steps, whose runs in mask predict this array's.
// `keep`: an object that receives this array's integers and steps (still
// charged to budget; the caller releases 4·R·(L + 1) bytes).
// `tables`: the chunk's TableHistory in a version 7 file, else null.
function readQuantized(r, R, L, budget, mesh, rans, reference = null, keep = null, tables = null) {
  const runs = r.u32();
  const runLength = r.u32();
  if (runs !== R || runLength !== L) fail(Status.MALFORMED, `quantized array is ${runs}x${runLength}, expected ${R}x${L}`);
  r.need(4 * R); // steps must lie within the chunk before anything is done with R
  const steps = new Float32Array(R);
  for (let i = 0; i < R; i++) steps[i] = r.f32();
  // The steps' values are checked once the packed data's framing is (the
  // reference's order: a bad step with a cut zstd frame is ENTROPY).
  const checkSteps = () => {
    for (let i = 0; i < R; i++) {
      const s = steps[i];
      if (!(s >= 0) || s === Infinity) fail(Status.MALFORMED, 'quantization step negative, infinite or NaN');
    }
  };
  const predictor = r.u8();
  if (predictor > 4 || (predictor >= 3 && !mesh) || (predictor === 4 && !mesh.welded)) {
    fail(Status.MALFORMED, `predictor ${predictor}`);
  }
  const width = r.u8();
  if (width !== 0 && width !== 1 && width !== 2 && width !== 4 && !(width === 8 && rans)) {
    fail(Status.MALFORMED, `residual width ${width}`);
  }
  const packedSize = r.u32();
  r.need(packedSize);
  const packedStart = r.pos;
  const packedEnd = packedStart + packedSize;
  r.pos = packedEnd;
  const count = R * L;
  let planes = null;
  let codes = null;
  if (width === 0) {
    if (packedSize !== 0) fail(Status.MALFORMED, 'width 0 with packed data');
    checkSteps();
  } else if (width === 8) {
    checkSteps(); // the rANS payload is examined only as it is decoded
    budget.charge(4 * count); // the table, before the scratch
    budget.charge(4 * count); // the codes (scratch, released once they are values)
    codes = ransCodes(r.bytes, packedStart, packedEnd, R, L, budget, tables);
    budget.release(4 * count);
  } else {
    const expected = count * width;
    const frame = parseZstdFrame(r.bytes, packedStart, packedEnd, expected);
    budget.charge(4 * count); // the table, before the scratch
    budget.charge(expected); // decompressed planes (scratch)
    if (frame.end !== packedEnd) fail(Status.MALFORMED, 'bytes after the zstd frame in packed');
    checkSteps();
    planes = zstdFrame(r.bytes, packedStart, packedEnd, expected, frame);
    budget.release(expected);
    budget.release(4 * count);
  }
  // Integers: zigzag residuals, then the predictor, per run.
  budget.charge(4 * count);
  const values = new Int32Array(count);
  if (codes) {
    for (let i = 0; i < count; i++) {
      const z = codes[i];
      values[i] = (z >>> 1) ^ -(z & 1);
    }
    codes = null;
    budget.release(4 * count);
  } else if (planes) {
    if (width === 1) {
      for (let i = 0; i < count; i++) {
        const z = planes[i];
        values[i] = (z >>> 1) ^ -(z & 1);
      }
    } else if (width === 2) {
      for (let i = 0; i < count; i++) {
        const z = planes[i] | (planes[count + i] << 8);
        values[i] = (z >>> 1) ^ -(z & 1);
      }
    } else {
      const c2 = 2 * count, c3 = 3 * count;
      for (let i = 0; i < count; i++) {
        const z = (planes[i] | (planes[count + i] << 8) | (planes[c2 + i] << 16) | (planes[c3 + i] << 24)) >>> 0;
        values[i] = (z >>> 1) ^ -(z & 1);
      }
    }
    planes = null;
  }
  if (predictor === 1) {
    for (let run = 0; run < R; run++) {
      const b = run * L;
      for (let j = 1; j < L; j++) values[b + j] = (values[b + j] + values[b + j - 1]) | 0;
    }
  } else if (predictor === 2) {
    for (let run = 0; run < R; run++) {
      const b = run * L;
      if (L > 1) values[b + 1] = (values[b + 1] + values[b]) | 0;
      for (let j = 2; j < L; j++) {
        values[b + j] = (values[b + j] + Math.imul(2, values[b + j - 1]) - values[b + j - 2]) | 0;
      }
    }
  } else if (predictor === 3 || predictor === 4) {
    // Predictor 4 on a part with twins: a copy takes its representative's
    // value, the rest average their welded lists; without twins it is 3.
    const welded = predictor === 4 && mesh.weldedLists;
    const { offsets, entries } = welded ? mesh.weldedLists : mesh.lists;
    const rep = welded ? mesh.weldedLists.rep : null;
    for (let run = 0; run < R; run++) {
      const b = run * L;
      for (let j = 0; j < L; j++) {
        const o0 = offsets[j], o1 = offsets[j + 1];
        const c = o1 - o0;
        let pred;
        if (rep && rep[j] !== j) {
          pred = values[b + rep[j]];
        } else if (c === 0) {
          pred = j === 0 ? 0 : values[b + j - 1];
        } else if (c === 1) {
          pred = values[b + entries[o0]];
        } else if (c <= 4194304) {
          let s = 0; // |s| <= c * 2^31 <= 2^53: exact in binary64
          for (let o = o0; o < o1; o++) s += values[b + entries[o]];
          const x = s + Math.floor(c / 2);
          let q = Math.floor(x / c);
          if (q * c > x) q -= 1;
          else if ((q + 1) * c <= x) q += 1;
          pred = q;
        } else {
          let s = 0n;
          for (let o = o0; o < o1; o++) s += BigInt(values[b + entries[o]]);
          const bc = BigInt(c);
          const x = s + bc / 2n;
          let q = x / bc; // truncates toward zero
          if (q * bc > x) q -= 1n;
          pred = Number(q);
        }
        values[b + j] = (values[b + j] + pred) | 0;
      }
    }
  }
  if (reference) {
    // P = floor(y * s' / s + 0.5) in binary64 (each operation correctly
    // rounded, as the reference's), clamped to int32; 0 where s = 0.
    for (let run = 0; run < R; run++) {
      if (!((reference.mask >>> run) & 1)) continue;
      const s = steps[run], sourceStep = reference.steps[run], b = run * L;
      for (let j = 0; j < L; j++) {
        let p = 0;
        if (s > 0) {
          p = Math.floor((reference.values[b + j] * sourceStep) / s + 0.5);
          if (p < -2147483648) p = -2147483648;
          else if (p > 2147483647) p = 2147483647;
        }
        values[b + j] = (values[b + j] + p) | 0;
      }
    }
  }
  // Dequantize: f32(value) x step, a binary32 product (exact in binary64, then rounded).
  const out = budget.f32(count);
  for (let run = 0; run < R; run++) {
    const s = steps[run];
    const b = run * L;
    for (let j = 0; j < L; j++) out[b + j] = Math.fround(values[b + j]) * s;
  }
  if (keep) {
    keep.values = values;
    keep.steps = steps;
    budget.charge(4 * R); // the steps, kept too (section 6: 4·R·(M + 1) bytes a part)
  } else {
    budget.release(4 * count);
  }
  return out;
}

// ---------------------------------------------------------------------------
// TOPO (section 4.2) through a Draco decoder module

function decodeTopo(r, N, T, draco, budget) {
  const coder = r.u8();
  if (coder === 0) {
    if (T !== 0) fail(Status.MALFORMED, 'TOPO coder 0 with triangles');
    r.expectEnd('TOPO');
    return new Uint32Array(0);
  }
  if (coder !== 1 && coder !== 2) fail(Status.MALFORMED, `TOPO coder ${coder}`);
  const dracoSize = r.u32();
  r.need(dracoSize);
  const dStart = r.pos;
  r.pos += dracoSize;
  r.expectEnd('TOPO');
  if (!draco) fail(Status.INVALID_ARGUMENT, 'a Draco decoder module is needed (options.draco)');
  const M = draco;
  const data = r.bytes.subarray(dStart, dStart + dracoSize);
  let decoder = null, buffer = null, mesh = null;
  let ptr = 0;
  try {
    decoder = new M.Decoder();
    buffer = new M.DecoderBuffer();
    buffer.Init(new Int8Array(data.buffer, data.byteOffset, data.byteLength), dracoSize);
    const gtype = decoder.GetEncodedGeometryType(buffer);
    if (gtype !== M.TRIANGULAR_MESH) fail(Status.TOPOLOGY, 'Draco data is not a triangular mesh');
    mesh = new M.Mesh();
    const status = decoder.DecodeBufferToMesh(buffer, mesh);
    const ok = status.ok();
    if (M.destroy && status) M.destroy(status);
    if (!ok) fail(Status.TOPOLOGY, 'Draco could not decode the connectivity');
    const faces = mesh.num_faces();
    if (faces !== T) fail(Status.TOPOLOGY, `Draco mesh has ${faces} faces, HEAD says ${T}`);
    budget.charge(12 * T);
    const tris = new Uint32Array(3 * T);
    if (T > 0) {
      const bytes = 12 * T;
      ptr = M._malloc(bytes);
      if (!decoder.GetTrianglesUInt32Array(mesh, bytes, ptr)) fail(Status.TOPOLOGY, 'Draco faces unreadable');
      tris.set(new Uint32Array(M.HEAPU8.buffer, ptr, 3 * T));
      M._free(ptr);
      ptr = 0;
    }
    if (coder === 2) {
      const points = mesh.num_points();
      const id = decoder.GetAttributeId(mesh, M.POSITION);
      if (id < 0) fail(Status.TOPOLOGY, 'Draco mesh has no POSITION attribute');
      const attr = decoder.GetAttribute(mesh, id);
      if (attr.data_type() !== M.DT_UINT32 || attr.num_components() !== 1) {
        fail(Status.TOPOLOGY, 'Draco POSITION attribute is not one DT_UINT32 component');
      }
      const bytes = 4 * points;
      ptr = M._malloc(Math.max(bytes, 4));
      if (!decoder.GetAttributeDataArrayForAllPoints(mesh, attr, M.DT_UINT32, bytes, ptr)) {
        fail(Status.TOPOLOGY, 'Draco POSITION values unreadable');
      }
      const ids = new Uint32Array(M.HEAPU8.buffer, ptr, points).slice();
      M._free(ptr);
      ptr = 0;
      for (let i = 0; i < tris.length; i++) {
        const p = tris[i];
        if (p >= points) fail(Status.TOPOLOGY, 'Draco corner outside the points');
        tris[i] = ids[p];
      }
    }
    for (let i = 0; i < tris.length; i++) {
      if (tris[i] >= N) fail(Status.TOPOLOGY, `vertex index ${tris[i]} >= ${N}`);
    }
    return tris;
  } catch (e) {
    if (e instanceof MpcaError) {
      // A damaged stream that Draco refused may still have damaged the
      // module's heap without a trap: the default module is replaced.
      if (e.status === Status.TOPOLOGY && M === defaultDracoModule) poisonDraco(M);
      throw e;
    }
    // A trap inside the Draco module (its wasm build does not survive every
    // damaged stream): the module's state is lost, so it is not used again.
    poisonDraco(M);
    mesh = null;
    ptr = 0;
    fail(Status.TOPOLOGY, `Draco failed: ${e && e.message}`);
  } finally {
    // Freeing can trap too after a damaged stream: the module is then
    // discarded, and the outcome above (triangles or a status) stands.
    try {
      if (!poisoned.has(M)) {
        if (ptr) M._free(ptr);
        if (M.destroy) {
          if (mesh) M.destroy(mesh);
          if (buffer) M.destroy(buffer);
          if (decoder) M.destroy(decoder);
        }
      }
    } catch (e) {
      poisonDraco(M);
    }
  }
}

// ---------------------------------------------------------------------------
// Neighbours for predictor 3 (section 3): distinct, self excluded, CSR.

function buildNeighbours(N, tris, budget) {
  const T = tris.length / 3;
  budget.charge(4 * (N + 1) + 24 * T);
  const deg = new Uint32Array(N + 1);
  for (let f = 0; f < T; f++) {
    const a = tris[3 * f], b = tris[3 * f + 1], c = tris[3 * f + 2];
    if (a !== b) { deg[a]++; deg[b]++; }
    if (b !== c) { deg[b]++; deg[c]++; }
    if (c !== a) { deg[c]++; deg[a]++; }
  }
  const offsets = new Uint32Array(N + 1);
  let acc = 0;
  for (let v = 0; v < N; v++) { offsets[v] = acc; acc += deg[v]; }
  offsets[N] = acc;
  const raw = new Uint32Array(acc);
  const fillp = offsets.slice(0, N);
  const add = (u, v) => { raw[fillp[u]++] = v; raw[fillp[v]++] = u; };
  for (let f = 0; f < T; f++) {
    const a = tris[3 * f], b = tris[3 * f + 1], c = tris[3 * f + 2];
    if (a !== b) add(a, b);
    if (b !== c) add(b, c);
    if (c !== a) add(c, a);
  }
  // Sort and deduplicate each vertex's list in place, compacting.
  const outOff = new Uint32Array(N + 1);
  let w = 0;
  for (let v = 0; v < N; v++) {
    const s = offsets[v], e = offsets[v + 1];
    outOff[v] = w;
    if (e > s) {
      const seg = raw.subarray(s, e);
      seg.sort();
      let prev = -1;
      for (let i = s; i < e; i++) {
        const x = raw[i];
        if (x !== prev) { raw[w++] = x; prev = x; }
      }
    }
  }
  outOff[N] = w;
  return { offsets: outOff, entries: raw, elem: null };
}

// Counts a part's lists' visits (section 6: its vertices' degrees) and
// maps its vertices to elements in nb.elem (reset by the caller).
function enterPart(nb, N, ids, n, budget) {
  if (!nb.elem) {
    budget.charge(4 * N);
    nb.elem = new Int32Array(N).fill(-1);
  }
  const { offsets } = nb;
  let visits = 0;
  for (let j = 0; j < n; j++) { const v = ids[j]; visits += offsets[v + 1] - offsets[v]; }
  budget.addWork(visits);
  for (let j = 0; j < n; j++) nb.elem[ids[j]] = j;
  return nb.elem;
}

// Per part: element j's earlier neighbours (elements j' < j of the part).
function buildPartLists(nb, N, ids, n, budget) {
  const elem = enterPart(nb, N, ids, n, budget);
  const { offsets, entries } = nb;
  let pairs = 0;
  for (let j = 0; j < n; j++) {
    const v = ids[j];
    for (let o = offsets[v]; o < offsets[v + 1]; o++) { const e = elem[entries[o]]; if (e >= 0 && e < j) pairs++; }
  }
  budget.charge(4 * (n + 1) + 4 * pairs);
  const lo = new Uint32Array(n + 1);
  const le = new Uint32Array(pairs);
  let w = 0;
  for (let j = 0; j < n; j++) {
    lo[j] = w;
    const v = ids[j];
    for (let o = offsets[v]; o < offsets[v + 1]; o++) { const e = elem[entries[o]]; if (e >= 0 && e < j) le[w++] = e; }
  }
  lo[n] = w;
  for (let j = 0; j < n; j++) elem[ids[j]] = -1;
  return { offsets: lo, entries: le, pairs, bytes: 4 * (n + 1) + 4 * pairs };
}

// Version 8, a part with twins (section 3, predictor 4): each
// representative's earlier welded neighbours, the distinct representatives
// r < s of the elements next to any member of s's group.
function buildWeldedLists(nb, N, ids, n, rep, budget) {
  const elem = enterPart(nb, N, ids, n, budget);
  const { offsets, entries } = nb;
  // Members of each group, the representative first, then ascending.
  budget.charge(4 * (n + 1) + 12 * n); // group offsets, members, their cursor, stamps
  const mo = new Uint32Array(n + 1);
  for (let j = 0; j < n; j++) mo[rep[j] + 1]++;
  for (let s = 0; s < n; s++) mo[s + 1] += mo[s];
  const members = new Uint32Array(n);
  const cursor = mo.slice(0, n);
  for (let j = 0; j < n; j++) members[cursor[rep[j]]++] = j;
  const stamp = new Int32Array(n).fill(-1);
  const visit = (fill, lo, le) => {
    let w = 0;
    stamp.fill(-1);
    for (let s = 0; s < n; s++) {
      if (fill) lo[s] = w;
      for (let m = mo[s]; m < mo[s + 1]; m++) {
        const v = ids[members[m]];
        for (let o = offsets[v]; o < offsets[v + 1]; o++) {
          const e = elem[entries[o]];
          if (e < 0) continue;
          const r = rep[e];
          if (r >= s || stamp[r] === s) continue;
          stamp[r] = s;
          if (fill) le[w] = r;
          w++;
        }
      }
    }
    if (fill) lo[n] = w;
    return w;
  };
  const pairs = visit(false, null, null);
  budget.charge(4 * (n + 1) + 4 * pairs);
  const lo = new Uint32Array(n + 1);
  const le = new Uint32Array(pairs);
  visit(true, lo, le);
  budget.release(4 * (n + 1) + 12 * n);
  for (let j = 0; j < n; j++) elem[ids[j]] = -1;
  return { offsets: lo, entries: le, rep, pairs, bytes: 4 * (n + 1) + 4 * pairs };
}

// ---------------------------------------------------------------------------
// Maps

// Similarity parameters to a row-major 3x4 map (section 4.9), binary64.
function similarityMap(q, out, at) {
  const q0 = q[0], q1 = q[1], q2 = q[2];
  const t2 = q0 * q0 + q1 * q1 + q2 * q2;
  let a, b;
  if (t2 >= 1e-12) {
    const th = Math.sqrt(t2);
    a = Math.sin(th) / th;
    b = (1 - Math.cos(th)) / t2;
  } else {
    a = 1 - t2 / 6;
    b = 0.5 - t2 / 24;
  }
  const S = [0, -q2, q1, q2, 0, -q0, -q1, q0, 0];
  const sc = Math.exp(q[6]);
  for (let r = 0; r < 3; r++) {
    for (let c = 0; c < 3; c++) {
      let s2 = 0;
      for (let k = 0; k < 3; k++) s2 += S[3 * r + k] * S[3 * k + c];
      const m = (r === c ? 1 : 0) + a * S[3 * r + c] + b * s2;
      out[at + 4 * r + c] = sc * m;
    }
    out[at + 4 * r + 3] = q[3 + r];
  }
}

// ---------------------------------------------------------------------------
// Stream decoding: version 1, 2, 4, 5, 6 streams (a whole file, or a window's stream).

// ctx: { bytes, view, budget, limits, draco, inner: null | {N, T, fps, M} , tris }
function decodeModelStream(ctx, start, end, inner) {
  const { bytes, view, budget, limits } = ctx;
  const { major, minor } = readFileHeader(bytes, view, start, end, (m) => m >= 1 && m <= 8);
  if (inner && major === 3) fail(Status.MALFORMED, 'a version 3 stream inside a window');
  const chunks = walkChunks(bytes, start + 12, end, KNOWN_TYPES, null, null);
  const byType = new Map();
  for (const c of chunks) byType.set(c.type, c);
  if (inner && major >= 4) fail(Status.MALFORMED, `a version ${major} stream inside a window`);
  if (inner && (byType.has('TOPO') || byType.has('META'))) fail(Status.MALFORMED, 'TOPO or META inside a window');
  // Step 3: required chunks, then chunks the version does not allow.
  const parts2 = major === 2 || major >= 4;
  const rans = major >= 5; // width 8 in any array (section 3.1)
  const references = major >= 6; // PALN map references (section 4.9)
  const history = () => (major >= 7 ? new TableHistory(budget) : null); // width 8 modes 3 to 5
  ctx.rans = rans;
  ctx.history = history;
  ctx.major = major;
  const required = inner ? ['HEAD', 'MEAN', 'BASE', 'COEF'] : ['HEAD', 'TOPO', 'MEAN', 'BASE', 'COEF'];
  if (parts2) required.push('PART');
  for (const t of required) if (!byType.has(t)) fail(Status.MISSING_CHUNK, `no ${t} chunk`);
  if (!parts2 && (byType.has('PART') || byType.has('PALN'))) fail(Status.MALFORMED, 'PART or PALN in a version 1 file');
  // Step 4: HEAD and the limits.
  const head = parseHead(ctx, byType.get('HEAD'), major);
  checkHeadLimits(head, limits);
  if (inner) {
    if (head.N !== inner.N || head.T !== inner.T || head.fps !== inner.fps || head.M !== inner.M) {
      fail(Status.MALFORMED, 'window HEAD disagrees with the file');
    }
  }
  if (head.aligned && !byType.has('ALGN')) fail(Status.MISSING_CHUNK, 'aligned flag without ALGN');
  if (!head.aligned && byType.has('ALGN')) fail(Status.MALFORMED, 'ALGN without the aligned flag');
  // Step 5: payloads.
  const { N, M, T, K } = head;
  let tris = ctx.tris;
  if (!inner) {
    const tc = byType.get('TOPO');
    tris = decodeTopo(new Reader(bytes, view, tc.start, tc.end), N, T, ctx.draco, budget);
    ctx.tris = tris;
  }
  let globalMaps = null;
  if (head.aligned) {
    const c = byType.get('ALGN');
    const r = new Reader(bytes, view, c.start, c.end);
    const planar = readQuantized(r, 12, M, budget, null, rans);
    r.expectEnd('ALGN');
    globalMaps = planarToFrameMajor(planar, 12, M, budget);
  }
  // The part table.
  let parts;
  if (parts2) {
    parts = readPartTable(ctx, byType.get('PART'), N, M, K);
  } else {
    const ids = new Uint32Array(N);
    for (let i = 0; i < N; i++) ids[i] = i;
    const w = new Float32Array(N).fill(1);
    parts = [{ n: N, k: K, flags: 0, ids, weights: w, shared: false }];
  }
  // Mesh prediction context (versions 4 and 5).
  let nb = null;
  if (major >= 4) {
    nb = ctx.neighbours || (ctx.neighbours = buildNeighbours(N, tris, budget));
  }
  const meanTables = history(), baseTables = history(), coefTables = history();
  const rMean = new Reader(bytes, view, byType.get('MEAN').start, byType.get('MEAN').end);
  const rBase = new Reader(bytes, view, byType.get('BASE').start, byType.get('BASE').end);
  const rCoef = new Reader(bytes, view, byType.get('COEF').start, byType.get('COEF').end);
  for (const p of parts) {
    let mesh = null;
    if (nb) {
      const lists = buildPartLists(nb, N, p.ids, p.n, budget);
      budget.addWork(3 * (p.k + 1) * lists.pairs);
      mesh = { lists, welded: major >= 8, weldedLists: null };
      if (p.rep) {
        mesh.weldedLists = buildWeldedLists(nb, N, p.ids, p.n, p.rep, budget);
        budget.addWork(3 * (p.k + 1) * mesh.weldedLists.pairs);
      }
    }
    const mean = readQuantized(rMean, 3, p.n, budget, mesh, rans, null, null, meanTables);
    p.mean = planarToInterleaved(mean, 1, p.n, budget)[0];
    const base = readQuantized(rBase, 3 * p.k, p.n, budget, mesh, rans, null, null, baseTables);
    p.bases = planarToInterleaved(base, p.k, p.n, budget);
    if (mesh) budget.release(mesh.lists.bytes);
    if (mesh && mesh.weldedLists) budget.release(mesh.weldedLists.bytes + 4 * p.n);
    p.rep = null;
    const coef = readQuantized(rCoef, p.k, M, budget, null, rans, null, null, coefTables);
    p.coefficients = planarToFrameMajor(coef, p.k, M, budget);
  }
  for (const h of [meanTables, baseTables, coefTables]) if (h) h.release();
  rMean.expectEnd('MEAN');
  rBase.expectEnd('BASE');
  rCoef.expectEnd('COEF');
  // PALN against the parts' flags.
  const needPaln = parts.some((p) => p.flags & 1);
  const pc = byType.get('PALN');
  if (needPaln && !pc) fail(Status.MISSING_CHUNK, 'a part needs PALN');
  if (!needPaln && pc) fail(Status.MALFORMED, 'PALN without a part that needs it');
  if (pc) {
    const r = new Reader(bytes, view, pc.start, pc.end);
    const kept = new Array(parts.length).fill(null); // version 6: each aligned part's integers
    const mapTables = history();
    for (let index = 0; index < parts.length; index++) {
      const p = parts[index];
      if (!(p.flags & 1)) continue;
      const R = p.flags & 2 ? 7 : 12;
      let reference = null;
      let keep = null;
      if (references) {
        const source = r.u32();
        const mask = r.u16();
        if (source === 0) {
          if (mask !== 0) fail(Status.MALFORMED, 'a map reference mask without a source');
        } else {
          const from = source - 1;
          if (from >= index) fail(Status.MALFORMED, 'a map reference to a part not before this one');
          const f = parts[from].flags;
          if (!(f & 1)) fail(Status.MALFORMED, 'a map reference to a part without its own maps');
          if ((f & 2) !== (p.flags & 2)) fail(Status.MALFORMED, 'a map reference to maps of another kind');
          if (mask === 0 || mask >>> R !== 0) fail(Status.MALFORMED, `map reference mask ${mask}`);
          reference = { values: kept[from].values, steps: kept[from].steps, mask };
        }
        keep = {};
        kept[index] = keep;
      }
      if (p.flags & 2) {
        const planar = readQuantized(r, R, M, budget, null, rans, reference, keep, mapTables);
        const maps = budget.f32(12 * M);
        const q = new Float64Array(7);
        for (let k = 0; k < M; k++) {
          for (let e = 0; e < 7; e++) q[e] = planar[e * M + k];
          if (!(Math.abs(q[6]) < 80)) fail(Status.MALFORMED, 'similarity log-scale out of range');
          similarityMap(q, maps, 12 * k);
        }
        budget.release(4 * planar.length);
        p.maps = maps;
      } else {
        const planar = readQuantized(r, R, M, budget, null, rans, reference, keep, mapTables);
        p.maps = planarToFrameMajor(planar, 12, M, budget);
      }
    }
    for (const k of kept) if (k) budget.release(4 * (k.values.length + k.steps.length));
    if (mapTables) mapTables.release();
    r.expectEnd('PALN');
  }
  for (const p of parts) if (!p.maps) p.maps = globalMaps;
  // META (outer streams only).
  let metadata = {};
  if (!inner && byType.has('META')) metadata = parseMeta(ctx, byType.get('META'));
  return { major, minor, head, parts, metadata, aligned: parts.some((p) => p.maps) };
}

function parseHead(ctx, c, major) {
  const r = new Reader(ctx.bytes, ctx.view, c.start, c.end);
  if (r.remaining() < (major === 3 ? 28 : 24)) fail(Status.MALFORMED, 'HEAD too short');
  const N = r.u32();
  const M = r.u32();
  const T = r.u32();
  const fps = r.f32();
  const method = r.u8();
  const flags = r.u8();
  r.u16();
  const K = r.u32();
  const W = major === 3 ? r.u32() : 1;
  if (N < 1) fail(Status.MALFORMED, 'vertex count 0');
  if (M < 1) fail(Status.MALFORMED, 'frame count 0');
  if (!(fps > 0) || fps === Infinity) fail(Status.MALFORMED, 'frames per second not finite and > 0');
  const wantMethod = major === 1 ? 0 : major === 3 ? 2 : 1;
  if (method !== wantMethod) fail(Status.MALFORMED, `method ${method} in version ${major}`);
  return { N, M, T, fps, method, flags, aligned: (flags & 1) === 1, K, W, major };
}

// After the field checks of parseHead: the limits, then the checks that
// relate fields (the reference's order: a HEAD over a limit that also has
// K > M, or a bad window count, is LIMIT_EXCEEDED).
function checkHeadLimits(head, limits) {
  if (head.N > limits.maxVertices) fail(Status.LIMIT_EXCEEDED, 'vertex count over the limit');
  if (head.M > limits.maxFrames) fail(Status.LIMIT_EXCEEDED, 'frame count over the limit');
  if (head.T > limits.maxTriangles) fail(Status.LIMIT_EXCEEDED, 'triangle count over the limit');
  if (head.major === 1 && head.K > head.M) fail(Status.MALFORMED, 'K > M');
  if (head.major === 3) {
    if (head.flags & 1) fail(Status.MALFORMED, 'aligned flag in a version 3 HEAD');
    if (head.W < 1 || head.W > head.M) fail(Status.MALFORMED, 'window count out of range');
  }
}

function readPartTable(ctx, c, N, M, K) {
  const { bytes, view, budget } = ctx;
  const r = new Reader(bytes, view, c.start, c.end);
  const P = r.u32();
  if (P < 1 || P > N) fail(Status.MALFORMED, `part count ${P}`);
  r.need(9 * P);
  const parts = [];
  let total = 0, ksum = 0;
  for (let i = 0; i < P; i++) {
    const n = r.u32();
    const k = r.u32();
    const flags = r.u8();
    if (n < 1 || n > N) fail(Status.MALFORMED, `part ${i} vertex count ${n}`);
    if (k > M) fail(Status.MALFORMED, `part ${i} component count ${k} > M`);
    if ((flags & 2) && !(flags & 1)) fail(Status.MALFORMED, `part ${i} similarity flag without own maps`);
    total += n;
    ksum += k;
    parts.push({ n, k, flags, offset: 0 });
  }
  if (ksum !== K) fail(Status.MALFORMED, 'the parts\' component counts do not sum to K');
  if (total < N) fail(Status.MALFORMED, 'fewer memberships than vertices');
  budget.charge(8 * total);
  const partTables = ctx.history();
  const ids = readQuantized(r, 1, total, budget, null, ctx.rans, null, null, partTables);
  const weights = readQuantized(r, 1, total, budget, null, ctx.rans, null, null, partTables);
  // Version 8: each membership's twin offset (section 4.8).
  const twins = ctx.major >= 8 ? readQuantized(r, 1, total, budget, null, ctx.rans, null, null, partTables) : null;
  if (partTables) partTables.release();
  r.expectEnd('PART');
  // ids: integers in [0, N), distinct within a part
  budget.charge(4 * N);
  const mark = new Int32Array(N).fill(-1);
  const wsum = new Float32Array(N);
  let off = 0;
  for (let i = 0; i < P; i++) {
    const p = parts[i];
    p.offset = off;
    p.ids = new Uint32Array(p.n);
    for (let j = 0; j < p.n; j++) {
      const v = ids[off + j];
      if (!(v >= 0 && v < N && Math.floor(v) === v)) fail(Status.MALFORMED, `part ${i} vertex id ${v}`);
      if (mark[v] === i) fail(Status.MALFORMED, `part ${i} repeats vertex ${v}`);
      mark[v] = i;
      p.ids[j] = v;
    }
    p.rep = null;
    if (twins) {
      let any = false;
      for (let j = 0; j < p.n; j++) {
        const t = twins[off + j];
        if (!(t >= 0 && t <= j && Math.floor(t) === t)) fail(Status.MALFORMED, `part ${i} twin offset ${t}`);
        if (t !== 0) any = true;
      }
      if (any) {
        budget.charge(4 * p.n); // released once MEAN and BASE are decoded
        p.rep = new Uint32Array(p.n);
        for (let j = 0; j < p.n; j++) {
          const t = twins[off + j];
          p.rep[j] = t ? p.rep[j - t] : j;
        }
      }
    }
    off += p.n;
  }
  for (let m = 0; m < total; m++) {
    const w = weights[m];
    if (!(w > 0) || w === Infinity) fail(Status.MALFORMED, 'blend weight not finite and > 0');
  }
  const count = new Uint32Array(N);
  for (let m = 0; m < total; m++) {
    const v = ids[m];
    count[v]++;
    wsum[v] = wsum[v] + weights[m];
  }
  for (let v = 0; v < N; v++) if (count[v] === 0) fail(Status.MALFORMED, `vertex ${v} in no part`);
  for (const p of parts) {
    p.weights = new Float32Array(p.n);
    let shared = false;
    for (let j = 0; j < p.n; j++) {
      const v = p.ids[j];
      p.weights[j] = weights[p.offset + j] / wsum[v];
      if (count[v] > 1) shared = true;
    }
    p.shared = shared;
  }
  return parts;
}

function parseMeta(ctx, c) {
  // Ancillary and never needed to decode: entries are read while they fit;
  // a damaged tail is ignored (the reference accepts it too).
  const { bytes, view } = ctx;
  const td = new TextDecoder('utf-8');
  const out = {};
  let p = c.start;
  const end = c.end;
  while (end - p >= 2) {
    const ks = view.getUint16(p, true);
    if (end - p - 2 < ks + 4) break;
    const key = td.decode(bytes.subarray(p + 2, p + 2 + ks));
    const vs = view.getUint32(p + 2 + ks, true);
    const v0 = p + 6 + ks;
    if (vs > end - v0) break;
    out[key] = td.decode(bytes.subarray(v0, v0 + vs));
    p = v0 + vs;
  }
  return out;
}

// planar runs (R = 3k, L = n; run 3j + c) -> k arrays of 3n interleaved xyz
function planarToInterleaved(planar, k, n, budget) {
  const out = [];
  for (let j = 0; j < k; j++) {
    const a = budget.f32(3 * n);
    for (let c = 0; c < 3; c++) {
      const b = (3 * j + c) * n;
      for (let i = 0; i < n; i++) a[3 * i + c] = planar[b + i];
    }
    out.push(a);
  }
  budget.release(4 * planar.length);
  return out;
}

// planar runs (R runs of L frames) -> frame-major L x R
function planarToFrameMajor(planar, R, L, budget) {
  const out = budget.f32(R * L);
  for (let e = 0; e < R; e++) {
    const b = e * L;
    for (let k = 0; k < L; k++) out[k * R + e] = planar[b + k];
  }
  budget.release(4 * planar.length);
  return out;
}

// ---------------------------------------------------------------------------
// Version 3 (section 4.10)

function decodeWindowedFile(ctx) {
  const { bytes, view, limits, budget } = ctx;
  const end = bytes.length;
  let head = null, tris = null, index = null;
  let windowsSeen = 0;
  const windows = [];
  let metadata = {};
  walkChunks(bytes, 12, end, KNOWN_TYPES_V3, new Set(['WIND']), (c) => {
    switch (c.type) {
      case 'HEAD':
        head = parseHead(ctx, c, 3);
        checkHeadLimits(head, limits);
        break;
      case 'TOPO':
        tris = decodeTopo(new Reader(bytes, view, c.start, c.end), head.N, head.T, ctx.draco, budget);
        ctx.tris = tris;
        break;
      case 'WNDX': {
        if (!tris) fail(Status.MISSING_CHUNK, 'WNDX before TOPO');
        const len = c.end - c.start;
        if (len !== 24 * head.W) fail(Status.MALFORMED, 'WNDX length is not 24 W');
        const r = new Reader(bytes, view, c.start, c.end);
        index = [];
        let first = 0, offset = c.next, total = 0;
        for (let w = 0; w < head.W; w++) {
          const firstFrame = r.u32();
          const frameCount = r.u32();
          const off = r.u64();
          const size = r.u64();
          if (firstFrame !== first) fail(Status.MALFORMED, `window ${w} first frame`);
          if (frameCount < 1) fail(Status.MALFORMED, `window ${w} frame count 0`);
          if (off !== offset) fail(Status.MALFORMED, `window ${w} offset`);
          if (size < 25) fail(Status.MALFORMED, `window ${w} size`);
          total += frameCount;
          first += frameCount;
          offset += size;
          index.push({ firstFrame, frameCount, offset: off, size });
        }
        if (total !== head.M) fail(Status.MALFORMED, 'window frame counts do not sum to M');
        break;
      }
      case 'WIND': {
        if (!tris) fail(Status.MISSING_CHUNK, 'WIND before TOPO');
        if (!index) fail(Status.MISSING_CHUNK, 'WIND before WNDX');
        if (windowsSeen >= head.W) fail(Status.MALFORMED, 'more WIND chunks than windows');
        const e = index[windowsSeen];
        if (e.offset !== c.header || e.size !== c.next - c.header) fail(Status.MALFORMED, 'WIND offset or size differs from WNDX');
        const model = decodeModelStream(ctx, c.start, c.end,
          { N: head.N, T: head.T, fps: head.fps, M: e.frameCount });
        windows.push({ firstFrame: e.firstFrame, frameCount: e.frameCount, model });
        windowsSeen++;
        break;
      }
      case 'META':
        metadata = parseMeta(ctx, c);
        break;
      case 'MEND': {
        if (!tris || !index) fail(Status.MISSING_CHUNK, 'no TOPO or WNDX');
        if (windowsSeen < head.W) fail(Status.MISSING_CHUNK, 'fewer WIND chunks than windows');
        let ks = 0;
        for (const w of windows) ks += w.model.head.K;
        if (ks !== head.K) fail(Status.MALFORMED, 'HEAD component count is not the windows\' sum');
        break;
      }
      case 'ALGN': case 'MEAN': case 'BASE': case 'COEF': case 'PART': case 'PALN':
        fail(Status.MALFORMED, `${c.type} at the top level of a version 3 file`);
        break;
      default:
        break; // unknown ancillary
    }
  });
  return { head, tris, windows, metadata };
}

// ---------------------------------------------------------------------------
// Draco module (Node default: draco3d, created once)

let defaultDracoPromise = null;
let defaultDracoModule = null;
const poisoned = new WeakSet();
function defaultDraco() {
  if (!defaultDracoPromise) {
    defaultDracoPromise = import('draco3d')
      .then((m) => (m.default || m).createDecoderModule({}))
      .then((m) => (defaultDracoModule = m))
      .catch(() => null);
  }
  return defaultDracoPromise;
}
function poisonDraco(M) {
  poisoned.add(M);
  if (M === defaultDracoModule) {
    defaultDracoModule = null;
    defaultDracoPromise = null; // a fresh module for the next file
  }
}

function needsDraco(bytes) {
  // Cheap pre-scan: any TOPO chunk with coder 1 or 2 (at the top level).
  if (bytes.length < 12) return false;
  let pos = 12;
  while (pos + 13 <= bytes.length) {
    const len = (bytes[pos + 4] | (bytes[pos + 5] << 8) | (bytes[pos + 6] << 16) | (bytes[pos + 7] << 24)) >>> 0;
    if (fourcc(bytes, pos) === 'TOPO') return len > 0 && bytes[pos + 9] !== 0;
    if (len > bytes.length - pos - 13) return false;
    pos += 13 + len;
  }
  return false;
}

// ---------------------------------------------------------------------------
// WebAssembly SIMD kernels for the per-frame path (web/kernel/recon.c). The
// JS path below computes the same bits and is used where WebAssembly SIMD is
// missing, or with options.wasm === false.

let kernelPromise = null;
function kernelModule() {
  if (!kernelPromise) {
    kernelPromise = (async () => {
      if (typeof WebAssembly !== 'object' || typeof atob !== 'function') return null;
      const text = atob(RECON_WASM_BASE64);
      const bytes = new Uint8Array(text.length);
      for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
      if (!WebAssembly.validate(bytes)) return null; // no SIMD-128
      return WebAssembly.compile(bytes);
    })().catch(() => null);
  }
  return kernelPromise;
}

const align16 = (x) => (x + 15) & ~15;

// Copies the decoder's tables into a wasm memory of their own, in the
// kernels' planar layout, and instantiates the kernels over it.
async function attachKernel(dec, module) {
  const N = dec._N;
  let maxN4 = 0;
  let bytes = 0;
  const mapsSeen = new Map();
  const plan = [];
  for (const w of dec._win) {
    for (const p of w.parts) {
      const n4 = (p.n + 3) & ~3;
      const len16 = (3 * n4 + 15) & ~15;
      maxN4 = Math.max(maxN4, len16);
      const r = { n: p.n, n4, len16, k: p.k, identity: p.identity, mean: 0, bases: 0, coef: 0, maps: 0, w: 0, o3: 0 };
      r.meanAt = bytes; bytes = align16(bytes + 4 * len16);
      r.basesAt = bytes; bytes = align16(bytes + 4 * len16 * p.k);
      r.coefAt = bytes; bytes = align16(bytes + 4 * p.coefficients.length);
      if (p.maps) {
        if (mapsSeen.has(p.maps)) r.mapsAt = mapsSeen.get(p.maps);
        else { r.mapsAt = bytes; mapsSeen.set(p.maps, bytes); bytes = align16(bytes + 4 * p.maps.length); r.ownMaps = true; }
      } else r.mapsAt = -1;
      r.wAt = bytes; bytes = align16(bytes + 4 * p.n);
      r.o3At = bytes; bytes = align16(bytes + 4 * p.n);
      plan.push([p, r]);
    }
  }
  const scratchA = bytes; bytes = align16(bytes + 4 * maxN4);
  const scratchB = bytes; bytes = align16(bytes + 4 * maxN4);
  const outAt = bytes; bytes = align16(bytes + 12 * N + 16);
  const reserve = 1 << 17; // the kernels' stack and data lie below __heap_base
  const total = reserve + bytes;
  if (total > 0xffff0000) return; // past wasm32's reach: stay on the JS path
  const memory = new WebAssembly.Memory({ initial: Math.ceil(total / 65536) });
  // Synchronous where allowed (Node, workers): in Node 20 an awaited
  // WebAssembly.instantiate of the compiled module now and then never
  // settled (web/test/topology.test.mjs stalled, idle, inside this call in
  // about 1 run of 8; 0 of 40 since). Browsers that refuse a synchronous
  // instance on their main thread get the asynchronous form.
  let instance;
  try {
    instance = new WebAssembly.Instance(module, { env: { memory } });
  } catch {
    instance = await WebAssembly.instantiate(module, { env: { memory } });
  }
  const base = align16(instance.exports.__heap_base.value);
  if (base > reserve) return;
  const f32 = new Float32Array(memory.buffer);
  const u32 = new Uint32Array(memory.buffer);
  const at = (x) => reserve + x;
  for (const [p, r] of plan) {
    const n = p.n, n4 = r.n4;
    r.mean = at(r.meanAt); r.bases = at(r.basesAt); r.coef = at(r.coefAt);
    r.maps = r.mapsAt < 0 ? 0 : at(r.mapsAt);
    r.w = at(r.wAt); r.o3 = at(r.o3At);
    const toPlanar = (src, dst) => {
      for (let v = 0; v < n; v++) {
        f32[dst + v] = src[3 * v];
        f32[dst + n4 + v] = src[3 * v + 1];
        f32[dst + 2 * n4 + v] = src[3 * v + 2];
      }
    };
    toPlanar(p.mean, r.mean >> 2);
    // bases: planar, then blocked by 16 coordinates with the k bases side by side
    const plane = new Float32Array(r.len16);
    const b0 = r.bases >> 2, kk = p.k;
    for (let j = 0; j < kk; j++) {
      const e = p.bases[j];
      for (let v = 0; v < n; v++) { plane[v] = e[3 * v]; plane[n4 + v] = e[3 * v + 1]; plane[2 * n4 + v] = e[3 * v + 2]; }
      for (let i = 0; i < r.len16; i++) f32[b0 + (i >> 4) * 16 * kk + j * 16 + (i & 15)] = plane[i];
    }
    f32.set(p.coefficients, r.coef >> 2);
    if (r.ownMaps) f32.set(p.maps, r.maps >> 2);
    f32.set(p.weights, r.w >> 2);
    for (let j = 0; j < n; j++) u32[(r.o3 >> 2) + j] = 3 * p.ids[j];
    p.kernel = r;
  }
  dec._kx = instance.exports;
  dec._kf32 = f32;
  dec._kA = at(scratchA);
  dec._kB = at(scratchB);
  dec._kOut = at(outAt);
}

// ---------------------------------------------------------------------------
// The decoder

class Decoder {
  constructor(file, limits) {
    this._file = file;
    const head = file.head;
    this.info = file.info;
    this.triangles = file.tris;
    this.windows = file.windowsPublic;
    this._N = head.N;
    this._M = head.M;
    this._fps = head.fps;
    this._win = file.windowsInternal;
    let maxN = 0;
    for (const w of this._win) for (const p of w.parts) maxN = Math.max(maxN, p.n);
    this._q = new Float32Array(3 * maxN);
    this._q2 = new Float32Array(3 * maxN);
    this._tmp = null; // for decodeTime across frames
    this._firsts = new Uint32Array(this._win.map((w) => w.firstFrame));
    this._kx = null; // the wasm kernels, once attached (attachKernel)
  }

  _windowOf(frame) {
    const f = this._firsts;
    let lo = 0, hi = f.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (f[mid] <= frame) lo = mid; else hi = mid - 1;
    }
    return this._win[lo];
  }

  _checkOut(out) {
    const need = 3 * this._N;
    if (out === undefined || out === null) return new Float32Array(need);
    if (!(out instanceof Float32Array)) fail(Status.INVALID_ARGUMENT, 'out must be a Float32Array');
    if (out.length < need) fail(Status.BUFFER_TOO_SMALL, `out holds ${out.length} floats, ${need} needed`);
    return out;
  }

  /** Reconstructs frame `frame` into out (Float32Array(3N), allocated if absent). */
  decodeFrame(frame, out) {
    if (typeof frame !== 'number' || !Number.isInteger(frame) || frame < 0 || frame >= this._M) {
      fail(Status.OUT_OF_RANGE, `frame ${frame} outside 0..${this._M - 1}`);
    }
    out = this._checkOut(out);
    if (this._kx) {
      this._kFrame(frame);
      out.set(this._kf32.subarray(this._kOut >> 2, (this._kOut >> 2) + 3 * this._N));
      return out;
    }
    const w = this._windowOf(frame);
    const k = frame - w.firstFrame;
    const parts = w.parts;
    if (parts.length === 1 && parts[0].identity) {
      this._reconstructPart(parts[0], k, out, 0, 1, true);
    } else {
      out.fill(0, 0, 3 * this._N);
      for (let i = 0; i < parts.length; i++) this._reconstructPart(parts[i], k, out, 1, 1, false);
    }
    return out;
  }

  // ---- the wasm path: frames are built in the kernels' memory at _kOut.

  _kPositions(p, k, dst) {
    const r = p.kernel;
    this._kx.positions(dst, r.mean, r.bases, r.coef + 4 * r.k * k, r.k, r.maps ? r.maps + 48 * k : 0, r.n4);
  }

  _kFrame(frame) {
    const x = this._kx;
    const w = this._windowOf(frame);
    const k = frame - w.firstFrame;
    const parts = w.parts;
    if (parts.length === 1 && parts[0].identity) {
      const r = parts[0].kernel;
      this._kPositions(parts[0], k, this._kA);
      x.interleave(this._kOut, this._kA, r.n, r.n4);
      return;
    }
    x.zero(this._kOut, 3 * this._N);
    for (let i = 0; i < parts.length; i++) {
      const r = parts[i].kernel;
      this._kPositions(parts[i], k, this._kA);
      x.blend(this._kOut, this._kA, r.n, r.n4, r.w, r.o3, 1);
    }
  }

  _kBlend(k, alpha) {
    const x = this._kx;
    const w0 = this._windowOf(k);
    if (k + 1 < w0.firstFrame + w0.frameCount) {
      const kl = k - w0.firstFrame;
      const parts = w0.parts;
      const direct = parts.length === 1 && parts[0].identity;
      if (!direct) x.zero(this._kOut, 3 * this._N);
      for (const p of parts) {
        const r = p.kernel;
        this._kPositions(p, kl, this._kA);
        this._kPositions(p, kl + 1, this._kB);
        x.lerp(this._kA, this._kB, r.len16, alpha);
        if (direct) x.interleave(this._kOut, this._kA, r.n, r.n4);
        else x.blend(this._kOut, this._kA, r.n, r.n4, r.w, r.o3, 1);
      }
      return;
    }
    this._kFrame(k);
    x.scale(this._kOut, 3 * this._N, Math.fround(1 - alpha));
    const w1 = this._windowOf(k + 1);
    const kl = k + 1 - w1.firstFrame;
    for (const p of w1.parts) {
      const r = p.kernel;
      this._kPositions(p, kl, this._kA);
      x.blend(this._kOut, this._kA, r.n, r.n4, r.w, r.o3, alpha);
    }
  }

  // Part p's mapped positions at window-local frame k into dst (3n floats):
  // q = m + sum_j c_kj e_j (j increasing), then p = A q + t (section 5).
  _partPositions(p, k, dst) {
    const n3 = 3 * p.n;
    dst.set(p.mean);
    const kk = p.k;
    const coef = p.coefficients;
    const bases = p.bases;
    const cb = k * kk;
    for (let j = 0; j < kk; j++) {
      const c = coef[cb + j];
      const e = bases[j];
      for (let i = 0; i < n3; i++) dst[i] += Math.fround(c * e[i]);
    }
    const maps = p.maps;
    if (maps) {
      const fr = Math.fround;
      const m = k * 12;
      const a0 = maps[m], a1 = maps[m + 1], a2 = maps[m + 2], a3 = maps[m + 3];
      const a4 = maps[m + 4], a5 = maps[m + 5], a6 = maps[m + 6], a7 = maps[m + 7];
      const a8 = maps[m + 8], a9 = maps[m + 9], a10 = maps[m + 10], a11 = maps[m + 11];
      for (let i = 0; i < n3; i += 3) {
        const x = dst[i], y = dst[i + 1], z = dst[i + 2];
        dst[i] = fr(fr(fr(a0 * x) + fr(a1 * y)) + fr(a2 * z)) + a3;
        dst[i + 1] = fr(fr(fr(a4 * x) + fr(a5 * y)) + fr(a6 * z)) + a7;
        dst[i + 2] = fr(fr(fr(a8 * x) + fr(a9 * y)) + fr(a10 * z)) + a11;
      }
    }
  }

  // out[v] += w_j * src[j] for the part's vertices.
  static _accumulate(p, src, wts, out) {
    const ids = p.ids;
    const fr = Math.fround;
    for (let j = 0, i = 0; j < p.n; j++, i += 3) {
      const w = wts[j];
      const o = 3 * ids[j];
      out[o] += fr(w * src[i]);
      out[o + 1] += fr(w * src[i + 1]);
      out[o + 2] += fr(w * src[i + 2]);
    }
  }

  _reconstructPart(p, k, out, _mode, scale, direct) {
    if (direct) {
      this._partPositions(p, k, out);
      return;
    }
    const q = this._q;
    this._partPositions(p, k, q);
    Decoder._accumulate(p, q, scale === 1 ? p.weights : p.scaledWeights(scale), out);
  }

  /** The mesh at `seconds` (mpca_decoder_decode_time). */
  decodeTime(seconds, out) {
    if (typeof seconds !== 'number') fail(Status.INVALID_ARGUMENT, 'seconds must be a number');
    if (!Number.isFinite(seconds)) fail(Status.INVALID_ARGUMENT, `time ${seconds} is not finite`);
    out = this._checkOut(out);
    const M = this._M;
    let f = seconds * this._fps;
    const slack = 0.001;
    if (f < 0) {
      if (f >= -slack) f = 0; else fail(Status.OUT_OF_RANGE, `time ${seconds} before the first frame`);
    }
    if (f > M - 1) {
      if (f <= M - 1 + slack) f = M - 1; else fail(Status.OUT_OF_RANGE, `time ${seconds} after the last frame`);
    }
    let k = Math.floor(f);
    if (k >= M - 1) { k = M - 1; f = k; }
    const alpha = Math.fround(f - k);
    if (alpha === 0) return this.decodeFrame(k, out);
    if (this._kx) {
      this._kBlend(k, alpha);
      out.set(this._kf32.subarray(this._kOut >> 2, (this._kOut >> 2) + 3 * this._N));
      return out;
    }
    this._blend(k, alpha, out);
    return out;
  }

  _blend(k, alpha, out) {
    const w0 = this._windowOf(k);
    if (k + 1 < w0.firstFrame + w0.frameCount) {
      // Same window: per part, p_k + alpha (p_k+1 - p_k), then the blend.
      const kl = k - w0.firstFrame;
      const parts = w0.parts;
      const direct = parts.length === 1 && parts[0].identity;
      if (!direct) out.fill(0, 0, 3 * this._N);
      const a = this._q, b = this._q2;
      for (const p of parts) {
        this._partPositions(p, kl, a);
        this._partPositions(p, kl + 1, b);
        const n3 = 3 * p.n;
        for (let i = 0; i < n3; i++) a[i] = a[i] + Math.fround(alpha * Math.fround(b[i] - a[i]));
        if (direct) out.set(a.subarray(0, n3));
        else Decoder._accumulate(p, a, p.weights, out);
      }
      return;
    }
    // (1 - alpha) p_k, then each part of frame k + 1's window adds alpha w p.
    this.decodeFrame(k, out);
    const n3 = 3 * this._N;
    const b = Math.fround(1 - alpha);
    for (let i = 0; i < n3; i++) out[i] = out[i] * b;
    const w = this._windowOf(k + 1);
    const kl = k + 1 - w.firstFrame;
    for (const p of w.parts) this._reconstructPart(p, kl, out, 1, alpha, false);
  }
}

// `alwaysBlend`: version 2 blends every part, even a single one holding
// every vertex in order (so a -0 coordinate comes out +0, spec section 5);
// versions 1 and 4 write such a part directly.
function makePart(p, alwaysBlend) {
  const cache = { scale: NaN, w: null };
  const part = {
    n: p.n, k: p.k, ids: p.ids, weights: p.weights, mean: p.mean, bases: p.bases,
    coefficients: p.coefficients, maps: p.maps || null, shared: p.shared,
    identity: false,
    scaledWeights(scale) {
      if (cache.scale !== scale) {
        if (!cache.w) cache.w = new Float32Array(p.n);
        for (let j = 0; j < p.n; j++) cache.w[j] = scale * p.weights[j];
        cache.scale = scale;
      }
      return cache.w;
    },
  };
  let identity = !alwaysBlend;
  for (let j = 0; identity && j < p.n; j++) if (p.ids[j] !== j) identity = false;
  part.identity = identity;
  return part;
}

/**
 * Opens an mpca file. bytes: Uint8Array or ArrayBuffer (the whole file).
 * options.limits: { maxVertices, maxFrames, maxTriangles, maxTableBytes, maxMeshPredictionWork };
 * options.draco: an initialised Draco decoder module.
 * Rejects with MpcaError.
 */
export async function createDecoder(bytes, options = {}) {
  if (bytes instanceof ArrayBuffer) bytes = new Uint8Array(bytes);
  else if (ArrayBuffer.isView(bytes) && !(bytes instanceof Uint8Array)) {
    bytes = new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  }
  if (!(bytes instanceof Uint8Array)) fail(Status.INVALID_ARGUMENT, 'bytes must be a Uint8Array or ArrayBuffer');
  options = options || {};
  const limits = resolveLimits(options.limits);
  let draco = options.draco || null;
  if (draco && poisoned.has(draco) && needsDraco(bytes)) {
    fail(Status.INVALID_ARGUMENT, 'this Draco module trapped on an earlier file; pass a fresh one');
  }
  if (!draco && needsDraco(bytes)) draco = await defaultDraco();
  const kernel = options.wasm === false ? null : await kernelModule();
  let decoder;
  try {
    decoder = openSync(bytes, limits, draco);
  } catch (e) {
    if (e instanceof RangeError) fail(Status.OUT_OF_MEMORY, `allocation failed: ${e.message}`);
    throw e;
  }
  if (kernel) {
    try {
      await attachKernel(decoder, kernel);
    } catch (e) {
      if (e instanceof RangeError) { /* no memory for the kernels' copy: stay on the JS path */ } else throw e;
    }
  }
  return decoder;
}

function openSync(bytes, limits, draco) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const ctx = { bytes, view, limits, budget: new Budget(limits), draco, tris: null, neighbours: null };
  const { major, minor } = readFileHeader(bytes, view, 0, bytes.length, (m) => m >= 1 && m <= 8);
  let head, tris, metadata, windowsInternal, aligned, K, partCount, method;
  if (major === 3) {
    const f = decodeWindowedFile(ctx);
    head = f.head;
    tris = f.tris;
    metadata = f.metadata;
    windowsInternal = f.windows.map((w) => ({
      firstFrame: w.firstFrame, frameCount: w.frameCount, parts: w.model.parts.map((p) => makePart(p, w.model.major === 2)),
    }));
    aligned = f.windows.some((w) => w.model.aligned);
    K = head.K;
    partCount = f.windows[0].model.parts.length;
    method = 2;
  } else {
    const m = decodeModelStream(ctx, 0, bytes.length, null);
    head = m.head;
    tris = ctx.tris;
    metadata = m.metadata;
    windowsInternal = [{ firstFrame: 0, frameCount: head.M, parts: m.parts.map((p) => makePart(p, m.major === 2)) }];
    aligned = m.aligned;
    K = head.K;
    partCount = m.parts.length;
    method = head.method;
  }
  const info = Object.freeze({
    versionMajor: major,
    versionMinor: minor,
    vertexCount: head.N,
    triangleCount: head.T,
    frameCount: head.M,
    framesPerSecond: head.fps,
    componentCount: K,
    partCount,
    method,
    aligned,
    windowCount: windowsInternal.length,
    fileBytes: bytes.length,
    metadata: Object.freeze(metadata),
  });
  const windowsPublic = windowsInternal.map((w) => Object.freeze({
    firstFrame: w.firstFrame,
    frameCount: w.frameCount,
    parts: Object.freeze(w.parts.map((p) => Object.freeze({
      vertices: p.ids, weights: p.weights, mean: p.mean, bases: p.bases,
      coefficients: p.coefficients, maps: p.maps,
    }))),
  }));
  return new Decoder({ head, tris, info, windowsInternal, windowsPublic }, limits);
}

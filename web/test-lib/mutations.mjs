// Damaged variants of a file, for the corrupt-input tests (not a test file).
import { createDecoder, MpcaError } from '../mpca.js';
import { listChunks, makeChunk, fixCrc, concat } from './common.mjs';

// Byte ranges of a chunk's payload that belong to a third-party coder's body:
// zstd frames after their header, Draco data after its header. Damage there
// behind a valid CRC tests libzstd/libdraco against fzstd/draco3d rather than
// the mpca decoders, so it is reported apart (opaque: true).
function opaqueRanges(bytes, c) {
  const ranges = [];
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const end = c.payload + c.length;
  if (c.type === 'TOPO' && c.length >= 5 && bytes[c.payload] !== 0) {
    const size = dv.getUint32(c.payload + 1, true);
    ranges.push([c.payload + 5 + 11, Math.min(end, c.payload + 5 + size)]);
  }
  for (let i = c.payload + 4; i + 4 <= end; i++) {
    if (bytes[i] === 0x28 && bytes[i + 1] === 0xb5 && bytes[i + 2] === 0x2f && bytes[i + 3] === 0xfd) {
      const size = dv.getUint32(i - 4, true);
      if (size >= 6 && i + size <= end) {
        ranges.push([i + 6, i + size]);
        i += size - 1;
      }
    }
  }
  return ranges;
}

function inRanges(ranges, at) {
  return ranges.some(([a, b]) => at >= a && at < b);
}

function payloadFlips(out, bytes, c, outer, label) {
  const opaque = opaqueRanges(bytes, c);
  const step = Math.max(1, Math.floor(c.length / 40));
  for (let o = 0; o < c.length; o++) {
    const isOpaque = inRanges(opaque, c.payload + o);
    if (isOpaque && o % step !== 0) continue;
    for (const mask of isOpaque ? [0x01, 0xff] : [0x01, 0x10, 0x80]) {
      const b = flip(bytes, c.payload + o, mask);
      fixCrc(b, c.header);
      if (outer) fixCrc(b, outer.header);
      out.push({ name: `${label}: payload byte ${o} ^ ${mask}, CRC fixed`, bytes: b, opaque: isOpaque });
    }
  }
}

function flip(bytes, at, mask) {
  const b = bytes.slice();
  b[at] ^= mask;
  return b;
}

// Every damaged variant of one file: { name, bytes }.
export function mutations(bytes) {
  const out = [];
  for (let n = 0; n < bytes.length; n++) out.push({ name: `prefix ${n}`, bytes: bytes.subarray(0, n) });
  const chunks = listChunks(bytes);
  for (const [ci, c] of chunks.entries()) {
    const end = c.next;
    const positions = new Set([c.header, c.header + 4, c.header + 7, c.header + 8, c.payload,
      c.payload + (c.length >> 1), c.payload + c.length - 1, end - 4, end - 1, (c.header + end) >> 1]);
    for (const at of positions) {
      if (at < c.header || at >= end) continue;
      for (const mask of [0x01, 0x80]) out.push({ name: `chunk ${ci} ${c.type}: byte ${at} ^ ${mask}`, bytes: flip(bytes, at, mask) });
    }
    // Payload damage behind a valid CRC (the decoder's own checks, not the CRC's).
    // Every byte outside zstd/Draco bodies (three bits each); inside them a
    // sample (reported apart). A WIND's payload is handled chunk by chunk below.
    if (c.type !== 'MEND' && c.type !== 'WIND') payloadFlips(out, bytes, c, null, `chunk ${ci} ${c.type}`);
    // Inside a version 3 window: damage an inner chunk, fix both CRCs.
    if (c.type === 'WIND') {
      const inner = listChunks(bytes, c.payload, c.payload + c.length);
      for (let o = 0; o < 12; o++) {
        const b = flip(bytes, c.payload + o, 0x01);
        fixCrc(b, c.header);
        out.push({ name: `WIND ${ci} file header byte ${o} ^ 1, CRC fixed`, bytes: b });
      }
      for (const [ii, ic] of inner.entries()) {
        for (const at of [ic.header, ic.header + 4, ic.header + 8, ic.next - 4, ic.next - 1]) {
          const b = flip(bytes, at, 0x01);
          fixCrc(b, c.header);
          out.push({ name: `WIND ${ci} inner chunk ${ii} ${ic.type}: byte ${at} ^ 1, outer CRC fixed`, bytes: b });
        }
        if (ic.type !== 'MEND') payloadFlips(out, bytes, ic, c, `WIND ${ci} inner chunk ${ii} ${ic.type}`);
      }
      // an inner chunk duplicated
      for (const [ii, ic] of inner.entries()) {
        if (ic.type === 'MEND') continue;
        const body = concat(bytes.subarray(c.payload, ic.next), bytes.subarray(ic.header, ic.next),
          bytes.subarray(ic.next, c.payload + c.length));
        const wind = makeChunk('WIND', bytes[c.header + 8], body);
        out.push({ name: `WIND ${ci} inner chunk ${ii} ${ic.type} duplicated`, bytes: concat(bytes.subarray(0, c.header), wind, bytes.subarray(c.next)) });
      }
    }
    // The chunk duplicated right after itself.
    out.push({ name: `chunk ${ci} ${c.type} duplicated`, bytes: concat(bytes.subarray(0, end), bytes.subarray(c.header, end), bytes.subarray(end)) });
  }
  // Unknown chunks (critical: upper-case-free name with the critical bit; ancillary: bit clear).
  const afterHead = chunks[0].next;
  const mend = chunks[chunks.length - 1].header;
  for (const [where, at] of [['after HEAD', afterHead], ['before MEND', mend]]) {
    const crit = makeChunk('zzZZ', 1, new Uint8Array([1, 2, 3]));
    const anc = makeChunk('zzZZ', 0, new Uint8Array([1, 2, 3]));
    const anc2 = makeChunk('qqqq', 0xfe, new Uint8Array(0));
    out.push({ name: `unknown critical chunk ${where}`, bytes: concat(bytes.subarray(0, at), crit, bytes.subarray(at)) });
    out.push({ name: `unknown ancillary chunk ${where}`, bytes: concat(bytes.subarray(0, at), anc, bytes.subarray(at)) });
    out.push({ name: `unknown ancillary chunk, reserved flag bits, ${where}`, bytes: concat(bytes.subarray(0, at), anc2, bytes.subarray(at)) });
  }
  // Trailing bytes.
  out.push({ name: 'one trailing byte', bytes: concat(bytes, new Uint8Array([0])) });
  out.push({ name: 'a second MEND', bytes: concat(bytes, bytes.subarray(mend)) });
  out.push({ name: '13 trailing bytes', bytes: concat(bytes, new Uint8Array(13).fill(0x5a)) });
  return out;
}

export async function jsStatus(bytes) {
  try {
    await createDecoder(bytes);
    return { status: 0 };
  } catch (e) {
    if (e instanceof MpcaError) return { status: e.status, message: e.message };
    return { status: -1, message: `threw ${e && e.stack}` };
  }
}


// ---- hand-made defects (spec sections 2.2, 4.1, 4.10, 7.1)

function setU16(b, at, v) { new DataView(b.buffer, b.byteOffset, b.byteLength).setUint16(at, v, true); }
function setU32(b, at, v) { new DataView(b.buffer, b.byteOffset, b.byteLength).setUint32(at, v, true); }

function rebuild(header, chunks) {
  return concat(header, ...chunks);
}

function chunkBytes(bytes, c) { return bytes.subarray(c.header, c.next); }
function payloadOf(bytes, c) { return bytes.subarray(c.payload, c.payload + c.length); }

/** Structural defects built from one well-formed file: [{ name, bytes }]. */
export function craftedCases(bytes) {
  const out = [];
  const add = (name, b) => out.push({ name, bytes: b });
  const header = bytes.subarray(0, 12);
  const major = bytes[8];
  const chunks = listChunks(bytes);
  const find = (t) => chunks.find((c) => c.type === t);
  const all = chunks.map((c) => chunkBytes(bytes, c));
  const head = find('HEAD');
  const headPayload = payloadOf(bytes, head);
  const withHead = (payload) => rebuild(header, chunks.map((c) => (c === head ? makeChunk('HEAD', bytes[c.header + 8], payload) : chunkBytes(bytes, c))));
  // Versions relabelled.
  for (const v of [0, 1, 2, 3, 4, 5, 0xffff]) {
    if (v === major) continue;
    const b = bytes.slice();
    setU16(b, 8, v);
    add(`relabelled major ${v}`, b);
  }
  { const b = bytes.slice(); setU16(b, 10, 7); add('minor 7', b); }
  // HEAD shorter / longer.
  add('HEAD cut to 20 bytes', withHead(headPayload.subarray(0, 20)));
  add('HEAD cut to 24 bytes', withHead(headPayload.subarray(0, 24)));
  add('HEAD with 8 appended bytes', withHead(concat(headPayload, new Uint8Array(8).fill(7))));
  for (const [name, at, v] of [['N 0', 0, 0], ['M 0', 4, 0], ['T + 1', 8, -1], ['K + 1', 20, -2], ['K 0', 20, 0],
    ['N huge', 0, 0x7fffffff], ['M huge', 4, 0x7fffffff], ['T huge', 8, 0x7fffffff]]) {
    const p = headPayload.slice();
    const dv = new DataView(p.buffer);
    const cur = dv.getUint32(at, true);
    dv.setUint32(at, v === -1 ? cur + 1 : v === -2 ? cur + 1 : v, true);
    add(`HEAD ${name}`, withHead(p));
  }
  for (const [name, at, v] of [['method 0', 16, 0], ['method 1', 16, 1], ['method 2', 16, 2], ['method 3', 16, 3],
    ['flags ^ 1', 17, -1], ['flags 0xfe', 17, 0xfe | 0], ['reserved 0xff', 18, 0xff]]) {
    const p = headPayload.slice();
    p[at] = v === -1 ? p[at] ^ 1 : v;
    add(`HEAD ${name}`, withHead(p));
  }
  for (const fps of [0, -1, Infinity, NaN]) {
    const p = headPayload.slice();
    new DataView(p.buffer).setFloat32(12, fps, true);
    add(`HEAD fps ${fps}`, withHead(p));
  }
  // Chunks missing, moved, or out of place.
  for (const c of chunks) {
    if (c.type === 'MEND') continue;
    add(`${c.type} removed`, rebuild(header, chunks.filter((d) => d !== c).map((d) => chunkBytes(bytes, d))));
  }
  for (let i = 1; i + 2 < chunks.length; i++) {
    const order = all.slice();
    [order[i], order[i + 1]] = [order[i + 1], order[i]];
    add(`${chunks[i].type} and ${chunks[i + 1].type} swapped`, rebuild(header, order));
  }
  const mendAt = chunks.length - 1;
  for (const t of ['ALGN', 'PART', 'PALN', 'WNDX', 'WIND', 'TOPO', 'COEF']) {
    if (find(t)) continue;
    const extra = makeChunk(t, 1, new Uint8Array(4));
    add(`stray ${t}`, rebuild(header, [...all.slice(0, mendAt), extra, all[mendAt]]));
  }
  add('MEND with a payload', rebuild(header, [...all.slice(0, mendAt), makeChunk('MEND', 1, new Uint8Array(1))]));
  add('MEND not critical', rebuild(header, [...all.slice(0, mendAt), makeChunk('MEND', 0, new Uint8Array(0))]));
  add('a known chunk without the critical bit', rebuild(header, chunks.map((c) => (c === head ? makeChunk('HEAD', 0, headPayload) : chunkBytes(bytes, c)))));
  add('a second META', rebuild(header, [...all.slice(0, mendAt), makeChunk('META', 0, new Uint8Array(0)), makeChunk('META', 0, new Uint8Array(0)), all[mendAt]]));
  add('no chunks', concat(header));
  add('HEAD only', rebuild(header, [all[0]]));
  add('HEAD and MEND', rebuild(header, [all[0], all[mendAt]]));
  // Version 3: windows.
  const winds = chunks.filter((c) => c.type === 'WIND');
  if (winds.length) {
    const w0 = winds[0];
    const inner = payloadOf(bytes, w0);
    const innerChunks = listChunks(inner);
    const innerAll = innerChunks.map((c) => inner.subarray(c.header, c.next));
    // window 0 replaced, and WNDX's sizes and offsets moved to match
    const wndx = find('WNDX');
    const withWind0 = (payload) => {
      const delta = payload.length - w0.length;
      const idx = payloadOf(bytes, wndx).slice();
      const dv = new DataView(idx.buffer);
      for (let e = 0; 24 * e + 24 <= idx.length; e++) {
        if (e === 0) dv.setBigUint64(16, dv.getBigUint64(16, true) + BigInt(delta), true);
        else dv.setBigUint64(24 * e + 8, dv.getBigUint64(24 * e + 8, true) + BigInt(delta), true);
      }
      return rebuild(header, chunks.map((c) => (c === w0 ? makeChunk('WIND', bytes[c.header + 8], payload)
        : c === wndx ? makeChunk('WNDX', bytes[c.header + 8], idx) : chunkBytes(bytes, c))));
    };
    for (const v of [0, 1, 2, 3, 4, 5]) {
      if (v === inner[8]) continue;
      const p = inner.slice();
      setU16(p, 8, v);
      add(`window 0 relabelled ${v}`, withWind0(p));
    }
    { const p = inner.slice(); p[0] = 0; add('window 0 without its magic', withWind0(p)); }
    const innerMend = innerAll.length - 1;
    add('window 0 with a META', withWind0(concat(inner.subarray(0, 12), ...innerAll.slice(0, innerMend), makeChunk('META', 0, new Uint8Array(0)), innerAll[innerMend])));
    add('window 0 with a TOPO', withWind0(concat(inner.subarray(0, 12), ...innerAll.slice(0, innerMend), chunkBytes(bytes, find('TOPO')), innerAll[innerMend])));
    add('window 0 with an unknown critical chunk', withWind0(concat(inner.subarray(0, 12), ...innerAll.slice(0, innerMend), makeChunk('zzZZ', 1, new Uint8Array(0)), innerAll[innerMend])));
    add('window 0 with trailing bytes', withWind0(concat(inner, new Uint8Array(3))));
    add('window 0 cut short', withWind0(inner.subarray(0, inner.length - 1)));
    add('window 0 empty', withWind0(new Uint8Array(0)));
    for (const c of innerChunks) {
      if (c.type === 'MEND' || c.type === 'HEAD') continue;
      add(`window 0 without ${c.type}`, withWind0(concat(inner.subarray(0, 12), ...innerAll.filter((_, i) => innerChunks[i] !== c))));
    }
    // The last window removed (fewer WIND than W).
    add('last WIND removed', rebuild(header, chunks.filter((c) => c !== winds[winds.length - 1]).map((c) => chunkBytes(bytes, c))));
    add('META before the windows', rebuild(header, [...all.slice(0, 3), makeChunk('META', 0, new Uint8Array(0)), ...all.slice(3)]));
    // HEAD window_count changed.
    for (const d of [-1, 1]) {
      const p = headPayload.slice();
      setU32(p, 24, p[24] + d);
      add(`HEAD window_count ${d > 0 ? '+' : ''}${d}`, withHead(p));
    }
  }
  return out;
}

// ---- zstd frame headers (spec section 3): one single-array chunk rebuilt
// with a changed frame. zstdCli: path of the zstd program, to make frames
// that carry a content checksum (skipped when null).
import { decompress } from 'fzstd';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export function zstdFrameCases(bytes, zstdCli) {
  const out = [];
  for (const c of listChunks(bytes)) {
    if (!['ALGN', 'MEAN', 'BASE', 'COEF'].includes(c.type)) continue;
    const p = bytes.subarray(c.payload, c.payload + c.length);
    const dv = new DataView(p.buffer, p.byteOffset, p.byteLength);
    const R = dv.getUint32(0, true);
    const at = 8 + 4 * R + 2;
    if (at + 4 > p.length || p[at - 1] === 0 || p[at - 1] === 8) continue; // no frame, or rANS (width 8)
    const size = dv.getUint32(at, true);
    if (at + 4 + size !== p.length) continue; // one array in the chunk
    const frame = p.subarray(at + 4);
    const rest = frame.subarray(5);
    const fcs1 = frame[4] === 0x20; // single segment, 1-byte content size
    const rebuilt = (fr, extra = new Uint8Array(0)) => {
      const len = new Uint8Array(4);
      new DataView(len.buffer).setUint32(0, fr.length + extra.length, true);
      return concat(bytes.subarray(0, c.header), makeChunk(c.type, bytes[c.header + 8], concat(p.subarray(0, at), len, fr, extra)), bytes.subarray(c.next));
    };
    const add = (name, b) => out.push({ name: `${c.type} zstd: ${name}`, bytes: b });
    const magic = frame.subarray(0, 4);
    if (fcs1) {
      for (const wd of [0x00, 0x50, 0x90, 0xa8, 0xb0, 0xf8]) {
        add(`window descriptor ${wd.toString(16)}`, rebuilt(concat(magic, [0x80, wd, rest[0], 0, 0, 0], rest.subarray(1))));
      }
      add('checksum flag, bogus checksum', rebuilt(concat(magic, [0x24], rest), new Uint8Array([1, 2, 3, 4])));
      add('dictionary id', rebuilt(concat(magic, [0x21, 7], rest)));
      add('reserved bit', rebuilt(concat(magic, [0x28], rest)));
      add('no content size', rebuilt(concat(magic, [0x00, 0x50], rest.subarray(1))));
      add('4-byte content size', rebuilt(concat(magic, [0x80 | 0x20, rest[0], 0, 0, 0], rest.subarray(1))));
      add('content size + 1', rebuilt(concat(magic, [0x20, rest[0] + 1], rest.subarray(1))));
    }
    add('skippable frame after', rebuilt(frame, new Uint8Array([0x50, 0x2a, 0x4d, 0x18, 0, 0, 0, 0])));
    add('skippable frame before', rebuilt(concat([0x50, 0x2a, 0x4d, 0x18, 0, 0, 0, 0], frame)));
    add('two frames', rebuilt(frame, frame));
    add('bad magic', rebuilt(concat([0x29], frame.subarray(1))));
    for (const n of [0, 3, 5, 6, frame.length - 1]) add(`frame cut to ${n} bytes`, rebuilt(frame.subarray(0, n)));
    if (zstdCli) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'mpca-zstd-'));
      try {
        fs.writeFileSync(path.join(dir, 'c.bin'), decompress(frame));
        execFileSync(zstdCli, ['-q', '-f', '--check', '-3', path.join(dir, 'c.bin'), '-o', path.join(dir, 'c.zst')]);
        const good = new Uint8Array(fs.readFileSync(path.join(dir, 'c.zst')));
        add('frame with a content checksum', rebuilt(good));
        const bad = good.slice();
        bad[bad.length - 1] ^= 1;
        add('frame with a wrong content checksum', rebuilt(bad));
      } finally {
        fs.rmSync(dir, { recursive: true, force: true });
      }
    }
  }
  return out;
}

// ---- two defects in one quantized array (which the reference reports
// first: spec 7.1 allows either, mpca.js follows the reference).
export function quantizedOrderCases(bytes) {
  const out = [];
  const c = listChunks(bytes).find((x) => x.type === 'COEF');
  if (!c) return out;
  const base = bytes.slice(c.payload, c.payload + c.length);
  const dv0 = new DataView(base.buffer);
  const R = dv0.getUint32(0, true);
  const at = 8 + 4 * R;
  if (R < 1 || at + 6 > base.length || base[at + 1] === 0) return out;
  const size = dv0.getUint32(at + 2, true);
  if (at + 6 + size !== base.length) return out; // one array in the chunk
  const build = (p) => concat(bytes.subarray(0, c.header), makeChunk('COEF', bytes[c.header + 8], p), bytes.subarray(c.next));
  const setLen = (p, n) => new DataView(p.buffer).setUint32(at + 2, n, true);
  const defects = {
    'run length': (p) => { new DataView(p.buffer).setUint32(4, new DataView(p.buffer).getUint32(4, true) + 1, true); return p; },
    'negative step': (p) => { new DataView(p.buffer).setFloat32(8, -1, true); return p; },
    'NaN step': (p) => { new DataView(p.buffer).setFloat32(8 + 4 * (R - 1), NaN, true); return p; },
    'predictor 9': (p) => { p[at] = 9; return p; },
    'predictor 3': (p) => { p[at] = 3; return p; },
    'width 3': (p) => { p[at + 1] = 3; return p; },
    'packed past the chunk': (p) => { setLen(p, 1e6); return p; },
    'zstd magic': (p) => { p[at + 6] ^= 1; return p; },
    'content size': (p) => { p[at + 6 + 5] ^= 1; return p; },
    'frame cut': (p) => { const x = p.slice(0, p.length - 1); setLen(x, size - 1); return x; },
    'block header': (p) => { p[at + 6 + 8] ^= 0xff; return p; },
    'checksum flag': (p) => { p[at + 6 + 4] |= 4; const x = concat(p, [1, 2, 3, 4]); setLen(x, size + 4); return x; },
  };
  const names = Object.keys(defects);
  for (let i = 0; i < names.length; i++) {
    for (let j = i + 1; j < names.length; j++) {
      // the later field's defect first, so that the earlier one's offsets hold
      let p = defects[names[j]](base.slice());
      p = defects[names[i]](p);
      out.push({ name: `COEF: ${names[i]} + ${names[j]}`, bytes: build(p) });
    }
  }
  return out;
}

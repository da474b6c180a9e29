// Shared helpers of the web tests and the benchmark (not a test file).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync, spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

export const WEB_DIR = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
export const REPO = path.resolve(WEB_DIR, '..');
export const TOOLS_DIR = process.env.MPCA_TOOLS_DIR || path.join(REPO, 'build');
export const ORACLE = process.env.MPCA_ORACLE || path.join(REPO, 'build', 'tests', 'web_oracle');
export const SHARED_CORPUS = process.env.MPCA_SHARED_CORPUS || path.join(REPO, '..', 'shared', 'corpus');
export const CONFORMANCE_DIR = path.join(REPO, 'corpus', 'conformance');
export const GOLDEN_DIR = path.join(REPO, 'corpus', 'golden');

export const tool = (name) => path.join(TOOLS_DIR, name);
export const haveOracle = () => fs.existsSync(ORACLE);
export const haveTools = () => ['mpca-enc', 'mpca-gen'].every((t) => fs.existsSync(tool(t)));
export const haveShared = () => fs.existsSync(SHARED_CORPUS);

export function corpusFiles() {
  const out = [];
  for (const dir of [CONFORMANCE_DIR, GOLDEN_DIR]) {
    if (!fs.existsSync(dir)) continue;
    for (const f of fs.readdirSync(dir).sort()) if (f.endsWith('.mpca')) out.push(path.join(dir, f));
  }
  return out;
}

export function readVectors() {
  const text = fs.readFileSync(path.join(CONFORMANCE_DIR, 'vectors.txt'), 'utf8');
  const out = new Map();
  for (const line of text.split('\n')) {
    if (!line.trim() || line.startsWith('#')) continue;
    const [sha, n, m, file] = line.trim().split(/\s+/);
    out.set(file, { sha, n: Number(n), m: Number(m) });
  }
  return out;
}

export function tempDir(prefix = 'mpca-web-') {
  return fs.mkdtempSync(path.join(os.tmpdir(), prefix));
}

// ---- oracle

/** Status numbers of the reference decoder for many files (one process). */
export function oracleStatuses(paths) {
  const r = spawnSync(ORACLE, ['status'], { input: paths.join('\n') + '\n', maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`web_oracle status failed: ${r.stderr}`);
  const out = new Map();
  for (const line of r.stdout.toString().split('\n')) {
    const m = /^(\d+) (.*)$/.exec(line);
    if (m) out.set(m[2], Number(m[1]));
  }
  return paths.map((p) => {
    if (!out.has(p)) throw new Error(`web_oracle gave no status for ${p}`);
    return out.get(p);
  });
}

export function oracleFrames(file, tmp) {
  const out = path.join(tmp, `frames-${path.basename(file)}.bin`);
  const text = execFileSync(ORACLE, ['frames', file, out]).toString().trim();
  const [n, m] = text.split(/\s+/).map(Number);
  const b = fs.readFileSync(out);
  fs.unlinkSync(out);
  return { n, m, data: new Float32Array(b.buffer, b.byteOffset, b.byteLength / 4) };
}

export function oracleTime(file, seconds, tmp) {
  const out = path.join(tmp, `time-${path.basename(file)}.bin`);
  execFileSync(ORACLE, ['time', file, String(seconds), out], { stdio: ['ignore', 'pipe', 'pipe'] });
  const b = fs.readFileSync(out);
  fs.unlinkSync(out);
  return new Float32Array(b.buffer, b.byteOffset, b.byteLength / 4);
}

// The reference's triangles (mpca_decoder_triangles), 3T indices.
export function oracleTriangles(file, tmp) {
  const out = path.join(tmp, `triangles-${path.basename(file)}.bin`);
  execFileSync(ORACLE, ['triangles', file, out], { stdio: ['ignore', 'pipe', 'pipe'] });
  const b = fs.readFileSync(out);
  fs.unlinkSync(out);
  return new Uint32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
}

// The triangle set with winding: each face rotated to start at its smallest
// index, then sorted (face order and starting corner are not part of the
// format, spec section 4.2).
export function canonicalTriangles(t) {
  const faces = [];
  for (let f = 0; f + 2 < t.length; f += 3) {
    const a = t[f], b = t[f + 1], c = t[f + 2];
    if (a <= b && a <= c) faces.push([a, b, c]);
    else if (b <= a && b <= c) faces.push([b, c, a]);
    else faces.push([c, a, b]);
  }
  faces.sort((x, y) => x[0] - y[0] || x[1] - y[1] || x[2] - y[2]);
  return faces.map((f) => f.join(' ')).join(',');
}

// mpca-info --json of a file: counts and metadata as the reference reads them.
export function referenceInfo(file) {
  return JSON.parse(execFileSync(path.join(TOOLS_DIR, 'mpca-info'), ['--json', file]).toString());
}

// The reference's status for decode_time at `seconds` (0 = OK).
export function oracleTimeStatus(file, seconds, tmp) {
  const out = path.join(tmp, `time-status-${path.basename(file)}.bin`);
  const r = spawnSync(ORACLE, ['time', file, String(seconds), out], { encoding: 'utf8' });
  fs.rmSync(out, { force: true });
  const status = Number(r.stdout.trim());
  if (r.stdout.trim() === '' || !Number.isInteger(status)) throw new Error(`web_oracle time gave no status: ${r.stderr}`);
  return status;
}

export function oracleBench(file, reps) {
  return Number(execFileSync(ORACLE, ['bench', file, String(reps)]).toString().trim().split(/\s+/)[0]);
}

// ---- encoder

/** mpca-gen then mpca-enc; returns the .mpca path. */
export function encodeGenerated(tmp, name, genArgs, encArgs) {
  const pc2 = path.join(tmp, `${name}.pc2`);
  const out = path.join(tmp, `${name}.mpca`);
  if (!fs.existsSync(pc2)) execFileSync(tool('mpca-gen'), ['-o', pc2, '-f', ...genArgs], { stdio: 'pipe' });
  execFileSync(tool('mpca-enc'), [pc2, '-o', out, '-f', '-q', '--threads', '2', ...encArgs], { stdio: 'pipe' });
  return out;
}

export function encodeFile(tmp, name, input, encArgs) {
  const out = path.join(tmp, `${name}.mpca`);
  execFileSync(tool('mpca-enc'), [input, '-o', out, '-f', '-q', '--threads', '2', ...encArgs], { stdio: 'pipe' });
  return out;
}

// ---- container editing (spec section 2.1)

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

export function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

/** The chunks of a well-formed stream: { type, header, length, payload, next }. */
export function listChunks(bytes, start = 0, end = bytes.length) {
  const out = [];
  let pos = start + 12;
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  while (pos + 13 <= end) {
    const type = String.fromCharCode(...bytes.subarray(pos, pos + 4));
    const length = dv.getUint32(pos + 4, true);
    out.push({ type, header: pos, length, payload: pos + 9, next: pos + 13 + length });
    if (type === 'MEND') break;
    pos += 13 + length;
  }
  return out;
}

export function makeChunk(type, flags, payload) {
  const b = new Uint8Array(13 + payload.length);
  for (let i = 0; i < 4; i++) b[i] = type.charCodeAt(i);
  new DataView(b.buffer).setUint32(4, payload.length, true);
  b[8] = flags;
  b.set(payload, 9);
  new DataView(b.buffer).setUint32(9 + payload.length, crc32(b.subarray(0, 9 + payload.length)), true);
  return b;
}

/** Recomputes the CRC of the chunk whose header is at `header`. */
export function fixCrc(bytes, header) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const len = dv.getUint32(header + 4, true);
  if (header + 13 + len > bytes.length) return;
  dv.setUint32(header + 9 + len, crc32(bytes.subarray(header, header + 9 + len)), true);
}

export function concat(...parts) {
  const n = parts.reduce((s, p) => s + p.length, 0);
  const out = new Uint8Array(n);
  let o = 0;
  for (const p of parts) { out.set(p, o); o += p.length; }
  return out;
}

// ---- comparisons

export function bboxDiagonal(frame) {
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < frame.length; i += 3) {
    for (let c = 0; c < 3; c++) {
      lo[c] = Math.min(lo[c], frame[i + c]);
      hi[c] = Math.max(hi[c], frame[i + c]);
    }
  }
  return Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

/** 'bit-exact', or the largest difference / diagonal. */
export function compareFloats(a, b, diag) {
  if (a.length !== b.length) return { exact: false, ratio: Infinity, note: 'length differs' };
  const ua = new Uint32Array(a.buffer, a.byteOffset, a.length);
  const ub = new Uint32Array(b.buffer, b.byteOffset, b.length);
  let exact = true, maxd = 0;
  for (let i = 0; i < a.length; i++) {
    if (ua[i] !== ub[i]) {
      exact = false;
      const d = Math.abs(a[i] - b[i]);
      maxd = Number.isNaN(d) ? Infinity : Math.max(maxd, d);
    }
  }
  return { exact, ratio: diag > 0 ? maxd / diag : (maxd === 0 ? 0 : Infinity) };
}

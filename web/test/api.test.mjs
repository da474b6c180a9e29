// The module's API (web/README.md): errors, limits, info, the windows tables.
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { createDecoder, MpcaError, Status, statusName } from '../mpca.js';
import { CONFORMANCE_DIR, corpusFiles } from '../test-lib/common.mjs';

const read = (name) => new Uint8Array(fs.readFileSync(path.join(CONFORMANCE_DIR, name)));

async function rejects(promise, code) {
  await assert.rejects(promise, (e) => e instanceof MpcaError && e.code === code && e.status === Status[code]);
}

test('Status and statusName follow mpca.h', () => {
  assert.ok(Object.isFrozen(Status));
  const expected = { OK: 0, INVALID_ARGUMENT: 1, OUT_OF_RANGE: 2, BUFFER_TOO_SMALL: 3, NOT_MPCA: 10,
    UNSUPPORTED_VERSION: 11, TRUNCATED: 12, CRC_MISMATCH: 13, UNKNOWN_CRITICAL_CHUNK: 14, MALFORMED: 15,
    MISSING_CHUNK: 16, DUPLICATE_CHUNK: 17, TRAILING_DATA: 18, ENTROPY: 20, TOPOLOGY: 21, LIMIT_EXCEEDED: 30,
    OUT_OF_MEMORY: 31 };
  for (const [k, v] of Object.entries(expected)) {
    assert.equal(Status[k], v, k);
    assert.equal(statusName(v), k);
  }
});

test('bytes as Uint8Array, ArrayBuffer, or another view', async () => {
  const b = read('creature-v1.0.mpca');
  const ab = b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
  for (const input of [b, ab, new DataView(ab)]) {
    const d = await createDecoder(input);
    assert.equal(d.info.vertexCount, 99);
  }
  await rejects(createDecoder('not bytes'), 'INVALID_ARGUMENT');
  await rejects(createDecoder(new Uint8Array(0)), 'NOT_MPCA');
});

test('info, triangles and frame errors', async () => {
  const d = await createDecoder(read('creature-medium-windows-v3.0.mpca'));
  const i = d.info;
  assert.deepEqual([i.versionMajor, i.versionMinor, i.vertexCount, i.triangleCount, i.frameCount, i.method, i.windowCount],
    [3, 0, 819, 1600, 120, 2, 3]);
  assert.equal(i.framesPerSecond, 30);
  assert.equal(i.fileBytes, 11234);
  assert.equal(typeof i.metadata.encoder, 'string');
  assert.ok(d.triangles instanceof Uint32Array && d.triangles.length === 3 * 1600);
  assert.ok(d.triangles.every((v) => v < 819));
  assert.throws(() => d.decodeFrame(120), (e) => e.code === 'OUT_OF_RANGE');
  assert.throws(() => d.decodeFrame(-1), (e) => e.code === 'OUT_OF_RANGE');
  assert.throws(() => d.decodeFrame(1.5), (e) => e.code === 'OUT_OF_RANGE');
  assert.throws(() => d.decodeFrame(0, new Float32Array(3 * 819 - 1)), (e) => e.code === 'BUFFER_TOO_SMALL');
  assert.throws(() => d.decodeTime(-1), (e) => e.code === 'OUT_OF_RANGE');
  // A non-finite time is a bad argument, not a time outside the clip (as mpca_decoder_decode_time).
  assert.throws(() => d.decodeTime(NaN), (e) => e.code === 'INVALID_ARGUMENT');
  assert.throws(() => d.decodeTime(Infinity), (e) => e.code === 'INVALID_ARGUMENT');
  assert.throws(() => d.decodeTime(4), (e) => e.code === 'OUT_OF_RANGE');
  const out = new Float32Array(3 * 819 + 5).fill(7);
  assert.equal(d.decodeFrame(3, out), out);
  assert.equal(out[3 * 819 + 4], 7, 'nothing written past 3N');
});

test('limits (spec section 6)', async () => {
  const b = read('waves-parts-v4.0.mpca'); // 576 vertices, 1058 triangles, 60 frames, version 4
  await rejects(createDecoder(b, { limits: { maxVertices: 575 } }), 'LIMIT_EXCEEDED');
  await rejects(createDecoder(b, { limits: { maxFrames: 59 } }), 'LIMIT_EXCEEDED');
  await rejects(createDecoder(b, { limits: { maxTriangles: 1057 } }), 'LIMIT_EXCEEDED');
  await rejects(createDecoder(b, { limits: { maxTableBytes: 100000 } }), 'LIMIT_EXCEEDED');
  await rejects(createDecoder(b, { limits: { maxMeshPredictionWork: 1000 } }), 'LIMIT_EXCEEDED');
  await rejects(createDecoder(b, { limits: { maxVertices: -1 } }), 'INVALID_ARGUMENT');
  const d = await createDecoder(b, { limits: { maxVertices: 576, maxFrames: 60, maxTriangles: 1058, maxTableBytes: 0 } });
  assert.equal(d.info.vertexCount, 576);
});

// out_v = sum over parts of w * (A (mean + sum_j c_j e_j) + t), in section 5's order.
function rebuild(d, frame) {
  const fr = Math.fround;
  const out = new Float32Array(3 * d.info.vertexCount);
  const w = d.windows.findLast((x) => x.firstFrame <= frame);
  const k = frame - w.firstFrame;
  assert.ok(k < w.frameCount);
  for (const p of w.parts) {
    const K = p.bases.length;
    for (let j = 0; j < p.vertices.length; j++) {
      const q = [0, 1, 2].map((c) => {
        let s = p.mean[3 * j + c];
        for (let b = 0; b < K; b++) s = fr(s + fr(p.coefficients[k * K + b] * p.bases[b][3 * j + c]));
        return s;
      });
      for (let c = 0; c < 3; c++) {
        let v = q[c];
        if (p.maps) {
          const m = p.maps.subarray(12 * k + 4 * c, 12 * k + 4 * c + 4);
          v = fr(fr(fr(fr(m[0] * q[0]) + fr(m[1] * q[1])) + fr(m[2] * q[2])) + m[3]);
        }
        const o = 3 * p.vertices[j] + c;
        out[o] = fr(out[o] + fr(p.weights[j] * v));
      }
    }
  }
  return out;
}

test('windows alone rebuild every frame', async () => {
  for (const file of corpusFiles()) {
    const d = await createDecoder(new Uint8Array(fs.readFileSync(file)));
    assert.equal(d.windows.length, d.info.windowCount);
    let frames = 0;
    for (const w of d.windows) {
      assert.equal(w.firstFrame, frames);
      frames += w.frameCount;
      const covered = new Float64Array(d.info.vertexCount);
      for (const p of w.parts) {
        const n = p.vertices.length, K = p.bases.length;
        assert.ok(p.vertices instanceof Uint32Array && p.weights instanceof Float32Array && p.weights.length === n);
        assert.equal(p.mean.length, 3 * n);
        for (const e of p.bases) assert.equal(e.length, 3 * n);
        assert.equal(p.coefficients.length, w.frameCount * K);
        assert.ok(p.maps === null || p.maps.length === 12 * w.frameCount);
        for (let j = 0; j < n; j++) covered[p.vertices[j]] += p.weights[j];
      }
      for (const s of covered) assert.ok(Math.abs(s - 1) < 1e-6, 'normalised weights sum to 1');
    }
    assert.equal(frames, d.info.frameCount);
    for (const f of [0, Math.floor(d.info.frameCount / 2), d.info.frameCount - 1]) {
      const a = rebuild(d, f);
      const b = d.decodeFrame(f);
      // bit-exact: the same operations in the same order
      assert.deepEqual(new Uint32Array(a.buffer), new Uint32Array(b.buffer), `${path.basename(file)} frame ${f}`);
    }
  }
});

test('a Draco module can be passed in', async () => {
  const draco3d = (await import('draco3d')).default;
  const draco = await draco3d.createDecoderModule({});
  const d = await createDecoder(read('flag-v4.0.mpca'), { draco });
  assert.equal(d.triangles.length, 3 * d.info.triangleCount);
});

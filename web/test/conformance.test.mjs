// Decoded frames against the reference: vectors.txt digests, the oracle's
// frames for the corpus and for files the encoder writes now, decodeTime.
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import crypto from 'node:crypto';
import { createDecoder, MpcaError } from '../mpca.js';
import {
  CONFORMANCE_DIR, ORACLE, TOOLS_DIR, SHARED_CORPUS, corpusFiles, readVectors, haveOracle, haveTools,
  haveShared, tempDir, oracleFrames, oracleTime, oracleTimeStatus, oracleTriangles, canonicalTriangles, referenceInfo, encodeGenerated, encodeFile, bboxDiagonal, compareFloats,
  listChunks,
} from '../test-lib/common.mjs';

// wasm: true = the WebAssembly SIMD kernels (the default), false = the JS path.
async function decodeAll(file, wasm = true) {
  const d = await createDecoder(new Uint8Array(fs.readFileSync(file)), { wasm });
  const { vertexCount: N, frameCount: M } = d.info;
  const all = new Float32Array(3 * N * M);
  for (let k = 0; k < M; k++) d.decodeFrame(k, all.subarray(3 * N * k, 3 * N * (k + 1)));
  return { d, all, N, M };
}

// JS frames vs the oracle's, on both the wasm kernels and the JS path: bit
// for bit (section 5's order in binary32; the spec's 1e-5 tolerance is for
// decoders that sum otherwise, and this one claims the exact bits).
async function checkAgainstOracle(t, file, tmp) {
  const ref = oracleFrames(file, tmp);
  let decoder = null;
  for (const wasm of [true, false]) {
    const { d, all, N, M } = await decodeAll(file, wasm);
    assert.equal(ref.n, N);
    assert.equal(ref.m, M);
    const diag = bboxDiagonal(ref.data.subarray(0, 3 * N));
    const cmp = compareFloats(all, ref.data, diag);
    assert.ok(cmp.exact, `${path.basename(file)} (${wasm ? 'wasm' : 'JS path'}): not bit-exact, max difference ${cmp.ratio} of the diagonal`);
    if (wasm) decoder = d;
  }
  // Triangles, counts and metadata as the reference reads them.
  assert.equal(canonicalTriangles(decoder.triangles), canonicalTriangles(oracleTriangles(file, tmp)),
    `${path.basename(file)}: triangles differ from the reference's`);
  const info = referenceInfo(file);
  assert.deepEqual(
    [decoder.info.vertexCount, decoder.info.triangleCount, decoder.info.frameCount, decoder.info.componentCount],
    [info.vertices, info.triangles, info.frames, info.components], `${path.basename(file)}: counts`);
  assert.deepEqual(decoder.info.metadata, info.metadata || {}, `${path.basename(file)}: metadata`);
  t.diagnostic(`${path.basename(file)}: bit-exact (wasm kernels and JS path); triangles, counts and metadata agree`);
  return decoder;
}

function checkTimes(t, d, file, tmp) {
  const { frameCount: M, framesPerSecond: fps, vertexCount: N } = d.info;
  const times = [0, 0.25 / fps, Math.min(M - 1, 1.5) / fps, (M - 1) * 0.37 / fps, (M - 1) * 0.731 / fps, (M - 1) / fps];
  for (const w of d.windows.slice(1)) times.push((w.firstFrame - 0.4) / fps); // across a window boundary
  let exact = 0;
  for (const s of times) {
    const js = d.decodeTime(s);
    const ref = oracleTime(file, s, tmp);
    const cmp = compareFloats(js, ref, bboxDiagonal(ref.subarray(0, 3 * N)));
    if (cmp.exact) exact++;
    assert.ok(cmp.exact, `decodeTime(${s}) not bit-exact: max difference ${cmp.ratio} of the diagonal`);
  }
  t.diagnostic(`decodeTime: ${exact} of ${times.length} times bit-exact`);
  // The ends' slack of a thousandth of a frame, just inside and outside it,
  // and times that are not numbers of the clip: the reference's status.
  const edges = [-0.0005 / fps, -0.002 / fps, (M - 1 + 0.0009) / fps, (M - 1 + 0.002) / fps, -1, NaN, Infinity];
  for (const s of edges) {
    const want = oracleTimeStatus(file, s, tmp);
    let got = 0;
    try {
      const js = d.decodeTime(s);
      const ref = oracleTime(file, s, tmp);
      assert.ok(compareFloats(js, ref, 1).exact, `decodeTime(${s}) not bit-exact`);
    } catch (e) {
      if (!(e instanceof MpcaError)) throw e;
      got = e.status;
    }
    assert.equal(got, want, `decodeTime(${s}): JS status ${got}, reference ${want}`);
  }
}

for (const wasm of [true, false]) {
  test(`conformance vectors (spec section 8), ${wasm ? 'wasm kernels' : 'JS path'}`, async (t) => {
    const vectors = readVectors();
    assert.ok(vectors.size >= 5);
    for (const [file, v] of vectors) {
      const { d, all, N, M } = await decodeAll(path.join(CONFORMANCE_DIR, file), wasm);
      assert.equal(Boolean(d._kx), wasm, 'kernel use');
      assert.equal(N, v.n, file);
      assert.equal(M, v.m, file);
      const sha = crypto.createHash('sha256').update(new Uint8Array(all.buffer)).digest('hex');
      assert.equal(sha, v.sha, `${file}: digest differs`);
    }
    t.diagnostic(`${vectors.size} files match their digests bit for bit`);
  });
}

test('JS path and wasm kernels agree on decodeTime', async () => {
  for (const file of corpusFiles()) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const a = await createDecoder(bytes);
    const b = await createDecoder(bytes, { wasm: false });
    const { frameCount: M, framesPerSecond: fps } = a.info;
    const times = [0, 0.3 / fps, (M - 1) * 0.41 / fps, (M - 1) / fps];
    for (const w of a.windows.slice(1)) times.push((w.firstFrame - 0.6) / fps);
    for (const s of times) {
      assert.deepEqual(new Uint32Array(a.decodeTime(s).buffer), new Uint32Array(b.decodeTime(s).buffer), `${file} at ${s}`);
    }
  }
});

test('corpus files against the oracle', async (t) => {
  if (!haveOracle()) return t.skip(`no oracle at ${ORACLE} (set MPCA_ORACLE)`);
  const tmp = tempDir();
  try {
    for (const file of corpusFiles()) {
      const d = await checkAgainstOracle(t, file, tmp);
      checkTimes(t, d, file, tmp);
    }
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
});

function hasChunk(file, type) {
  const b = new Uint8Array(fs.readFileSync(file));
  for (const c of listChunks(b)) {
    if (c.type === type) return true;
    if (c.type === 'WIND' && listChunks(b, c.payload, c.payload + c.length).some((x) => x.type === type)) return true;
  }
  return false;
}

// Per chunk, the mode byte of each width-8 array of a 6.0 or 7.0 file.
function ransModes(file) {
  const b = fs.readFileSync(file);
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const out = new Map();
  for (let at = 12; at + 9 <= b.length;) {
    const type = b.toString('latin1', at, at + 4);
    const length = v.getUint32(at + 4, true);
    const end = at + 9 + length;
    if (['PART', 'MEAN', 'BASE', 'COEF', 'PALN'].includes(type)) {
      let p = at + 9 + (type === 'PART' ? 4 + 9 * v.getUint32(at + 9, true) : 0);
      const modes = [];
      while (p < end) {
        if (type === 'PALN') p += 6;
        const runs = v.getUint32(p, true);
        p += 8 + 4 * runs;
        const width = b[p + 1];
        const size = v.getUint32(p + 2, true);
        p += 6;
        if (width === 8) modes.push(b[p]);
        p += size;
      }
      out.set(type, modes);
    }
    at = end + 4;
  }
  return out;
}

const hasShared = (d) => d.windows.some((w) => w.parts.some((p) => p.weights.some((x) => x < 1)));

// name, generator args, encoder args, expected major, extra checks
const GENERATED = [
  ['creature-pca', ['--kind', 'creature', '--rings', '40', '--sides', '16', '--frames', '60'], ['--method', 'pca'], 1],
  ['creature-motion', ['--kind', 'creature', '--rings', '40', '--sides', '16', '--frames', '60'], [], 2,
    (d, f) => assert.ok(d.info.partCount > 1 && hasChunk(f, 'PALN'), 'parts with own maps')],
  ['creature-no-mesh-prediction', ['--kind', 'creature', '--rings', '40', '--sides', '16', '--frames', '60'], ['--no-mesh-prediction', '--no-rans'], 2],
  ['creature-window-20', ['--kind', 'creature', '--rings', '40', '--sides', '16', '--frames', '60'], ['--window', '20'], 3,
    (d) => assert.equal(d.info.windowCount, 3)],
  ['creature-target-0.1', ['--kind', 'creature', '--rings', '40', '--sides', '16', '--frames', '60'], ['--target-error', '0.1'], 7],
  ['waves-motion', ['--kind', 'waves', '--resolution', '16', '--frames', '60'], [], 5],
  ['waves-similarity', ['--kind', 'waves', '--resolution', '16', '--frames', '60'], ['--align', 'similarity'], 5,
    (_, f) => assert.ok(hasChunk(f, 'PALN'), 'own similarity maps')],
  ['waves-similarity-no-rans', ['--kind', 'waves', '--resolution', '16', '--frames', '60'], ['--align', 'similarity', '--no-rans'], 4,
    (_, f) => assert.ok(hasChunk(f, 'PALN'), 'own similarity maps')],
  ['flag-overlap-2', ['--kind', 'flag', '--resolution', '16', '--frames', '40'], ['--overlap', '2'], 5],
  ['drape-affine', ['--kind', 'drape', '--resolution', '14', '--frames', '40'], ['--align', 'affine'], 7,
    (d, f) => { assert.ok(hasChunk(f, 'PALN'), 'own maps'); assert.ok(hasShared(d), 'shared vertices'); }],
  // 7.0 since the final write keeps rANS arrays whose tables later arrays reuse (2 281 bytes; 5.0, 2 333, before)
  ['rigid-affine', ['--kind', 'rigid-pieces', '--resolution', '12', '--frames', '40'], ['--align', 'affine'], 7,
    (_, f) => assert.ok(hasChunk(f, 'PALN'), 'own affine maps')],
  ['biped-similarity', ['--kind', 'biped', '--resolution', '12', '--frames', '40'], ['--align', 'similarity'], 5],
  ['biped-window-20', ['--kind', 'biped', '--resolution', '12', '--frames', '60'], ['--window', '20', '--align', 'similarity'], 3],
  ['crossing-references', ['--kind', 'crossing', '--resolution', '16', '--frames', '60'], ['--no-table-references'], 6,
    (_, f) => assert.ok(hasChunk(f, 'PALN'), 'own maps, some predicted from an earlier part')],
  ['crossing-tables', ['--kind', 'crossing', '--resolution', '24', '--frames', '60'], ['--target-error', '0.05'], 7],
  // 7.0 since the final write keeps rANS arrays whose tables later arrays reuse (5.0 before)
  ['crossing-no-references', ['--kind', 'crossing', '--resolution', '16', '--frames', '60'], ['--no-map-references'], 7],
  // split copies predicted from their twin, the rest over the welded mesh (predictor 4)
  ['seamed-biped', ['--kind', 'seamed-biped', '--resolution', '16', '--frames', '40'], [], 8],
  ['seamed-biped-pca-0.1', ['--kind', 'seamed-biped', '--resolution', '12', '--frames', '40'], ['--target-error', '0.1', '--method', 'pca'], 8],
];

test('files the encoder writes now, every version and feature', async (t) => {
  if (!haveOracle()) return t.skip(`no oracle at ${ORACLE} (set MPCA_ORACLE)`);
  if (!haveTools()) return t.skip(`no mpca-gen/mpca-enc in ${TOOLS_DIR} (set MPCA_TOOLS_DIR)`);
  const tmp = tempDir();
  const majors = new Set();
  let own = 0, shared = 0;
  try {
    for (const [name, gen, enc, major, extra] of GENERATED) {
      const genName = gen.join('_').replace(/[^a-z0-9_]/gi, '');
      fs.mkdirSync(path.join(tmp, genName), { recursive: true });
      const file = encodeGenerated(path.join(tmp, genName), name, gen, enc);
      const d = await checkAgainstOracle(t, file, tmp);
      if (major !== null) assert.equal(d.info.versionMajor, major, `${name}: version`);
      if (extra) extra(d, file);
      majors.add(d.info.versionMajor);
      if (hasChunk(file, 'PALN')) own++;
      if (hasShared(d)) shared++;
      checkTimes(t, d, file, tmp);
    }
    for (const v of [1, 2, 3, 4, 5, 6, 7, 8]) assert.ok(majors.has(v), `no file of version ${v}`);
    assert.ok(own > 0 && shared > 0);
    t.diagnostic(`${GENERATED.length} files; versions ${[...majors].sort().join(', ')}; ${own} with own part maps, ${shared} with shared vertices`);
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
});

test('shared corpus entries, default settings', async (t) => {
  if (!haveOracle()) return t.skip(`no oracle at ${ORACLE} (set MPCA_ORACLE)`);
  if (!haveTools()) return t.skip(`no mpca-enc in ${TOOLS_DIR} (set MPCA_TOOLS_DIR)`);
  if (!haveShared()) return t.skip(`no shared corpus at ${SHARED_CORPUS} (set MPCA_SHARED_CORPUS)`);
  const tmp = tempDir();
  try {
    // chickenCrossing at 0.1 %: table reuse in every chunk of arrays, in each of modes 3 to 5.
    // Fox: every triangle's corners split apart, so twins in every array (version 8).
    for (const [entry, major, args] of [['horse-gallop', 7, []], ['Fox', 8, []], ['chickenCrossing', 7, ['--target-error', '0.1']]]) {
      const pc2 = path.join(SHARED_CORPUS, entry, `${entry}.pc2`);
      if (!fs.existsSync(pc2)) { t.diagnostic(`${entry}: absent, skipped`); continue; }
      const file = encodeFile(tmp, entry, pc2, args);
      const d = await checkAgainstOracle(t, file, tmp);
      t.diagnostic(`${entry}: version ${d.info.versionMajor}.${d.info.versionMinor}, ${d.info.partCount} parts`);
      assert.equal(d.info.versionMajor, major);
      if (entry === 'chickenCrossing') {
        // reuse in every chunk of arrays, and every reuse mode in the file
        const modes = ransModes(file);
        for (const chunk of ['MEAN', 'BASE', 'COEF', 'PALN']) {
          assert.ok((modes.get(chunk) || []).some((m) => m >= 3), `${entry}: no reuse in ${chunk}`);
        }
        const all = [...modes.values()].flat();
        for (const m of [3, 4, 5]) assert.ok(all.includes(m), `${entry}: no mode ${m}`);
      }
      checkTimes(t, d, file, tmp);
    }
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
});

// Per-frame decoding speed: this JS decoder vs the C reference (web_oracle
// bench), same files, same run. Usage: node web/bench/decode_bench.mjs [--markdown] [FILE.mpca ...]
// --markdown prints the table for bench/results.md (section web-speed):
//   node web/bench/decode_bench.mjs --markdown | python3 bench/bench_common.py bench/results.md web-speed "web/bench/decode_bench.mjs --markdown"
// With no arguments: the conformance files, a generated 64x48-ring creature of
// 200 frames, and the shared corpus's chickenCrossing when present.
import fs from 'node:fs';
import path from 'node:path';
import { performance } from 'node:perf_hooks';
import { createDecoder } from '../mpca.js';
import {
  CONFORMANCE_DIR, SHARED_CORPUS, haveOracle, haveTools, oracleBench, encodeGenerated, encodeFile, tempDir, ORACLE,
} from '../test-lib/common.mjs';

const REPS = Number(process.env.REPS || 5);

async function jsNsPerFrame(file) {
  const d = await createDecoder(new Uint8Array(fs.readFileSync(file)));
  const { vertexCount: N, frameCount: M } = d.info;
  const out = new Float32Array(3 * N);
  // warm up: the JIT compiles the per-frame path
  const warm = Math.max(1, Math.min(M, Math.ceil(2e6 / Math.max(1, N))));
  for (let r = 0; r < 3; r++) for (let k = 0; k < Math.min(M, warm); k++) d.decodeFrame(k, out);
  let best = Infinity;
  for (let r = 0; r < REPS; r++) {
    const t0 = performance.now();
    for (let k = 0; k < M; k++) d.decodeFrame(k, out);
    best = Math.min(best, ((performance.now() - t0) * 1e6) / M);
  }
  return { ns: best, info: d.info };
}

const markdown = process.argv.includes('--markdown');
const files = process.argv.slice(2).filter((a) => a !== '--markdown');
let tmp = null;
if (!files.length) {
  for (const f of fs.readdirSync(CONFORMANCE_DIR).sort()) if (f.endsWith('.mpca')) files.push(path.join(CONFORMANCE_DIR, f));
  if (haveTools()) {
    tmp = tempDir('mpca-bench-');
    process.stderr.write('encoding a 64x48 creature of 200 frames...\n');
    files.push(encodeGenerated(tmp, 'creature-64x48-200', ['--kind', 'creature', '--rings', '64', '--sides', '48', '--frames', '200'], []));
    const chicken = path.join(SHARED_CORPUS, 'chickenCrossing', 'chickenCrossing.pc2');
    if (fs.existsSync(chicken)) {
      process.stderr.write('encoding chickenCrossing (default settings)...\n');
      files.push(encodeFile(tmp, 'chickenCrossing', chicken, []));
    } else {
      process.stderr.write(`no shared corpus at ${SHARED_CORPUS}: chickenCrossing skipped\n`);
    }
  } else {
    process.stderr.write('no mpca-gen/mpca-enc: generated files skipped\n');
  }
}
if (!haveOracle()) process.stderr.write(`no oracle at ${ORACLE}: C timings skipped\n`);

const rows = [];
for (const file of files) {
  const js = await jsNsPerFrame(file);
  const c = haveOracle() ? oracleBench(file, REPS) : NaN;
  const i = js.info;
  rows.push({
    file: path.basename(file),
    version: `${i.versionMajor}.${i.versionMinor}`,
    N: i.vertexCount, M: i.frameCount, K: i.componentCount, parts: i.partCount,
    js: js.ns, c, ratio: js.ns / c,
  });
}
if (markdown) {
  const fixed = (x, d) => (Number.isFinite(x) ? x.toFixed(d) : '-');
  console.log('| file | version | vertices | frames | K | parts | JS ns/frame | C ns/frame | JS / C |');
  console.log('|---|---|---:|---:|---:|---:|---:|---:|---:|');
  for (const r of rows) {
    console.log(`| ${r.file} | ${r.version} | ${r.N} | ${r.M} | ${r.K} | ${r.parts} | ${fixed(r.js, 0)} | ${fixed(r.c, 0)} | ${fixed(r.ratio, 2)} |`);
  }
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
  process.exit(0);
}
const pad = (s, n) => String(s).padEnd(n);
const num = (x) => (Number.isFinite(x) ? x.toFixed(0) : '-');
console.log(`${pad('file', 36)}${pad('ver', 5)}${pad('N', 7)}${pad('M', 6)}${pad('K', 5)}${pad('parts', 6)}${pad('JS ns/frame', 13)}${pad('C ns/frame', 12)}JS/C`);
for (const r of rows) {
  console.log(`${pad(r.file, 36)}${pad(r.version, 5)}${pad(r.N, 7)}${pad(r.M, 6)}${pad(r.K, 5)}${pad(r.parts, 6)}${pad(num(r.js), 13)}${pad(num(r.c), 12)}${Number.isFinite(r.ratio) ? r.ratio.toFixed(2) : '-'}`);
}
if (tmp) fs.rmSync(tmp, { recursive: true, force: true });

// Damaged files: the JS decoder must give the reference decoder's status for
// each (spec section 7.1), and never throw anything but MpcaError.
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { statusName } from '../mpca.js';
import { mutations, craftedCases, zstdFrameCases, quantizedOrderCases, jsStatus } from '../test-lib/mutations.mjs';
import { spawnSync } from 'node:child_process';
import {
  corpusFiles, haveOracle, haveTools, ORACLE, oracleStatuses, tempDir, encodeGenerated,
} from '../test-lib/common.mjs';

// The released files, and two the encoder writes now with what they lack:
// parts with their own similarity maps (log-scale checks, spec 4.9), own
// affine maps with shared, blended vertices (4.8).
const files = corpusFiles();
if (haveTools()) {
  const generated = tempDir('mpca-corrupt-gen-');
  process.on('exit', () => fs.rmSync(generated, { recursive: true, force: true }));
  files.push(encodeGenerated(generated, 'waves-similarity', ['--kind', 'waves', '--resolution', '10', '--frames', '30'],
    ['--align', 'similarity']));
  files.push(encodeGenerated(generated, 'drape-affine', ['--kind', 'drape', '--resolution', '14', '--frames', '40'],
    ['--align', 'affine']));
}
// the zstd program, for frames with a content checksum (optional)
const ZSTD_CLI = spawnSync('zstd', ['--version']).status === 0 ? 'zstd' : null;

// The reference's status for each case, written to TMP and opened by the
// oracle in one batch.
function referenceStatuses(cases, tmp) {
  const paths = cases.map((c, i) => {
    const p = path.join(tmp, `${i}.mpca`);
    fs.writeFileSync(p, c.bytes);
    return p;
  });
  return oracleStatuses(paths);
}

for (const file of files) {
  test(`corrupt variants of ${path.relative(path.resolve(file, '../../..'), file)}`, async (t) => {
    if (!haveOracle()) return t.skip(`no oracle at ${ORACLE} (set MPCA_ORACLE)`);
    const bytes = new Uint8Array(fs.readFileSync(file));
    const cases = mutations(bytes);
    const tmp = tempDir();
    try {
      const ref = referenceStatuses(cases, tmp);
      const bad = [];
      const threw = [];
      const tally = new Map();
      let opaque = 0, opaqueDiffer = 0;
      for (let i = 0; i < cases.length; i++) {
        const js = await jsStatus(cases[i].bytes);
        if (js.status === -1) threw.push(`${cases[i].name}: ${js.message}`);
        if (cases[i].opaque) {
          // Damage inside a zstd or Draco body behind a valid CRC: which
          // corrupted streams a zstd/Draco library still decodes is that
          // library's business (fzstd and draco3d here, libzstd and libdraco
          // in the reference); reported, not asserted (web/SPEC-NOTES.md).
          opaque++;
          if (js.status !== ref[i]) opaqueDiffer++;
          continue;
        }
        tally.set(ref[i], (tally.get(ref[i]) || 0) + 1);
        if (js.status !== ref[i]) {
          bad.push(`${cases[i].name}: JS ${statusName(js.status)} (${js.message || ''}), reference ${statusName(ref[i])}`);
        }
      }
      const summary = [...tally].sort((a, b) => a[0] - b[0]).map(([s, n]) => `${statusName(s)} ${n}`).join(', ');
      t.diagnostic(`${cases.length - opaque} cases: ${summary}; ${bad.length} disagree`);
      t.diagnostic(`${opaque} more inside zstd/Draco bodies behind a valid CRC (not asserted): ${opaque - opaqueDiffer} agree, ${opaqueDiffer} differ`);
      assert.equal(threw.length, 0, `threw something other than MpcaError:\n${threw.slice(0, 10).join('\n')}`);
      assert.equal(bad.length, 0, `${bad.length} of ${cases.length - opaque} cases disagree:\n${bad.slice(0, 40).join('\n')}`);
    } finally {
      fs.rmSync(tmp, { recursive: true, force: true });
    }
  });
}

for (const file of files) {
  test(`hand-made defects of ${path.relative(path.resolve(file, '../../..'), file)}`, async (t) => {
    if (!haveOracle()) return t.skip(`no oracle at ${ORACLE} (set MPCA_ORACLE)`);
    const bytes = new Uint8Array(fs.readFileSync(file));
    const cases = [...craftedCases(bytes), ...zstdFrameCases(bytes, ZSTD_CLI), ...quantizedOrderCases(bytes)];
    const tmp = tempDir();
    try {
      const ref = referenceStatuses(cases, tmp);
      const bad = [];
      for (let i = 0; i < cases.length; i++) {
        const js = await jsStatus(cases[i].bytes);
        if (js.status !== ref[i]) bad.push(`${cases[i].name}: JS ${statusName(js.status)} (${js.message || ''}), reference ${statusName(ref[i])}`);
      }
      t.diagnostic(`${cases.length} cases, ${bad.length} disagree${ZSTD_CLI ? '' : ' (no zstd program: checksum frames skipped)'}`);
      assert.equal(bad.length, 0, bad.join('\n'));
    } finally {
      fs.rmSync(tmp, { recursive: true, force: true });
    }
  });
}

// Residual width 8 (spec section 3.1) in mpca.js, on the payloads that
// tests/rans_test.cpp works out by hand from the spec: the same codes, and
// ENTROPY for the same defects. Needs no oracle or tools.
import test from 'node:test';
import assert from 'node:assert/strict';
import { ransCodes, TableHistory, MpcaError, Status } from '../mpca.js';

const budget = { charge() {}, release() {} };
const decode = (bytes, R, L) => Array.from(ransCodes(Uint8Array.from(bytes), 0, bytes.length, R, L, budget));
const entropy = (bytes, R, L) =>
  assert.throws(() => decode(bytes, R, L), (e) => e instanceof MpcaError && e.status === Status.ENTROPY);
const zeros = (n) => new Array(n).fill(0);

const handWorked = [0, 2, 0x80, 0x10, 0x80, 0x10, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02];

test('a payload worked out by hand', () => {
  assert.deepEqual(decode(handWorked, 1, 2), [1, 0]);
});

test('renormalization reads the stream in order', () => {
  const p = [0, 2, 0xff, 0x1f, 0x01, 0, 0, 0, 0, 0xff, 0x0f, 0x80, 0x00, 0x0f, 0xff, 0x00];
  assert.deepEqual(decode(p, 1, 2), [1, 1]);
  const reversed = p.slice();
  [reversed[13], reversed[15]] = [reversed[15], reversed[13]];
  entropy(reversed, 1, 2);
});

test('extra bits follow the token, least significant first', () => {
  const p = [0, 33, ...zeros(32), 0x80, 0x20, 1, 0, 0, 0, 0x08, 0x00, 0x00, 0x80, 0x00];
  assert.deepEqual(decode(p, 1, 1), [40]);
  const padded = p.slice();
  padded[padded.length - 5] = 0x28;
  entropy(padded, 1, 1);
});

test('mode 2 reads the same element of the run before', () => {
  const p = [2, 4, 0x80, 0x10, 0, 0, 0x80, 0x10, ...zeros(13), 1, 0x80, 0x20, ...zeros(6),
    0, 0, 0, 0, 0x00, 0x10, 0x00, 0x04];
  assert.deepEqual(decode(p, 2, 2), [0, 3, 0, 0]);
  const q = [2, 2, 0x00, 0x80, 0x20, ...zeros(6), 1, 0x80, 0x20, ...zeros(13), 0, 0, 0, 0, 0x00, 0x00, 0x80, 0x00];
  assert.deepEqual(decode(q, 2, 1), [1, 0]);
});

test('a shared table is the previous context\'s', () => {
  const p = [1, 2, 0x80, 0x10, 0x80, 0x10, 2, 0x00, 0x80, 0x20, 255, 0, 0, 0, 0, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x01];
  assert.deepEqual(decode(p, 1, 3), [1, 1, 1]);
  const first = [1, 255, 0x80, 0x10, 0x80, 0x10, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02];
  entropy(first, 1, 2); // context 0 has none to share
});

test('table and state rules', () => {
  const with_ = (at, v) => { const p = handWorked.slice(); p[at] = v; return p; };
  entropy(with_(0, 3), 1, 2); // mode 3
  entropy(with_(1, 60), 1, 2); // 60 tokens
  entropy(with_(3, 0x0f), 1, 2); // sum under 4096
  entropy(with_(5, 0x11), 1, 2); // over 4096
  entropy(with_(3, 0x90), 1, 2); // a frequency over two bytes
  entropy(with_(13, 0x00), 1, 2); // state under 2^23
  entropy(with_(13, 0x80), 1, 2); // state of 2^31 or more
  entropy(with_(11, 0x09), 1, 2); // does not end at 2^23
  entropy([...handWorked, 0], 1, 2); // a byte after the stream
  for (let n = 0; n < handWorked.length; n++) entropy(handWorked.slice(0, n), 1, 2); // every cut
  entropy([0, 2, 0x80, 0x10, 0x80, 0x10, 1, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02], 1, 2); // raw bytes unneeded
  // mode 1, context 1 without a table
  entropy([1, 2, 0x80, 0x10, 0x80, 0x10, ...zeros(10), 0x00, 0x08, 0x00, 0x02], 1, 2);
  // a frequency of 0 below `used`, in its two-byte form, is accepted
  assert.deepEqual(decode([0, 2, 0x80, 0x00, 0x80, 0x20, 0, 0, 0, 0, 0x00, 0x00, 0x80, 0x00], 1, 1), [1]);
});

// Version 7 (section 3.1, modes 3 to 5): tests/table_reference_test.cpp's
// payloads worked out by hand. The first array leaves its counts; the
// second codes with the table they make (token 0 at 527 slots).
test('a reuse of the tables an earlier array left, worked out by hand', () => {
  const second = [3, 1, 0, 0, 0, 0, 0x5D, 0xD1, 0xE2, 0x03];
  const run = (payload, L, history) => Array.from(ransCodes(Uint8Array.from(payload), 0, payload.length, 1, L, budget, history));
  const history = new TableHistory(budget);
  assert.deepEqual(run(handWorked, 2, history), [1, 0]);
  assert.deepEqual(run(second, 1, history), [0]);
  assert.equal(history.count, 2);
  const fails = (payload, h) => assert.throws(() => run(payload, 1, h), (e) => e instanceof MpcaError && e.status === Status.ENTROPY);
  fails(second, null); // before version 7
  fails(second, new TableHistory(budget)); // nothing before it
  const withFirst = () => { const h = new TableHistory(budget); run(handWorked, 2, h); return h; };
  for (const source of [0, 2, 17]) fails([3, source, ...second.slice(2)], withFirst());
  fails([6, ...second.slice(1)], withFirst());
  const nextSlot = second.slice();
  nextSlot[6] = 0x0F; // x + 178 = 0x03E2D20F: slot 527, token 1, which does not end at 2^23
  nextSlot[7] = 0xD2;
  fails(nextSlot, withFirst());
});

// tests/table_reference_test.cpp's other hand-worked cases.
test('only the last 16 arrays can be sources', () => {
  // arrays 0 to 16 alternate A (the hand-worked payload) and B (one code 0,
  // token 0 alone); the reuse decodes from A's counts only
  const b = [0, 1, 0x80, 0x20, 0, 0, 0, 0, 0x00, 0x00, 0x80, 0x00];
  const history = new TableHistory(budget);
  for (let i = 0; i < 17; i++) {
    const p = i % 2 ? b : handWorked;
    ransCodes(Uint8Array.from(p), 0, p.length, 1, i % 2 ? 1 : 2, budget, history);
  }
  for (const source of [1, 2, 15, 16, 17]) {
    const reuse = Uint8Array.from([3, source, 0, 0, 0, 0, 0x5D, 0xD1, 0xE2, 0x03]);
    const copy = new TableHistory(budget);
    copy.reserve();
    copy.ring = history.ring.slice();
    copy.count = history.count;
    if (source === 1 || source === 15) {
      assert.deepEqual(Array.from(ransCodes(reuse, 0, reuse.length, 1, 1, budget, copy)), [0], `source ${source}`);
    } else {
      assert.throws(() => ransCodes(reuse, 0, reuse.length, 1, 1, budget, copy),
        (e) => e instanceof MpcaError && e.status === Status.ENTROPY, `source ${source}`);
    }
  }
});

test('mode 4 merges the mode 2 contexts modulo 7', () => {
  const history = new TableHistory(budget);
  history.reserve();
  const counts = new Uint32Array(21 * 59);
  counts[59 * 7] = 1;
  history.push(counts);
  const payload = Uint8Array.from([4, 1, 0, 0, 0, 0, 194, 144, 171, 3]); // token 0 at 558 slots
  assert.deepEqual(Array.from(ransCodes(payload, 0, payload.length, 1, 1, budget, history)), [0]);
});

test('counts are merged as exact integers past 2^32', () => {
  const history = new TableHistory(budget);
  history.reserve();
  const counts = new Uint32Array(21 * 59);
  for (let c = 0; c < 21; c++) counts[59 * c] = 0xFFFFFFFF;
  counts[1] = 0xFFFFFFFF;
  history.push(counts);
  const payload = Uint8Array.from([3, 1, 0, 0, 0, 0, 231, 22, 135, 0]); // token 0 at 3881 slots
  assert.deepEqual(Array.from(ransCodes(payload, 0, payload.length, 1, 1, budget, history)), [0]);
});

test('a mode 0 array counts per mode 2 context, the element above included', () => {
  const history = new TableHistory(budget);
  assert.deepEqual(Array.from(ransCodes(Uint8Array.from(handWorked), 0, handWorked.length, 2, 1, budget, history)), [1, 0]);
  const left = history.ring[0];
  assert.equal(left[59 * 0 + 1], 1);
  assert.equal(left[59 * 7 + 0], 1);
  assert.equal(left[59 * 0 + 0], 0);
  const second = Uint8Array.from([5, 1, 0, 0, 0, 0, 10, 224, 146, 33]); // context 0: token 0 at 61 slots
  assert.deepEqual(Array.from(ransCodes(second, 0, second.length, 1, 1, budget, history)), [0]);
  // what the second leaves is its own counts: token 0 in context 0, nothing else
  const own = history.ring[1];
  for (let i = 0; i < 21 * 59; i++) assert.equal(own[i], i === 0 ? 1 : 0);
  // the first payload in mode 1, its seven contexts sharing one table: counted per mode 2 context too
  const mode1 = Uint8Array.from([1, 2, 0x80, 0x10, 0x80, 0x10, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02]);
  assert.deepEqual(Array.from(ransCodes(mode1, 0, mode1.length, 2, 1, budget, history)), [1, 0]);
  const third = history.ring[2];
  assert.equal(third[59 * 0 + 1], 1);
  assert.equal(third[59 * 7 + 0], 1);
  assert.equal(third[59 * 0 + 0], 0);
});

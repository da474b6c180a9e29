// mpca.js reconstruction kernels (spec/mpca_format.md section 5), compiled to
// WebAssembly with SIMD (web/kernel/build.sh). Every operation is a binary32
// multiply or add, rounded on its own: wasm has no fused multiply-add in the
// SIMD-128 set and this file is built with -ffp-contract=off, so the results
// are the same bits as the JS path of mpca.js.
//
// Layout of one part of n vertices: planes of n4 = ceil(n / 4) * 4 floats, x
// then y then z (padding is zero, to len16 floats); mean (3 planes), k bases (blocked, below),
// coefficients frame-major (k a frame), maps frame-major (12 a frame).
#include <stdint.h>
#include <wasm_simd128.h>

#define EXPORT(name) __attribute__((export_name(#name)))

// dst (3 planes) = A (mean + sum_j c_kj e_j) + t, sum over j increasing.
// The bases are blocked: the 3 n4 coordinates (padded to len16, a multiple
// of 16) in blocks of 16, and each block's k bases side by side, so that the
// loop reads memory in order.
EXPORT(positions)
void positions(float* dst, const float* mean, const float* bases, const float* coef, int k,
               const float* map, int n4) {
  const int len16 = (3 * n4 + 15) & ~15;
  const float* e = bases;
  for (int i = 0; i < len16; i += 16) {
    v128_t q0 = wasm_v128_load(mean + i), q1 = wasm_v128_load(mean + i + 4);
    v128_t q2 = wasm_v128_load(mean + i + 8), q3 = wasm_v128_load(mean + i + 12);
    for (int j = 0; j < k; j++, e += 16) {
      const v128_t c = wasm_f32x4_splat(coef[j]);
      q0 = wasm_f32x4_add(q0, wasm_f32x4_mul(c, wasm_v128_load(e)));
      q1 = wasm_f32x4_add(q1, wasm_f32x4_mul(c, wasm_v128_load(e + 4)));
      q2 = wasm_f32x4_add(q2, wasm_f32x4_mul(c, wasm_v128_load(e + 8)));
      q3 = wasm_f32x4_add(q3, wasm_f32x4_mul(c, wasm_v128_load(e + 12)));
    }
    wasm_v128_store(dst + i, q0);
    wasm_v128_store(dst + i + 4, q1);
    wasm_v128_store(dst + i + 8, q2);
    wasm_v128_store(dst + i + 12, q3);
  }
  if (!map) return;
  float* x = dst;
  float* y = dst + n4;
  float* z = dst + 2 * n4;
  const v128_t a0 = wasm_f32x4_splat(map[0]), a1 = wasm_f32x4_splat(map[1]), a2 = wasm_f32x4_splat(map[2]),
               a3 = wasm_f32x4_splat(map[3]), a4 = wasm_f32x4_splat(map[4]), a5 = wasm_f32x4_splat(map[5]),
               a6 = wasm_f32x4_splat(map[6]), a7 = wasm_f32x4_splat(map[7]), a8 = wasm_f32x4_splat(map[8]),
               a9 = wasm_f32x4_splat(map[9]), a10 = wasm_f32x4_splat(map[10]), a11 = wasm_f32x4_splat(map[11]);
  for (int v = 0; v < n4; v += 4) {
    const v128_t vx = wasm_v128_load(x + v), vy = wasm_v128_load(y + v), vz = wasm_v128_load(z + v);
    const v128_t px = wasm_f32x4_add(wasm_f32x4_add(wasm_f32x4_add(wasm_f32x4_mul(a0, vx), wasm_f32x4_mul(a1, vy)), wasm_f32x4_mul(a2, vz)), a3);
    const v128_t py = wasm_f32x4_add(wasm_f32x4_add(wasm_f32x4_add(wasm_f32x4_mul(a4, vx), wasm_f32x4_mul(a5, vy)), wasm_f32x4_mul(a6, vz)), a7);
    const v128_t pz = wasm_f32x4_add(wasm_f32x4_add(wasm_f32x4_add(wasm_f32x4_mul(a8, vx), wasm_f32x4_mul(a9, vy)), wasm_f32x4_mul(a10, vz)), a11);
    wasm_v128_store(x + v, px);
    wasm_v128_store(y + v, py);
    wasm_v128_store(z + v, pz);
  }
}

// out[3v + c] = p[c plane][v]: a part holding every vertex in order.
EXPORT(interleave)
void interleave(float* out, const float* p, int n, int n4) {
  const float* x = p;
  const float* y = p + n4;
  const float* z = p + 2 * n4;
  int v = 0;
  for (; v + 4 <= n; v += 4) {
    const v128_t vx = wasm_v128_load(x + v), vy = wasm_v128_load(y + v), vz = wasm_v128_load(z + v);
    // x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3
    const v128_t xy01 = wasm_i32x4_shuffle(vx, vy, 0, 4, 1, 5);   // x0 y0 x1 y1
    const v128_t xy23 = wasm_i32x4_shuffle(vx, vy, 2, 6, 3, 7);   // x2 y2 x3 y3
    const v128_t o0 = wasm_i32x4_shuffle(xy01, vz, 0, 1, 4, 2);   // x0 y0 z0 x1
    const v128_t o1 = wasm_i32x4_shuffle(xy01, vz, 3, 5, 0, 0);   // y1 z1 . .
    const v128_t o1b = wasm_i32x4_shuffle(o1, xy23, 0, 1, 4, 5);  // y1 z1 x2 y2
    const v128_t o2 = wasm_i32x4_shuffle(xy23, vz, 6, 2, 3, 7);   // z2 x3 y3 z3
    float* o = out + 3 * v;
    wasm_v128_store(o, o0);
    wasm_v128_store(o + 4, o1b);
    wasm_v128_store(o + 8, o2);
  }
  for (; v < n; v++) {
    out[3 * v] = x[v];
    out[3 * v + 1] = y[v];
    out[3 * v + 2] = z[v];
  }
}

// out[o_j + c] += (alpha * w_j) * p[c plane][j]; o_j = 3 * vertex id.
EXPORT(blend)
void blend(float* out, const float* p, int n, int n4, const float* w, const uint32_t* o3, float alpha) {
  const float* x = p;
  const float* y = p + n4;
  const float* z = p + 2 * n4;
  for (int j = 0; j < n; j++) {
    const float wj = alpha * w[j];
    float* d = out + o3[j];
    d[0] = d[0] + wj * x[j];
    d[1] = d[1] + wj * y[j];
    d[2] = d[2] + wj * z[j];
  }
}

// a = a + alpha (b - a), the blend of two frames of one window.
EXPORT(lerp)
void lerp(float* a, const float* b, int len, float alpha) {
  const v128_t al = wasm_f32x4_splat(alpha);
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    const v128_t va = wasm_v128_load(a + i);
    wasm_v128_store(a + i, wasm_f32x4_add(va, wasm_f32x4_mul(al, wasm_f32x4_sub(wasm_v128_load(b + i), va))));
  }
  for (; i < len; i++) a[i] = a[i] + alpha * (b[i] - a[i]);
}

// a *= s; a = 0 (len floats)
EXPORT(scale)
void scale(float* a, int len, float s) {
  for (int i = 0; i < len; i++) a[i] = a[i] * s;
}

EXPORT(zero)
void zero(float* a, int len) {
  const v128_t z = wasm_f32x4_splat(0.0f);
  int i = 0;
  for (; i + 4 <= len; i += 4) wasm_v128_store(a + i, z);
  for (; i < len; i++) a[i] = 0.0f;
}

#include "controllers/learning/dense_kernels.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SPARRING_DENSE_AVX2 1
#endif

namespace sparring::dense {

namespace {

struct Kernels {
  const char* name;
  void (*affine)(const float*, const float*, const float*, float*, int, int, int);
  void (*backpropagate)(const float*, const float*, float*, int, int, int);
  void (*accumulateGradient)(const float*, const float*, float*, float*, int, int, int);
  void (*activate)(Activation, const float*, float*, long);
  void (*multiplyDerivative)(Activation, const float*, const float*, float*, long);
};

// ---- Portable: loops in a fixed order (the compiler vectorizes the inner ones).

void affinePortable(const float* w, const float* b, const float* x, float* y, int out, int in, int n) {
  for (int o = 0; o < out; ++o) std::fill(y + long(o) * n, y + long(o + 1) * n, b ? b[o] : 0.0f);
  for (int i = 0; i < in; ++i) {
    const float* xi = x + long(i) * n;
    for (int o = 0; o < out; ++o) {
      const float wi = w[o + long(i) * out];
      float* yo = y + long(o) * n;
      for (int j = 0; j < n; ++j) yo[j] += wi * xi[j];
    }
  }
}

void backpropagatePortable(const float* w, const float* d, float* dx, int out, int in, int n) {
  for (int i = 0; i < in; ++i) {
    float* dxi = dx + long(i) * n;
    std::fill(dxi, dxi + n, 0.0f);
    for (int o = 0; o < out; ++o) {
      const float wi = w[o + long(i) * out];
      const float* dout = d + long(o) * n;
      for (int j = 0; j < n; ++j) dxi[j] += wi * dout[j];
    }
  }
}

void accumulateGradientPortable(const float* d, const float* x, float* gw, float* gb, int out, int in, int n) {
  for (int o = 0; o < out; ++o) {
    const float* dout = d + long(o) * n;
    float bias = 0;
    for (int j = 0; j < n; ++j) bias += dout[j];
    gb[o] += bias;
    for (int i = 0; i < in; ++i) {
      const float* xi = x + long(i) * n;
      float s = 0;
      for (int j = 0; j < n; ++j) s += dout[j] * xi[j];
      gw[o + long(i) * out] += s;
    }
  }
}

float sigmoidf(float z) { return 1.0f / (1.0f + std::exp(-z)); }

void activatePortable(Activation f, const float* z, float* y, long count) {
  switch (f) {
    case Activation::Linear:
      if (y != z) std::memcpy(y, z, sizeof(float) * count);
      break;
    case Activation::Tanh:
      for (long k = 0; k < count; ++k) y[k] = std::tanh(z[k]);
      break;
    case Activation::Relu:
      for (long k = 0; k < count; ++k) y[k] = std::max(z[k], 0.0f);
      break;
    case Activation::LeakyRelu:
      for (long k = 0; k < count; ++k) y[k] = std::max(z[k], float(kLeakySlope) * z[k]);
      break;
    case Activation::Swish:
      for (long k = 0; k < count; ++k) y[k] = z[k] * sigmoidf(z[k]);
      break;
  }
}

void multiplyDerivativePortable(Activation f, const float* z, const float* y, float* d, long count) {
  switch (f) {
    case Activation::Linear: break;
    case Activation::Tanh:
      for (long k = 0; k < count; ++k) d[k] *= 1.0f - y[k] * y[k];
      break;
    case Activation::Relu:
      for (long k = 0; k < count; ++k) d[k] = z[k] > 0 ? d[k] : 0.0f;
      break;
    case Activation::LeakyRelu:
      for (long k = 0; k < count; ++k) d[k] = z[k] > 0 ? d[k] : float(kLeakySlope) * d[k];
      break;
    case Activation::Swish:
      for (long k = 0; k < count; ++k) {
        const float s = sigmoidf(z[k]);
        d[k] *= s + z[k] * s * (1.0f - s);
      }
      break;
  }
}

constexpr Kernels kPortable{"portable", affinePortable, backpropagatePortable, accumulateGradientPortable, activatePortable,
                            multiplyDerivativePortable};

#ifdef SPARRING_DENSE_AVX2
// ---- AVX2 + FMA. Every output element is computed by the same chain of fused
// multiply-adds whether it falls in a vector block or in a remainder (fmaf is the same
// fused operation), so the blocking never changes a result.
#define AVX2 __attribute__((target("avx2,fma")))

// out rows r0..r0+R-1, columns j0..j0+15 of y = A x (+ bias), A column-major with lda rows.
template <int R>
AVX2 inline void block16(const float* a, long lda, const float* bias, const float* x, float* y, int k, int n, int r0, int j0) {
  __m256 acc[R][2];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r) acc[r][0] = acc[r][1] = _mm256_set1_ps(bias ? bias[r0 + r] : 0.0f);
  for (int i = 0; i < k; ++i) {
    const float* xi = x + long(i) * n + j0;
    const __m256 x0 = _mm256_loadu_ps(xi), x1 = _mm256_loadu_ps(xi + 8);
    const float* ai = a + r0 + long(i) * lda;
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m256 s = _mm256_broadcast_ss(ai + r);
      acc[r][0] = _mm256_fmadd_ps(s, x0, acc[r][0]);
      acc[r][1] = _mm256_fmadd_ps(s, x1, acc[r][1]);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r) {
    _mm256_storeu_ps(y + long(r0 + r) * n + j0, acc[r][0]);
    _mm256_storeu_ps(y + long(r0 + r) * n + j0 + 8, acc[r][1]);
  }
}

// y (m x n) = A (m x k, column-major) x (k x n) + bias: blocks of 6 rows (12
// accumulators), then the remaining rows in smaller blocks, and columns past the last
// whole block of 16 by fused scalars.
AVX2 void multiplyAvx2(const float* a, const float* bias, const float* x, float* y, int m, int k, int n) {
  const int vectorColumns = n / 16 * 16;
  int r = 0;
  for (; r + 6 <= m; r += 6)
    for (int j = 0; j < vectorColumns; j += 16) block16<6>(a, m, bias, x, y, k, n, r, j);
  for (; r + 4 <= m; r += 4)
    for (int j = 0; j < vectorColumns; j += 16) block16<4>(a, m, bias, x, y, k, n, r, j);
  for (; r + 2 <= m; r += 2)
    for (int j = 0; j < vectorColumns; j += 16) block16<2>(a, m, bias, x, y, k, n, r, j);
  for (; r < m; ++r)
    for (int j = 0; j < vectorColumns; j += 16) block16<1>(a, m, bias, x, y, k, n, r, j);
  for (int row = 0; row < m; ++row)
    for (int j = vectorColumns; j < n; ++j) {
      float s = bias ? bias[row] : 0.0f;
      for (int i = 0; i < k; ++i) s = std::fmaf(a[row + long(i) * m], x[long(i) * n + j], s);
      y[long(row) * n + j] = s;
    }
}

AVX2 void affineAvx2(const float* w, const float* b, const float* x, float* y, int out, int in, int n) {
  multiplyAvx2(w, b, x, y, out, in, n);
}

AVX2 void backpropagateAvx2(const float* w, const float* d, float* dx, int out, int in, int n) {
  // W^T, column-major (in x out): a small copy, so that the product reads columns.
  thread_local std::vector<float> transposed;
  transposed.resize(size_t(out) * in);
  for (int i = 0; i < in; ++i)
    for (int o = 0; o < out; ++o) transposed[i + long(o) * in] = w[o + long(i) * out];
  multiplyAvx2(transposed.data(), nullptr, d, dx, in, out, n);
}

// The lanes' sum in a fixed order.
AVX2 inline float horizontalSum(__m256 v) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// sum_j u[j] v[j] over n values: 8 lanes, then the remainder fused in order.
template <int R, int C>
AVX2 inline void dotBlock(const float* const* u, const float* const* v, int n, float out[R][C]) {
  __m256 acc[R][C];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int c = 0; c < C; ++c) acc[r][c] = _mm256_setzero_ps();
  const int vectorEnd = n / 8 * 8;
  for (int j = 0; j < vectorEnd; j += 8) {
    __m256 vs[C];
#pragma GCC unroll 8
    for (int c = 0; c < C; ++c) vs[c] = _mm256_loadu_ps(v[c] + j);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m256 us = _mm256_loadu_ps(u[r] + j);
#pragma GCC unroll 8
      for (int c = 0; c < C; ++c) acc[r][c] = _mm256_fmadd_ps(us, vs[c], acc[r][c]);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int c = 0; c < C; ++c) {
      float s = horizontalSum(acc[r][c]);
      for (int j = vectorEnd; j < n; ++j) s = std::fmaf(u[r][j], v[c][j], s);
      out[r][c] = s;
    }
}

AVX2 void accumulateGradientAvx2(const float* d, const float* x, float* gw, float* gb, int out, int in, int n) {
  thread_local std::vector<float> ones;
  if (int(ones.size()) < n) ones.assign(n, 1.0f);
  for (int o = 0; o < out; ++o) {
    const float* row[1] = {d + long(o) * n};
    const float* one[1] = {ones.data()};
    float s[1][1];
    dotBlock<1, 1>(row, one, n, s);
    gb[o] += s[0][0];
  }
  int o = 0;
  for (; o + 4 <= out; o += 4) {
    const float* rows[4] = {d + long(o) * n, d + long(o + 1) * n, d + long(o + 2) * n, d + long(o + 3) * n};
    int i = 0;
    for (; i + 3 <= in; i += 3) {
      const float* cols[3] = {x + long(i) * n, x + long(i + 1) * n, x + long(i + 2) * n};
      float s[4][3];
      dotBlock<4, 3>(rows, cols, n, s);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 3; ++c) gw[o + r + long(i + c) * out] += s[r][c];
    }
    for (; i < in; ++i) {
      const float* cols[1] = {x + long(i) * n};
      float s[4][1];
      dotBlock<4, 1>(rows, cols, n, s);
      for (int r = 0; r < 4; ++r) gw[o + r + long(i) * out] += s[r][0];
    }
  }
  for (; o < out; ++o) {
    const float* rows[1] = {d + long(o) * n};
    int i = 0;
    for (; i + 4 <= in; i += 4) {
      const float* cols[4] = {x + long(i) * n, x + long(i + 1) * n, x + long(i + 2) * n, x + long(i + 3) * n};
      float s[1][4];
      dotBlock<1, 4>(rows, cols, n, s);
      for (int c = 0; c < 4; ++c) gw[o + long(i + c) * out] += s[0][c];
    }
    for (; i < in; ++i) {
      const float* cols[1] = {x + long(i) * n};
      float s[1][1];
      dotBlock<1, 1>(rows, cols, n, s);
      gw[o + long(i) * out] += s[0][0];
    }
  }
}

// exp on 8 lanes: 2^n e^r with |r| <= ln(2) / 2, e^r by its degree-6 Taylor polynomial
// (relative error about 1e-7); inputs clamped to where float neither overflows nor
// becomes subnormal.
AVX2 inline __m256 exp8(__m256 x) {
  x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-87.0f)), _mm256_set1_ps(88.0f));
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504f)), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  // r = x - n ln 2, with ln 2 split in two so that n ln2_high is exact.
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
  __m256 p = _mm256_set1_ps(1.0f / 720);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 120));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 24));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 6));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(0.5f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  const __m256i scale = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(p, _mm256_castsi256_ps(scale));
}

AVX2 inline __m256 tanh8(__m256 x) {
  // (e^2x - 1) / (e^2x + 1); beyond |x| = 9 tanh is 1 in float.
  x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-9.0f)), _mm256_set1_ps(9.0f));
  const __m256 e = exp8(_mm256_add_ps(x, x));
  const __m256 one = _mm256_set1_ps(1.0f);
  return _mm256_div_ps(_mm256_sub_ps(e, one), _mm256_add_ps(e, one));
}

AVX2 inline __m256 sigmoid8(__m256 z) {
  const __m256 one = _mm256_set1_ps(1.0f);
  return _mm256_div_ps(one, _mm256_add_ps(one, exp8(_mm256_sub_ps(_mm256_setzero_ps(), z))));
}

// The lanes' function on count values: full vectors, then the rest through a padded vector.
template <class F>
AVX2 inline void map8(const float* z, float* y, long count, F f) {
  long k = 0;
  for (; k + 8 <= count; k += 8) _mm256_storeu_ps(y + k, f(_mm256_loadu_ps(z + k)));
  if (k < count) {
    float in[8] = {0}, out[8];
    std::memcpy(in, z + k, sizeof(float) * (count - k));
    _mm256_storeu_ps(out, f(_mm256_loadu_ps(in)));
    std::memcpy(y + k, out, sizeof(float) * (count - k));
  }
}

struct Tanh8 {
  AVX2 __m256 operator()(__m256 v) const { return tanh8(v); }
};
struct Swish8 {
  AVX2 __m256 operator()(__m256 v) const { return _mm256_mul_ps(v, sigmoid8(v)); }
};

AVX2 void activateAvx2(Activation f, const float* z, float* y, long count) {
  switch (f) {
    case Activation::Tanh: return map8(z, y, count, Tanh8{});
    case Activation::Swish: return map8(z, y, count, Swish8{});
    default: return activatePortable(f, z, y, count);
  }
}

// d *= s + z s (1 - s) on 8 lanes, with s the sigmoid of z.
AVX2 inline void swishSlope8(const float* z, float* d) {
  const __m256 one = _mm256_set1_ps(1.0f), zv = _mm256_loadu_ps(z), s = sigmoid8(zv);
  const __m256 slope = _mm256_fmadd_ps(_mm256_mul_ps(zv, s), _mm256_sub_ps(one, s), s);
  _mm256_storeu_ps(d, _mm256_mul_ps(_mm256_loadu_ps(d), slope));
}

AVX2 void multiplyDerivativeAvx2(Activation f, const float* z, const float* y, float* d, long count) {
  if (f == Activation::Tanh) {
    // d *= 1 - y^2 (the remainder as the portable loop computes it: the same bits).
    long k = 0;
    const __m256 one = _mm256_set1_ps(1.0f);
    for (; k + 8 <= count; k += 8) {
      const __m256 yk = _mm256_loadu_ps(y + k);
      _mm256_storeu_ps(d + k, _mm256_mul_ps(_mm256_loadu_ps(d + k), _mm256_sub_ps(one, _mm256_mul_ps(yk, yk))));
    }
    for (; k < count; ++k) d[k] *= 1.0f - y[k] * y[k];
    return;
  }
  if (f != Activation::Swish) return multiplyDerivativePortable(f, z, y, d, count);
  long k = 0;
  for (; k + 8 <= count; k += 8) swishSlope8(z + k, d + k);
  if (k < count) {
    float zs[8] = {0}, ds[8] = {0};
    std::memcpy(zs, z + k, sizeof(float) * (count - k));
    std::memcpy(ds, d + k, sizeof(float) * (count - k));
    swishSlope8(zs, ds);
    std::memcpy(d + k, ds, sizeof(float) * (count - k));
  }
}
#undef AVX2

constexpr Kernels kAvx2{"avx2+fma", affineAvx2, backpropagateAvx2, accumulateGradientAvx2, activateAvx2, multiplyDerivativeAvx2};

bool cpuHasAvx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
#endif

const Kernels* chooseKernels() {
  const char* forced = std::getenv("SPARRING_SIMD");
  if (forced && std::strcmp(forced, "portable") == 0) return &kPortable;
#ifdef SPARRING_DENSE_AVX2
  if (cpuHasAvx2()) return &kAvx2;
#endif
  return &kPortable;
}

std::atomic<const Kernels*>& current() {
  static std::atomic<const Kernels*> k{chooseKernels()};
  return k;
}

}  // namespace

void affine(const float* w, const float* b, const float* x, float* y, int out, int in, int n) {
  current().load(std::memory_order_relaxed)->affine(w, b, x, y, out, in, n);
}
void backpropagate(const float* w, const float* d, float* dx, int out, int in, int n) {
  current().load(std::memory_order_relaxed)->backpropagate(w, d, dx, out, in, n);
}
void accumulateGradient(const float* d, const float* x, float* gw, float* gb, int out, int in, int n) {
  current().load(std::memory_order_relaxed)->accumulateGradient(d, x, gw, gb, out, in, n);
}
void activate(Activation f, const float* z, float* y, long count) {
  current().load(std::memory_order_relaxed)->activate(f, z, y, count);
}
void multiplyDerivative(Activation f, const float* z, const float* y, float* d, long count) {
  current().load(std::memory_order_relaxed)->multiplyDerivative(f, z, y, d, count);
}

const char* kernelName() { return current().load()->name; }

bool selectKernels(const std::string& name) {
  if (name == kPortable.name) return current().store(&kPortable), true;
#ifdef SPARRING_DENSE_AVX2
  if (name == kAvx2.name && cpuHasAvx2()) return current().store(&kAvx2), true;
#endif
  return false;
}

}  // namespace sparring::dense

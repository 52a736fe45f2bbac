#include "mhg/math/half.h"

#include <cmath>
#include <cstring>

#include "mhg/math/simd.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace mhg {
namespace {

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,f16c"))) size_t halfValuesF16c(const uint16_t* in, size_t n, float* out) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8)
    _mm256_storeu_ps(out + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
  return i;
}
#endif

}  // namespace

uint16_t halfBits(float f) {
  uint32_t x;
  std::memcpy(&x, &f, sizeof x);
  const uint16_t sign = static_cast<uint16_t>((x >> 16) & 0x8000u);
  x &= 0x7fffffffu;
  if (x > 0x7f800000u) return sign | 0x7e00u;  // NaN
  // 65520, halfway from the largest half (65504, odd mantissa) to 2^16, and up: infinity.
  if (x >= 0x477ff000u) return sign | 0x7c00u;
  if (x < 0x38800000u) {
    // Under 2^-14: a subnormal half, a multiple of 2^-24. The scaling is exact, and nearbyint
    // rounds ties to even in the default rounding mode; 0x400 (2^-14) is the right bits too.
    float a;
    std::memcpy(&a, &x, sizeof a);
    return sign | static_cast<uint16_t>(std::nearbyint(a * 0x1p24f));
  }
  // Normal: the exponent rebased from 127 to 15, the mantissa rounded from 23 bits to 10
  // (a carry into the exponent is the right result).
  uint32_t h = (x - 0x38000000u) >> 13;
  const uint32_t rest = x & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;
  return sign | static_cast<uint16_t>(h);
}

float halfValue(uint16_t h) {
  // The magnitude's bits under float's exponent and mantissa read as a float 2^112 too small
  // (bias 127 against 15): one exact multiply fixes normal and subnormal halves and zero.
  const uint32_t magnitude = static_cast<uint32_t>(h & 0x7fffu) << 13;
  float f;
  std::memcpy(&f, &magnitude, sizeof f);
  f *= 0x1p112f;
  return (h & 0x8000u) ? -f : f;
}

void halfValues(const uint16_t* in, size_t n, float* out) {
  size_t i = 0;
#if defined(__x86_64__) && defined(__GNUC__)
  if (wideSimd()) i = halfValuesF16c(in, n, out);
#endif
  for (; i < n; ++i) out[i] = halfValue(in[i]);
}

}  // namespace mhg

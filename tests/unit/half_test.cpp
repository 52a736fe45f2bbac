// binary16 conversions: every finite half round-trips, ties go to even, the range's ends are
// where IEEE puts them, and random floats convert as the CPU's own F16C does.
#include "mhg/math/half.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#include <immintrin.h>
#endif

using namespace mhg;

namespace {

float fromBits(uint32_t x) {
  float f;
  std::memcpy(&f, &x, sizeof f);
  return f;
}

}  // namespace

TEST(Half, EveryFiniteHalfRoundTrips) {
  for (uint32_t h = 0; h < 0x10000u; ++h) {
    if ((h & 0x7c00u) == 0x7c00u) continue;  // infinities and NaNs
    ASSERT_EQ(halfBits(halfValue(static_cast<uint16_t>(h))), h) << std::hex << h;
  }
  EXPECT_EQ(halfValue(0x3c00), 1.0f);
  EXPECT_EQ(halfValue(0xc000), -2.0f);
  EXPECT_EQ(halfValue(0x7bff), 65504.0f);
  EXPECT_EQ(halfValue(0x0001), std::ldexp(1.0f, -24));  // the smallest subnormal
  EXPECT_EQ(halfValue(0x0400), std::ldexp(1.0f, -14));  // the smallest normal
  EXPECT_TRUE(std::signbit(halfValue(0x8000)));
}

TEST(Half, TiesGoToEvenAndTheEndsAreIeees) {
  // The midpoint of two neighbouring halves (exact in float) rounds to the one with an even
  // mantissa, over every normal and subnormal pair.
  for (uint16_t h = 0; h < 0x7bff; ++h) {
    const float mid = 0.5f * (halfValue(h) + halfValue(static_cast<uint16_t>(h + 1)));
    ASSERT_EQ(halfBits(mid), (h & 1u) ? h + 1 : h) << std::hex << h;
  }
  EXPECT_EQ(halfBits(65519.0f), 0x7bff);
  EXPECT_EQ(halfBits(65520.0f), 0x7c00);  // the tie past the largest half goes to infinity
  EXPECT_EQ(halfBits(-1e9f), 0xfc00);
  EXPECT_EQ(halfBits(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(halfBits(std::numeric_limits<float>::quiet_NaN()) & 0x7c00u, 0x7c00u);
  EXPECT_NE(halfBits(std::numeric_limits<float>::quiet_NaN()) & 0x03ffu, 0u);
  EXPECT_EQ(halfBits(std::ldexp(1.0f, -26)), 0u);  // under half the smallest subnormal
  EXPECT_EQ(halfBits(std::ldexp(1.0f, -25) * 1.01f), 1u);
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("f16c"))) static uint16_t hardware(float f) {
  return static_cast<uint16_t>(_mm_extract_epi16(_mm_cvtps_ph(_mm_set_ss(f), _MM_FROUND_TO_NEAREST_INT), 0));
}

TEST(Half, RandomFloatsConvertAsF16cDoes) {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & bit_F16C)) GTEST_SKIP() << "no F16C on this CPU";
  std::mt19937 rng(3);
  // Float bit patterns whose magnitudes span every half's range and some beyond.
  std::uniform_int_distribution<uint32_t> bits(0x30000000u, 0x48000000u);
  for (int k = 0; k < 2000000; ++k) {
    const uint32_t x = bits(rng) | (k & 1 ? 0x80000000u : 0u);
    const float f = fromBits(x);
    ASSERT_EQ(halfBits(f), hardware(f)) << std::hexfloat << f;
  }
}
#endif

// The bulk conversion equals halfValue on every finite half, in runs that leave a tail past
// the last eight, on the widest path and the portable one.
TEST(Half, BulkConversionEqualsTheOneByOne) {
  std::vector<uint16_t> in;
  for (uint32_t h = 0; h < 0x10000u; ++h)
    if ((h & 0x7c00u) != 0x7c00u) in.push_back(static_cast<uint16_t>(h));
  in.resize(in.size() - 3);  // not a multiple of eight
  for (const char* level : {"", "portable"}) {
    setenv("MHG_SIMD", level, 1);
    std::vector<float> out(in.size(), -1.0f);
    halfValues(in.data(), in.size(), out.data());
    for (size_t i = 0; i < in.size(); ++i) {
      const float want = halfValue(in[i]);
      ASSERT_EQ(std::memcmp(&out[i], &want, sizeof want), 0) << std::hex << in[i] << " with MHG_SIMD=" << level;
    }
  }
  unsetenv("MHG_SIMD");
}

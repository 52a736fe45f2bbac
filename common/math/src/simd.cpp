#include "mhg/math/simd.h"

#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#endif

namespace mhg {

#if defined(__x86_64__) && defined(__GNUC__)
namespace {

// CPUID leaf 1, ECX bit 29 (Clang's __builtin_cpu_supports has no name for it). Its VEX
// encoding needs the OS's AVX state, which the avx2 check includes.
bool hasF16c() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  return __get_cpuid(1, &a, &b, &c, &d) && (c & bit_F16C);
}

}  // namespace
#endif

SimdLevel simdLevel() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const SimdLevel cpu = [] {
    if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && hasF16c())) return SimdLevel::Portable;
    return __builtin_cpu_supports("avx512f") ? SimdLevel::Avx512 : SimdLevel::Avx2;
  }();
  const char* cap = std::getenv("MHG_SIMD");
  if (cap && std::strcmp(cap, "portable") == 0) return SimdLevel::Portable;
  if (cap && std::strcmp(cap, "avx2") == 0 && cpu == SimdLevel::Avx512) return SimdLevel::Avx2;
  return cpu;
#else
  return SimdLevel::Portable;
#endif
}

bool wideSimd() { return simdLevel() != SimdLevel::Portable; }

}  // namespace mhg

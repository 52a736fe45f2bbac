#include "mhg/math/simd.h"

#include <cstdlib>
#include <cstring>

namespace mhg {

SimdLevel simdLevel() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const SimdLevel cpu = [] {
    if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("f16c")))
      return SimdLevel::Portable;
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
